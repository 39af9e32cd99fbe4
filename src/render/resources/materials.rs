//! Materials and their textures on the GPU: one descriptor set per material, written once at
//! load, so a steady frame writes no descriptors. Missing maps bind neutral 1x1 textures. An
//! edited material's uniforms (the workbench panel) are rewritten in the next frame's command
//! buffer, that material only, with no wait for the device.

use crate::assets::material_layers::{LayerMap, LAYER_MAPS};
use crate::assets::mips::mip_chain;
use crate::assets::{SamplerDesc, TextureUsage, Wrap};
use crate::render::anisotropy::AnisotropicFilter;
use crate::render::gpu_types::MaterialUniforms;
use crate::render::graph::{Access, Graph, Lifetime, Queue, ResourceId};
use crate::render::pass::PassContext;
use crate::render::scene_input::{Material, MaterialId, TextureId};
use crate::vk::barrier::BufferAccess;
use crate::vk::descriptor::{update_set, DescriptorPool, DescriptorSetLayout, Write};
use crate::vk::upload::{can_blit_mips, upload_buffer, upload_image, upload_image_mipmapped};
use crate::vk::{Buffer, Device, Image, ImageDesc, Sampler, VkError, VkResult};
use ash::vk;
use glam::{UVec4, Vec3, Vec4};
use std::collections::HashMap;
use std::sync::Arc;

/// Bindings of the material set (`BINDING_*` in shared.glsl).
const BINDING_MATERIAL: u32 = 0;
const MAP_BINDINGS: [u32; 6] = [1, 2, 3, 4, 5, 6];
/// The layer maps' first binding (`BINDING_LAYER_FIRST`), one per `LayerMap` after it.
const BINDING_LAYER_FIRST: u32 = 7;
/// Sets per descriptor pool; another pool is made when one fills.
const SETS_PER_POOL: u32 = 64;

/// A decoded texture ready to upload: RGBA8 texels of every mip level, largest first.
pub struct TextureUpload<'a> {
    pub name: &'a str,
    pub width: u32,
    pub height: u32,
    /// Colour data (albedo, emissive) is sRGB; data maps (normal, roughness, ...) are linear.
    pub srgb: bool,
    pub levels: Vec<&'a [u8]>,
}

struct MaterialEntry {
    set: vk::DescriptorSet,
    material: Material,
    uniforms: Buffer,
}

/// What the panel edits of a material: its factors (the maps stay).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MaterialParams {
    /// Linear RGB, alpha in w.
    pub albedo: Vec4,
    pub emissive: Vec3,
    pub roughness: f32,
    pub metallic: f32,
}

impl MaterialParams {
    pub fn of(m: &Material) -> MaterialParams {
        MaterialParams { albedo: m.albedo, emissive: m.emissive, roughness: m.roughness, metallic: m.metallic }
    }

    /// The factors of an asset material (as `SceneGpu::upload` hands them on).
    pub fn of_asset(m: &crate::assets::Material) -> MaterialParams {
        MaterialParams { albedo: m.albedo, emissive: m.emissive, roughness: m.roughness, metallic: m.metallic }
    }
}

/// Whether a map sampled through `desc` is filtered anisotropically at `max_anisotropy`: it must
/// be minified linearly through mip levels (an anisotropic footprint is a blend of texels).
fn filters_anisotropically(desc: &SamplerDesc, max_anisotropy: u32) -> bool {
    max_anisotropy > 1 && !desc.min_nearest && !desc.no_mipmaps
}

/// The most anisotropic probes the shader's filter may take, as the sampler's maximum: 16.
const MAX_PROBES: u32 = 16;

