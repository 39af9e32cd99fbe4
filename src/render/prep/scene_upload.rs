//! A loaded scene on the GPU: every mesh, texture and material of the asset manager uploaded
//! once, and each frame's [`RenderScene`] built from the scene graph at its current time.

use crate::assets::{Assets, TextureData, TextureHandle};
use crate::render::materials::TextureUpload;
use crate::render::scene_input::{
    CameraView, DeformJob, DrawObject, Light, Material, MaterialId, MaterialMaps, MeshId, ObjectChanges, RenderScene,
    TextureId,
};
use crate::render::scene_input::{CubeMapId, ShadowSettings, SsaoSettings};
use crate::render::Renderer;
use crate::scene::Scene;
use crate::vk::VkResult;
use std::cell::Cell;
use std::sync::atomic::{AtomicU64, Ordering};

/// A decoded texture (every mip; six faces back to back for a cube map) as the renderer takes it.
fn upload_of(t: &TextureData) -> TextureUpload<'_> {
    TextureUpload {
        name: &t.name,
        width: t.width,
        height: t.height,
        srgb: t.srgb,
        levels: t.mips.iter().map(|m| m.data.as_slice()).collect(),
    }
}

/// GPU ids of the asset manager's meshes, textures and materials, indexed by handle.
pub struct SceneGpu {
    meshes: Vec<MeshId>,
    materials: Vec<MaterialId>,
    skybox: Option<CubeMapId>,
    environment: Option<crate::render::ibl::EnvironmentId>,
    /// Names this upload's object list in [`ObjectChanges`] (unique in the process).
    list: u64,
    /// The hierarchy revision the last [`SceneGpu::frame`] read, which the next one's changes
    /// are relative to.
    last_revision: Cell<Option<u64>>,
}

/// Hands out [`SceneGpu::list`] ids.
static NEXT_LIST: AtomicU64 = AtomicU64::new(1);

impl SceneGpu {
    /// The GPU material of asset material `h`.
    pub fn material(&self, h: crate::assets::MaterialHandle) -> Option<MaterialId> {
        self.materials.get(h.index()).copied()
    }

    /// Uploads everything `assets` holds, and the scene's skybox.
    pub fn upload(renderer: &mut Renderer, assets: &Assets, scene: &Scene) -> VkResult<SceneGpu> {
        let mut textures: Vec<Option<TextureId>> = Vec::new();
        for (handle, t) in assets.textures() {
            let id = if t.layers == 1 {
                Some(renderer.add_texture_sampled(&upload_of(t), &t.sampler, t.gpu_mips)?)
            } else {
                None
            };
            debug_assert_eq!(handle.index(), textures.len());
            textures.push(id);
        }
        // The deform pass's copies keep last frame's positions too (motion vectors).
        let deformed: Vec<_> = scene.deforms().iter().map(|d| d.target).collect();
        let meshes = assets
            .meshes()
            .map(|(h, m)| if deformed.contains(&h) { renderer.add_deformable_mesh(m) } else { renderer.add_mesh(m) })
            .collect::<VkResult<Vec<_>>>()?;
        renderer.flush_uploads()?;
        let texture = |h: Option<TextureHandle>| h.and_then(|h| textures.get(h.index()).copied().flatten());
        let mut materials = Vec::new();
        for (_, m) in assets.materials() {
            let gpu = Material {
                albedo: m.albedo,
                emissive: m.emissive,
                roughness: m.roughness,
                metallic: m.metallic,
                normal_scale: m.normal_scale,
                alpha_cutoff: m.alpha_cutoff,
                uv_scale: m.uv_scale,
                uv_offset: m.uv_offset,
                uv_rotation: m.uv_rotation,
                uv1_maps: m.uv1_maps,
                packed_metallic_roughness: m.packed_metallic_roughness,
                occlusion_strength: m.occlusion_strength,
                vertex_colors: m.vertex_colors,
                blend: m.blend,
                maps: MaterialMaps {
                    albedo: texture(m.albedo_map),
                    normal: texture(m.normal_map),
                    roughness: texture(m.roughness_map),
                    metallic: texture(m.metallic_map),
                    ao: texture(m.ao_map),
                    emissive: texture(m.emissive_map),
                },
                cull: m.cull,
                wireframe: m.wireframe,
                shader: m.shader,
                max_anisotropy: scene.settings.max_anisotropy,
                layers: m.layers.map_maps(|h| texture(Some(h))),
                layer_uv1_maps: m.layer_uv1_maps,
            };
            materials.push(renderer.add_material(&m.name, &gpu)?);
        }
        let skybox = match scene.skybox {
            Some(h) => Some(renderer.add_cube_map(&upload_of(assets.texture(h)))?),
            None => None,
        };
        let environment = match &scene.environment_map {
            // Baked unturned at intensity 1: the scene's look is applied live (`frame`).
            Some(map) => Some(renderer.add_environment(map, &crate::render::ibl::IblDesc::default())?),
            None => None,
        };
        let list = NEXT_LIST.fetch_add(1, Ordering::Relaxed);
        Ok(SceneGpu { meshes, materials, skybox, environment, list, last_revision: Cell::new(None) })
    }

