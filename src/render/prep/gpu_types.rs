//! CPU mirrors of the structs in `glsl/common/shared.glsl`. Their sizes and member offsets are
//! checked against the compiled shaders by reflection ([`LAYOUTS`], tested below), so the two
//! cannot drift apart silently: a field added on one side only, a reordering, or padding the
//! GLSL rules place differently fails the test naming the struct and the member.

use crate::shaders::constants;
use bytemuck::{Pod, Zeroable};
use glam::{Mat4, UVec4, Vec4};
use std::mem::{offset_of, size_of};

/// A Rust mirror of a GLSL struct: its name in the shaders, its size and its members' offsets.
#[derive(Clone, Copy, Debug)]
pub struct GpuLayout {
    pub glsl: &'static str,
    pub size: usize,
    pub members: &'static [(&'static str, usize)],
}

/// The layout of `$t`, named `$glsl` in the shaders, listing every field in order.
macro_rules! gpu_layout {
    ($t:ty, $glsl:literal, [$($field:ident),* $(,)?]) => {
        GpuLayout { glsl: $glsl, size: size_of::<$t>(), members: &[$((stringify!($field), offset_of!($t, $field))),*] }
    };
}

/// Every struct the CPU fills for the GPU, as the reflection test checks them.
pub const LAYOUTS: &[GpuLayout] = &[
    gpu_layout!(
        FrameUniforms,
        "FrameUniforms",
        [
            view_proj,
            inverse_view_proj,
            view,
            camera_position,
            ambient,
            sky_color,
            exposure,
            counts,
            viewport,
            projection,
            inverse_projection,
            fog_color,
            fog_params,
            post,
            fog_height,
            environment,
            previous_view_proj,
            temporal,
        ]
    ),
    gpu_layout!(GpuLight, "GpuLight", [position_range, direction_kind, radiance, cone, shadow]),
    gpu_layout!(ShadowView, "ShadowView", [view_proj, params]),
    gpu_layout!(ObjectData, "ObjectData", [model, normal_matrix, previous_model, motion]),
    gpu_layout!(
        MaterialUniforms,
        "MaterialUniforms",
        [
            albedo,
            emissive,
            params,
            uv_transform,
            uv_rotation,
            map_flags,
            anisotropy,
            clearcoat,
            sheen,
            specular,
            transmission,
            attenuation,
            iridescence,
            anisotropy_layer,
            layers
        ]
    ),
    gpu_layout!(DrawPush, "DrawPush", [object, pad0, pad1, pad2]),
    gpu_layout!(CullObject, "CullObject", [local_center, local_extent, draw]),
    gpu_layout!(CullView, "CullView", [planes, params]),
    gpu_layout!(CullBucket, "CullBucket", [first_command, capacity, pad0, pad1]),
    gpu_layout!(DrawCommand, "DrawCommand", [index_count, instance_count, first_index, vertex_offset, first_instance]),
];

/// Why `rust` does not describe the compiled struct `spirv`, if it does not.
pub fn layout_mismatch(rust: &GpuLayout, spirv: &crate::shaders::interface::StructLayout) -> Option<String> {
    let name = rust.glsl;
    if rust.size != spirv.size {
        return Some(format!("{name}: {} bytes in Rust, {} in the shaders", rust.size, spirv.size));
    }
    let rust_names: Vec<&str> = rust.members.iter().map(|(n, _)| *n).collect();
    let glsl_names: Vec<&str> = spirv.members.iter().map(|(n, _)| n.as_str()).collect();
    if rust_names != glsl_names {
        return Some(format!("{name}: members {rust_names:?} in Rust, {glsl_names:?} in the shaders"));
    }
    rust.members
        .iter()
        .zip(&spirv.members)
        .find(|((_, a), (_, b))| a != b)
        .map(|((member, a), (_, b))| format!("{name}.{member}: at byte {a} in Rust, {b} in the shaders"))
}