/// The uniform block of `m` (`MaterialUniforms` in shared.glsl); `probes` as in its
/// `anisotropy` field.
fn uniforms_of(m: &Material, probes: UVec4) -> MaterialUniforms {
    let f = &m.layers.factors;
    let ior = f.ior.unwrap_or(1.5);
    let clearcoat = f.clearcoat.map_or(Vec4::ZERO, |c| Vec4::new(c.factor, c.roughness, c.normal_scale, ior));
    let sheen = f.sheen.map_or(Vec4::ZERO, |s| s.color.extend(s.roughness));
    let specular = f.specular.map_or(Vec4::new(1.0, 1.0, 1.0, 1.0), |s| s.color.extend(s.factor));
    let volume = f.volume.filter(|_| f.transmits());
    // An infinite attenuation distance absorbs nothing: 0 tells the shader so.
    let distance =
        volume.map_or(0.0, |v| if v.attenuation_distance.is_finite() { v.attenuation_distance } else { 0.0 });
    let transmission = Vec4::new(
        f.transmission.unwrap_or(0.0),
        volume.map_or(0.0, |v| v.thickness),
        distance,
        f.dispersion.unwrap_or(0.0),
    );
    let attenuation = volume.map_or(Vec3::ONE, |v| v.attenuation_color).extend(ior);
    let iridescence =
        f.iridescence.map_or(Vec4::ZERO, |i| Vec4::new(i.factor, i.ior, i.thickness_min, i.thickness_max));
    let anisotropy_layer =
        f.anisotropy.map_or(Vec4::ZERO, |a| Vec4::new(a.rotation.cos(), a.rotation.sin(), a.strength, 0.0));
    MaterialUniforms {
        clearcoat,
        sheen,
        specular,
        transmission,
        attenuation,
        iridescence,
        anisotropy_layer,
        layers: UVec4::new(f.bits(), m.layers.present_maps(), m.layer_uv1_maps, m.blend as u32),
        albedo: m.albedo,
        emissive: m.emissive.extend(0.0),
        params: Vec4::new(m.roughness, m.metallic, m.normal_scale, m.alpha_cutoff.unwrap_or(0.0)),
        uv_transform: Vec4::new(m.uv_scale.x, m.uv_scale.y, m.uv_offset.x, m.uv_offset.y),
        uv_rotation: Vec4::new(m.uv_rotation.cos(), m.uv_rotation.sin(), m.occlusion_strength, 0.0),
        map_flags: UVec4::new(m.uv1_maps, m.packed_metallic_roughness as u32, m.vertex_colors as u32, present_maps(m)),
        anisotropy: probes,
    }
}

pub struct Materials {
    entries: Vec<MaterialEntry>,
    /// Each texture with how it is sampled.
    textures: Vec<(Image, SamplerDesc)>,
    /// White (albedo, roughness, metallic, AO, emissive under its factor) and a flat normal.
    white: Image,
    flat_normal: Image,
    /// One per distinct ([`SamplerDesc`], maximum anisotropy), made on demand.
    samplers: HashMap<(SamplerDesc, u32), Sampler>,
    /// Resolved: `Shader` makes every sampler isotropic and the material shaders probe.
    anisotropic_filter: AnisotropicFilter,
    pools: Vec<DescriptorPool>,
    sets_in_last_pool: u32,
    /// Materials edited since the last frame recorded: their uniforms are rewritten in it.
    edited: Vec<usize>,
    pub set_layout: DescriptorSetLayout,
    device: Arc<Device>,
}