    /// The frame to draw for `scene` as it stands now (advance its time first). Its
    /// [`ObjectChanges`] list the objects whose nodes moved since the previous call's, so the
    /// renderer writes only those.
    pub fn frame(&self, scene: &Scene, assets: &Assets) -> RenderScene {
        let camera = scene.camera(assets);
        let hierarchy = scene.hierarchy();
        let base = self.last_revision.get();
        let revision = hierarchy.revision();
        let draws = scene.draws(assets);
        let moved = match base {
            Some(since) => {
                (0u32..).zip(&draws).filter(|(_, d)| hierarchy.moved_since(d.node, since)).map(|(i, _)| i).collect()
            }
            None => Vec::new(),
        };
        self.last_revision.set(Some(revision));
        let object_changes = Some(ObjectChanges { list: self.list, revision, base, moved });
        let objects = draws
            .iter()
            .map(|d| DrawObject {
                mesh: self.meshes[d.mesh.index()],
                world: d.world,
                material: self.materials[d.material.index()],
                index_range: Some((d.first_index, d.index_count)),
                cast_shadows: d.cast_shadows,
            })
            .collect();
        let lights =
            scene.lights().map(|l| Light { source: l.light, position: l.position, direction: l.direction }).collect();
        let env = &scene.environment;
        let ssao = scene.settings.ssao;
        let mut frame = RenderScene {
            camera: CameraView { world: camera.world, projection: camera.camera.projection },
            objects,
            lights,
            ambient: env.ambient_color * env.ambient_intensity,
            sky_color: env.sky_color,
            skybox: self.skybox,
            environment: self.environment.map(|id| crate::render::ibl::SceneEnvironment {
                id,
                background: env.background,
                intensity: env.intensity,
                rotation_degrees: env.rotation,
                background_blur: env.background_blur,
            }),
            fog: env.fog,
            exposure: scene.tonemap.exposure,
            tonemap: scene.tonemap.operator,
            post: scene.post.clone(),
            ssao: ssao.enabled.then_some(SsaoSettings {
                samples: ssao.samples,
                radius: ssao.radius,
                half_res: ssao.half_res,
            }),
            shadows: ShadowSettings {
                map_size: scene.settings.shadow_map_size,
                cascades: scene.settings.cascades,
                filter: scene.settings.shadow_filter,
                distance: scene.settings.shadow_distance,
            },
            debug: Default::default(),
            transparent_background: false,
            sample_viewer_sky: false,
            object_changes,
            taa: false,
            deforms: scene
                .deforms()
                .into_iter()
                .map(|d| DeformJob {
                    source: self.meshes[d.source.index()],
                    target: self.meshes[d.target.index()],
                    data: d.deform.clone(),
                    weights: d.weights.to_vec(),
                    joints: d.joints,
                })
                .collect(),
        };
        if let Some(aa) = scene.settings.anti_aliasing {
            frame.set_anti_aliasing(aa);
        }
        frame
    }
}