/// Per-frame uniforms (`FrameUniforms`, set 0 binding 0).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct FrameUniforms {
    pub view_proj: Mat4,
    pub inverse_view_proj: Mat4,
    pub view: Mat4,
    pub camera_position: Vec4,
    pub ambient: Vec4,
    pub sky_color: Vec4,
    /// `x`: exposure multiplier.
    pub exposure: Vec4,
    /// `x`: lights, `y`: objects.
    pub counts: UVec4,
    /// `xy`: size in pixels, `zw`: their reciprocals.
    pub viewport: Vec4,
    pub projection: Mat4,
    pub inverse_projection: Mat4,
    /// rgb linear, w the fog mode (`FOG_*`).
    pub fog_color: Vec4,
    /// x start, y end (linear fog), z density (exponential fogs).
    pub fog_params: Vec4,
    /// x tonemap operator (`TONEMAP_*`), y 1 when a skybox is bound, z 1 for a transparent
    /// background, w 1 for the Sample Viewer's sky projection.
    pub post: UVec4,
    /// Height fog: x base height, y falloff, z density, w 1 when on.
    pub fog_height: Vec4,
    /// The environment as looked up (applied live, not baked): x intensity, y cos and z sin of
    /// its rotation about +Y, w the background's prefiltered mip (-1: the bound cube's own LOD).
    pub environment: Vec4,
    /// The frame before's view-projection, without its jitter (this frame's when there is no
    /// history): where a point was on screen last frame.
    pub previous_view_proj: Mat4,
    /// Temporal anti-aliasing: xy this frame's sub-pixel jitter in NDC (already in
    /// `view_proj`), z the texture LOD bias that goes with it, w unused.
    pub temporal: Vec4,
}

/// Fog modes and light kinds as the float fields that carry them (`fog_color.w`,
/// `direction_kind.w`) hold them; the numbers are the shaders' (`shaders::constants`).
pub const FOG_NONE: f32 = constants::FOG_NONE as f32;
pub const FOG_LINEAR: f32 = constants::FOG_LINEAR as f32;
pub const FOG_EXPONENTIAL: f32 = constants::FOG_EXPONENTIAL as f32;
pub const FOG_EXPONENTIAL_SQUARED: f32 = constants::FOG_EXPONENTIAL_SQUARED as f32;
pub const LIGHT_DIRECTIONAL: f32 = constants::LIGHT_DIRECTIONAL as f32;
pub const LIGHT_POINT: f32 = constants::LIGHT_POINT as f32;
pub const LIGHT_SPOT: f32 = constants::LIGHT_SPOT as f32;

/// One light in the lights storage buffer (`GpuLight`, std430).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct GpuLight {
    /// xyz world position, w range.
    pub position_range: Vec4,
    /// xyz unit direction the light shines along, w kind.
    pub direction_kind: Vec4,
    /// rgb colour x intensity.
    pub radiance: Vec4,
    /// x cos(inner), y cos(outer), z first shadow view (-1: none), w number of shadow views.
    pub cone: Vec4,
    /// x depth bias, y normal bias (both in texels of the map read), z PCF tent half-width
    /// (texels), w PCSS light size (world units; for the sun 2 tan(angular diameter / 2)), 0 off.
    pub shadow: Vec4,
}

/// One view a shadow map was rendered from (`ShadowView`, std430).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct ShadowView {
    pub view_proj: Mat4,
    /// x texel size (world units, orthographic; per unit of view depth, perspective), y cascade
    /// far split (camera distance) or far plane (perspective), z layer, w depth range in world
    /// units (orthographic) or minus the near plane (perspective; `views::perspective_planes`).
    pub params: Vec4,
}