/// The `VkSampler` for `desc`: glTF's wrap and filter modes; with `max_anisotropy` above 1 and
/// `AnisotropicFilter::Sampler`, anisotropy up to it where the device has it and the texture is
/// filtered (with `Shader` the material shaders do it). Only the maps whose detail shows at
/// grazing angles ask for it (albedo, normal, emissive): llvmpipe's anisotropic path costs ~10x
/// a trilinear sample whatever the maximum (the demo's G-buffer pass took 212-228 ms at 640x360
/// with any maximum from 2 to 16 on all six maps, 23 ms with none), while roughness, metalness
/// and AO filtered trilinearly change the demo by a FLIP mean of 0.005 (docs/performance.md).
fn make_sampler(
    device: &Arc<Device>,
    desc: &SamplerDesc,
    max_anisotropy: u32,
    anisotropic: AnisotropicFilter,
) -> VkResult<Sampler> {
    let wrap = |w: Wrap| match w {
        Wrap::Repeat => vk::SamplerAddressMode::REPEAT,
        Wrap::MirroredRepeat => vk::SamplerAddressMode::MIRRORED_REPEAT,
        Wrap::ClampToEdge => vk::SamplerAddressMode::CLAMP_TO_EDGE,
    };
    let filter = |nearest: bool| if nearest { vk::Filter::NEAREST } else { vk::Filter::LINEAR };
    let anisotropy = anisotropic == AnisotropicFilter::Sampler
        && device.features.sampler_anisotropy
        && filters_anisotropically(desc, max_anisotropy);
    let info = vk::SamplerCreateInfo::default()
        .mag_filter(filter(desc.mag_nearest))
        .min_filter(filter(desc.min_nearest))
        .mipmap_mode(if desc.mip_nearest { vk::SamplerMipmapMode::NEAREST } else { vk::SamplerMipmapMode::LINEAR })
        .address_mode_u(wrap(desc.wrap_u))
        .address_mode_v(wrap(desc.wrap_v))
        .address_mode_w(vk::SamplerAddressMode::REPEAT)
        .anisotropy_enable(anisotropy)
        .max_anisotropy(if anisotropy { device.limits.max_sampler_anisotropy.min(max_anisotropy as f32) } else { 1.0 })
        .max_lod(if desc.no_mipmaps { 0.0 } else { vk::LOD_CLAMP_NONE });
    Sampler::new(device, &format!("material maps {desc:?} anisotropic {anisotropy}"), &info)
}

/// Bit `binding - 1` set for each map the material has (`map_flags.w`): the shader samples only
/// those, since a sample of the neutral texel still costs a filtered fetch.
pub(crate) fn present_maps(m: &Material) -> u32 {
    let maps = [m.maps.albedo, m.maps.normal, m.maps.roughness, m.maps.metallic, m.maps.ao, m.maps.emissive];
    maps.iter().zip(MAP_BINDINGS).filter(|(id, _)| id.is_some()).map(|(_, b)| 1u32 << (b - 1)).sum()
}

fn texel_image(device: &Arc<Device>, name: &str, rgba: [u8; 4]) -> VkResult<Image> {
    let desc = ImageDesc::new_2d(
        name,
        vk::Extent2D { width: 1, height: 1 },
        vk::Format::R8G8B8A8_UNORM,
        vk::ImageUsageFlags::SAMPLED,
    );
    upload_image(device, &desc, &[vec![&rgba[..]]])
}

impl Materials {
    /// `anisotropic_filter`: resolved (`AnisotropicFilter::resolve`).
    pub fn new(device: &Arc<Device>, anisotropic_filter: AnisotropicFilter) -> VkResult<Materials> {
        let fragment = vk::ShaderStageFlags::FRAGMENT;
        let mut bindings =
            vec![(BINDING_MATERIAL, vk::DescriptorType::UNIFORM_BUFFER, vk::ShaderStageFlags::VERTEX | fragment)];
        bindings.extend(MAP_BINDINGS.iter().map(|&b| (b, vk::DescriptorType::COMBINED_IMAGE_SAMPLER, fragment)));
        bindings.extend(
            (0..LAYER_MAPS as u32)
                .map(|i| (BINDING_LAYER_FIRST + i, vk::DescriptorType::COMBINED_IMAGE_SAMPLER, fragment)),
        );
        let set_layout = DescriptorSetLayout::new(device, "material", &bindings)?;
        Ok(Materials {
            entries: Vec::new(),
            textures: Vec::new(),
            white: texel_image(device, "white texel", [255; 4])?,
            flat_normal: texel_image(device, "flat normal texel", [128, 128, 255, 255])?,
            samplers: HashMap::new(),
            anisotropic_filter,
            pools: Vec::new(),
            sets_in_last_pool: 0,
            edited: Vec::new(),
            set_layout,
            device: device.clone(),
        })
    }

    /// Who filters the maps anisotropically: the mesh pipelines compile the same choice in.
    pub fn anisotropic_filter(&self) -> AnisotropicFilter {
        self.anisotropic_filter
    }

    /// The `anisotropy` field of `m`'s uniforms: per anisotropic map (albedo, normal,
    /// emissive), the probes its sampler's rule allows (1 for a nearest or unmipmapped map).
    fn probes_of(&self, m: &Material) -> UVec4 {
        let max = m.max_anisotropy.clamp(1, MAX_PROBES);
        let probes = |id: Option<TextureId>| match id.and_then(|TextureId(i)| self.textures.get(i)) {
            Some((_, desc)) if filters_anisotropically(desc, max) => max,
            _ => 1,
        };
        UVec4::new(probes(m.maps.albedo), probes(m.maps.normal), probes(m.maps.emissive), 0)
    }

    /// Uploads a texture sampled with the default sampler (repeat, trilinear).
    pub fn add_texture(&mut self, texture: &TextureUpload) -> VkResult<TextureId> {
        self.add_texture_sampled(texture, &SamplerDesc::default(), false)
    }

    /// Uploads a texture that materials sample through `sampler` (one `VkSampler` per distinct
    /// description, shared). With `gpu_mips`, `texture` holds level 0 only and the chain is
    /// built by blits (on the CPU where the device cannot blit its format).
    pub fn add_texture_sampled(
        &mut self,
        texture: &TextureUpload,
        sampler: &SamplerDesc,
        gpu_mips: bool,
    ) -> VkResult<TextureId> {
        let sampler = *sampler;
        let format = if texture.srgb { vk::Format::R8G8B8A8_SRGB } else { vk::Format::R8G8B8A8_UNORM };
        let mut desc = ImageDesc::new_2d(
            texture.name,
            vk::Extent2D { width: texture.width, height: texture.height },
            format,
            vk::ImageUsageFlags::SAMPLED,
        );
        if gpu_mips && texture.levels.len() == 1 {
            return self.add_texture_gpu_mips(texture, desc, sampler);
        }
        desc.mip_levels = texture.levels.len() as u32;
        for (i, level) in texture.levels.iter().enumerate() {
            let (w, h) = ((texture.width >> i).max(1), (texture.height >> i).max(1));
            if level.len() != (w * h * 4) as usize {
                return Err(VkError::InvalidData {
                    what: texture.name.to_string(),
                    problem: format!("mip {i} has {} bytes, expected {w}x{h} RGBA8", level.len()),
                });
            }
        }
        let levels: Vec<Vec<&[u8]>> = texture.levels.iter().map(|l| vec![*l]).collect();
        self.textures.push((upload_image(&self.device, &desc, &levels)?, sampler));
        Ok(TextureId(self.textures.len() - 1))
    }

    fn add_texture_gpu_mips(
        &mut self,
        texture: &TextureUpload,
        mut desc: ImageDesc,
        sampler: SamplerDesc,
    ) -> VkResult<TextureId> {
        let (w, h) = (texture.width, texture.height);
        if texture.levels[0].len() != (w * h * 4) as usize {
            return Err(VkError::InvalidData {
                what: texture.name.to_string(),
                problem: format!("level 0 is not {w}x{h} RGBA8"),
            });
        }
        desc.mip_levels = 32 - w.max(h).max(1).leading_zeros();
        let image = if can_blit_mips(&self.device, desc.format) {
            upload_image_mipmapped(&self.device, &desc, texture.levels[0])?
        } else {
            let usage = if texture.srgb { TextureUsage::Color } else { TextureUsage::Data };
            let chain = mip_chain(w, h, 1, texture.levels[0].to_vec(), usage);
            let levels: Vec<Vec<&[u8]>> = chain.iter().map(|l| vec![l.data.as_slice()]).collect();
            upload_image(&self.device, &desc, &levels)?
        };
        self.textures.push((image, sampler));
        Ok(TextureId(self.textures.len() - 1))
    }