/// Per-object data in the objects storage buffer (`ObjectData`, std430).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct ObjectData {
    pub model: Mat4,
    /// Inverse transpose of the upper 3x3; `[3][3]` holds the sign of the determinant, which
    /// flips tangent handedness under mirroring.
    pub normal_matrix: Mat4,
    /// The model matrix of the frame before (the same when the object did not move): motion
    /// vectors are this frame's clip position against last frame's.
    pub previous_model: Mat4,
    /// x: how many pool vertices past each vertex its position of the frame before lies (a
    /// deformed mesh's copy keeps them there, `PooledMesh::history`); 0: the vertices do not
    /// change. y, z, w unused.
    pub motion: UVec4,
}

impl ObjectData {
    /// An object at `model` that did not move since the frame before.
    pub fn new(model: Mat4) -> ObjectData {
        ObjectData::moved(model, model)
    }

    /// An object at `model` that was at `previous` the frame before.
    pub fn moved(model: Mat4, previous: Mat4) -> ObjectData {
        let m3 = glam::Mat3::from_mat4(model);
        let sign = if m3.determinant() < 0.0 { -1.0 } else { 1.0 };
        let inv_t = m3.inverse().transpose();
        let mut normal_matrix = Mat4::from_mat3(inv_t);
        normal_matrix.w_axis.w = sign;
        ObjectData { model, normal_matrix, previous_model: previous, motion: UVec4::ZERO }
    }
}

/// Material parameters (`MaterialUniforms`, set 1 binding 0).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct MaterialUniforms {
    /// Linear rgb, a alpha.
    pub albedo: Vec4,
    pub emissive: Vec4,
    /// x roughness, y metallic, z normal scale, w alpha cutoff (0: opaque).
    pub params: Vec4,
    /// xy scale, zw offset.
    pub uv_transform: Vec4,
    /// x cos, y sin of the UV rotation (applied after the scale, before the offset, as
    /// KHR_texture_transform does); z occlusion strength.
    pub uv_rotation: Vec4,
    /// x: bit `i` set when the map at binding `i + 1` reads the second UV set; y: 1 when
    /// roughness is in G and metallic in B of their maps (glTF's packing), else both read R;
    /// z: 1 when the vertex colour multiplies the albedo.
    pub map_flags: UVec4,
    /// The most probes the shader's anisotropic filter takes (`AnisotropicFilter::Shader`) for
    /// the albedo (x), normal (y) and emissive (z) maps: the material's maximum anisotropy where
    /// the map's sampler would filter anisotropically, else 1 (one trilinear or nearest sample).
    pub anisotropy: UVec4,
    /// The glTF PBR extensions (`assets::material_layers`), read by the layered forward shader:
    /// x factor, y roughness, z normal map scale, w the base's IOR (the coat's F0).
    pub clearcoat: Vec4,
    /// rgb colour, a roughness.
    pub sheen: Vec4,
    /// rgb F0 colour factor, a factor.
    pub specular: Vec4,
    /// x factor, y thickness, z attenuation distance (0: no absorption), w dispersion.
    pub transmission: Vec4,
    /// rgb attenuation colour, w IOR.
    pub attenuation: Vec4,
    /// x factor, y film IOR, z minimum and w maximum thickness in nanometres.
    pub iridescence: Vec4,
    /// x cos and y sin of the direction's rotation, z strength.
    pub anisotropy_layer: Vec4,
    /// x extension bits (`material_layers::bits`), y layer maps present, z layer maps reading
    /// the second UV set.
    pub layers: UVec4,
}

/// Push constants of a mesh draw (`DrawPush`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct DrawPush {
    pub object: u32,
    pub pad0: u32,
    pub pad1: u32,
    pub pad2: u32,
}

/// One object as GPU culling reads it (`CullObject`, glsl/common/cull.glsl).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct CullObject {
    /// The mesh's local box: centre and half extent (negative: empty, never drawn). The cull
    /// shader transforms it by the object's model matrix as `Aabb::transformed` does.
    pub local_center: Vec4,
    pub local_extent: Vec4,
    /// x first index in the mesh pool, y index count, z vertex offset (`i32` bits), w the camera
    /// bucket (`u32::MAX`: none).
    pub draw: UVec4,
}

/// One view GPU culling tests every object against (`CullView`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct CullView {
    /// The planes of [`crate::render::cull::Frustum`].
    pub planes: [Vec4; 6],
    /// x first bucket, y 1 to add each object's camera bucket (0: one bucket for every object).
    pub params: UVec4,
}

/// Where a bucket's draw commands go (`CullBucket`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Pod, Zeroable)]
pub struct CullBucket {
    pub first_command: u32,
    pub capacity: u32,
    pub pad0: u32,
    pub pad1: u32,
}

/// `VkDrawIndexedIndirectCommand` as the cull shader writes it (`DrawCommand`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Pod, Zeroable)]
pub struct DrawCommand {
    pub index_count: u32,
    pub instance_count: u32,
    pub first_index: u32,
    pub vertex_offset: i32,
    /// The object index (`gl_InstanceIndex` in the vertex shaders).
    pub first_instance: u32,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shaders::compile::GlslCompiler;
    use crate::shaders::interface::{Interface, StructLayout};
    use crate::shaders::ALL;

    /// Every shader compiled again with debug info (the build's optimised SPIR-V carries no
    /// names), after checking that its blocks have the build's sizes.
    fn shaders_with_names() -> Vec<(&'static str, Interface)> {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("glsl");
        let compiler = GlslCompiler::new(&root, "", false).expect("shaderc");
        ALL.iter()
            .map(|spirv| {
                let (words, _) = compiler.compile(std::path::Path::new(spirv.name)).expect("the build compiled it");
                let named = Interface::of(&words).unwrap_or_else(|| panic!("{}: not readable", spirv.name));
                let built = Interface::of(spirv.words).unwrap_or_else(|| panic!("{}: not readable", spirv.name));
                // The optimiser drops unused descriptors; those it keeps are laid out alike.
                for (binding, descriptor) in &built.bindings {
                    assert_eq!(named.bindings.get(binding), Some(descriptor), "{} {binding:?}", spirv.name);
                }
                if built.push_constant_bytes.is_some() {
                    assert_eq!(named.push_constant_bytes, built.push_constant_bytes, "{}", spirv.name);
                }
                (spirv.name, named)
            })
            .collect()
    }

    #[test]
    fn every_shared_struct_matches_the_compiled_shaders_that_use_it() {
        let shaders = shaders_with_names();
        for layout in LAYOUTS {
            let mut uses = 0;
            for (name, interface) in &shaders {
                if let Some(compiled) = interface.structs.get(layout.glsl) {
                    uses += 1;
                    if let Some(problem) = layout_mismatch(layout, compiled) {
                        panic!("{problem} (in {name})");
                    }
                }
            }
            assert!(uses > 0, "no shader uses {}: its mirror is dead or misnamed", layout.glsl);
        }
    }

    #[test]
    fn a_moved_member_or_a_missing_one_is_reported() {
        let light = LAYOUTS.iter().find(|l| l.glsl == "GpuLight").unwrap();
        let compiled = |members: &[(&str, usize)], size| StructLayout {
            size,
            members: members.iter().map(|(n, o)| (n.to_string(), *o)).collect(),
        };
        let exact = compiled(light.members, light.size);
        assert_eq!(layout_mismatch(light, &exact), None);
        let mut moved = exact.clone();
        moved.members[2].1 += 16;
        assert_eq!(layout_mismatch(light, &moved).unwrap(), "GpuLight.radiance: at byte 32 in Rust, 48 in the shaders");
        let mut shorter = exact.clone();
        shorter.members.pop();
        assert!(layout_mismatch(light, &shorter).unwrap().contains("members"));
        let bigger = compiled(light.members, light.size + 16);
        assert!(layout_mismatch(light, &bigger).unwrap().contains("80 bytes in Rust, 96 in the shaders"));
    }
}