    /// Makes the material's uniform buffer and descriptor set, once.
    pub fn add_material(&mut self, name: &str, m: &Material) -> VkResult<MaterialId> {
        let uniforms = uniforms_of(m, self.probes_of(m));
        let buffer = upload_buffer(
            &self.device,
            &format!("material {name}"),
            vk::BufferUsageFlags::UNIFORM_BUFFER,
            bytemuck::bytes_of(&uniforms),
            BufferAccess::ShaderRead,
        )?;
        let set = self.allocate_set(name)?;
        // Albedo, normal and emissive maps filter anisotropically, the rest trilinearly.
        let (aniso, trilinear) = (m.max_anisotropy.max(1), 1);
        let slots = [
            (m.maps.albedo, aniso),
            (m.maps.normal, aniso),
            (m.maps.roughness, trilinear),
            (m.maps.metallic, trilinear),
            (m.maps.ao, trilinear),
            (m.maps.emissive, aniso),
        ];
        // Layer maps filter trilinearly: they are rare, and only the layered pass reads them.
        let layer_slots = m.layers.maps.map(|id| (id, trilinear));
        for (id, max_anisotropy) in slots.into_iter().chain(layer_slots) {
            if let Some((_, desc)) = id.and_then(|TextureId(i)| self.textures.get(i)) {
                let key = (*desc, max_anisotropy);
                if !self.samplers.contains_key(&key) {
                    let sampler = make_sampler(&self.device, desc, max_anisotropy, self.anisotropic_filter)?;
                    self.samplers.insert(key, sampler);
                }
            }
        }
        // A missing map binds a neutral texel that the shader never samples (map_flags.w).
        let missing = (SamplerDesc::default(), 1);
        if !self.samplers.contains_key(&missing) {
            let sampler = make_sampler(&self.device, &missing.0, missing.1, self.anisotropic_filter)?;
            self.samplers.insert(missing, sampler);
        }
        let map = |(id, max_anisotropy): (Option<TextureId>, u32),
                   fallback: &Image|
         -> VkResult<(vk::ImageView, vk::Sampler)> {
            let sampler = |key| self.samplers.get(&key).map(|s| s.raw).unwrap_or_default();
            match id {
                None => Ok((fallback.view, sampler(missing))),
                Some(TextureId(i)) => {
                    self.textures.get(i).map(|(t, desc)| (t.view, sampler((*desc, max_anisotropy)))).ok_or_else(|| {
                        VkError::Unknown { kind: "texture", id: format!("{i} (named by material {name})") }
                    })
                }
            }
        };
        let views = [
            map(slots[0], &self.white)?,
            map(slots[1], &self.flat_normal)?,
            map(slots[2], &self.white)?,
            map(slots[3], &self.white)?,
            map(slots[4], &self.white)?,
            // The emissive factor multiplies the map, so no map means white.
            map(slots[5], &self.white)?,
        ];
        let mut writes =
            vec![Write::UniformBuffer { binding: BINDING_MATERIAL, buffer: buffer.raw, range: buffer.size }];
        writes.extend(MAP_BINDINGS.iter().zip(views).map(|(&binding, (view, sampler))| Write::SampledImage {
            binding,
            view,
            sampler,
        }));
        for (i, (slot, which)) in layer_slots.into_iter().zip(LayerMap::ALL).enumerate() {
            let fallback = if which.is_normal() { &self.flat_normal } else { &self.white };
            let (view, sampler) = map(slot, fallback)?;
            writes.push(Write::SampledImage { binding: BINDING_LAYER_FIRST + i as u32, view, sampler });
        }
        update_set(&self.device, set, &writes);
        self.entries.push(MaterialEntry { set, material: *m, uniforms: buffer });
        Ok(MaterialId(self.entries.len() - 1))
    }

    fn allocate_set(&mut self, name: &str) -> VkResult<vk::DescriptorSet> {
        if self.pools.is_empty() || self.sets_in_last_pool == SETS_PER_POOL {
            let n = SETS_PER_POOL;
            let pool = DescriptorPool::new(
                &self.device,
                &format!("materials {}", self.pools.len()),
                n,
                &[
                    (vk::DescriptorType::UNIFORM_BUFFER, n),
                    (vk::DescriptorType::COMBINED_IMAGE_SAMPLER, n * (MAP_BINDINGS.len() + LAYER_MAPS) as u32),
                ],
            )?;
            self.pools.push(pool);
            self.sets_in_last_pool = 0;
        }
        self.sets_in_last_pool += 1;
        let pool = self.pools.last().ok_or_else(|| VkError::Internal("no descriptor pool".into()))?;
        pool.allocate(&self.set_layout, &format!("material {name}"))
    }

    /// Changes material `id`'s factors; the next frame recorded rewrites its uniforms.
    pub fn edit(&mut self, id: MaterialId, params: &MaterialParams) -> VkResult<()> {
        let entry =
            self.entries.get_mut(id.0).ok_or_else(|| VkError::Unknown { kind: "material", id: id.0.to_string() })?;
        let m = &mut entry.material;
        (m.albedo, m.emissive, m.roughness, m.metallic) =
            (params.albedo, params.emissive, params.roughness, params.metallic);
        if !self.edited.contains(&id.0) {
            self.edited.push(id.0);
        }
        Ok(())
    }

    /// Rewrites the edited materials' uniform buffers at the start of the frame's commands
    /// (outside any rendering), as a graph of one pass: its barrier before waits for every
    /// earlier read of them, in this and the frames already submitted to the queue, so nothing
    /// waits on the CPU; the one after makes the new values visible to this frame's shaders.
    /// vkCmdUpdateBuffer carries the bytes in the command buffer itself (a material's uniforms
    /// are far below its 64 KiB limit).
    pub fn record_edits(&mut self, ctx: &mut PassContext) -> VkResult<()> {
        let edited = std::mem::take(&mut self.edited);
        let updates: Vec<(vk::Buffer, MaterialUniforms)> = edited
            .iter()
            .filter_map(|&i| self.entries.get(i))
            .map(|e| (e.uniforms.raw, uniforms_of(&e.material, self.probes_of(&e.material))))
            .collect();
        if updates.is_empty() {
            return Ok(());
        }
        let mut g = Graph::default();
        let ids: Vec<ResourceId> = edited
            .iter()
            .filter_map(|&i| self.entries.get(i).map(|e| (i, e)))
            .map(|(i, e)| g.buffer(format!("material {i} uniforms"), Lifetime::Imported, &e.uniforms))
            .collect();
        for &id in &ids {
            g.export_as(id, Access::Buffer(BufferAccess::ShaderRead));
        }
        let mut pass = g.pass("material_edits", Queue::Transfer).untimed();
        for &id in &ids {
            pass = pass.modify_buffer(id, BufferAccess::TransferDst);
        }
        pass.record(move |ctx| {
            for (buffer, uniforms) in &updates {
                // SAFETY: `cmd` is recording outside a render pass; the buffer was made with
                // TRANSFER_DST (upload_buffer) and is the block's size, a multiple of 4 bytes.
                unsafe { ctx.device.raw.cmd_update_buffer(ctx.cmd, *buffer, 0, bytemuck::bytes_of(uniforms)) };
            }
            Ok(())
        });
        g.execute(ctx).map(|_| ())
    }

    pub fn get(&self, id: MaterialId) -> Option<(&Material, vk::DescriptorSet)> {
        self.entries.get(id.0).map(|e| (&e.material, e.set))
    }
}
