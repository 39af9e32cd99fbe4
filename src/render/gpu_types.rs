//! CPU mirrors of the structs in `glsl/common/shared.glsl`, with their sizes and offsets asserted
//! at compile time so the two cannot drift apart silently.

use bytemuck::{Pod, Zeroable};
use glam::{Mat4, UVec4, Vec4};
use std::mem::{offset_of, size_of};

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
    /// background.
    pub post: UVec4,
    /// Height fog: x base height, y falloff, z density, w 1 when on.
    pub fog_height: Vec4,
}

pub const FOG_NONE: f32 = 0.0;
pub const FOG_LINEAR: f32 = 1.0;
pub const FOG_EXPONENTIAL: f32 = 2.0;
pub const FOG_EXPONENTIAL_SQUARED: f32 = 3.0;

const _: () = assert!(size_of::<FrameUniforms>() == 288 + 128 + 64);
const _: () = assert!(offset_of!(FrameUniforms, projection) == 288);
const _: () = assert!(offset_of!(FrameUniforms, post) == 448);
const _: () = assert!(offset_of!(FrameUniforms, camera_position) == 192);
const _: () = assert!(offset_of!(FrameUniforms, counts) == 256);

/// Light kinds as the shader numbers them (`LIGHT_*`).
pub const LIGHT_DIRECTIONAL: f32 = 0.0;
pub const LIGHT_POINT: f32 = 1.0;
pub const LIGHT_SPOT: f32 = 2.0;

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
    /// x cos(inner), y cos(outer), z shadow index (-1: none), w number of shadow views.
    pub cone: Vec4,
    /// x depth bias (world units, scaled by slope), y normal bias (texels), z PCF radius (texels).
    pub shadow: Vec4,
}

const _: () = assert!(size_of::<GpuLight>() == 80);

/// One view a shadow map was rendered from (`ShadowView`, std430).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct ShadowView {
    pub view_proj: Mat4,
    /// x world size of a texel, y cascade far split (camera distance), z layer.
    pub params: Vec4,
}

const _: () = assert!(size_of::<ShadowView>() == 80);

/// Per-object data in the objects storage buffer (`ObjectData`, std430).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct ObjectData {
    pub model: Mat4,
    /// Inverse transpose of the upper 3x3; `[3][3]` holds the sign of the determinant, which
    /// flips tangent handedness under mirroring.
    pub normal_matrix: Mat4,
}

const _: () = assert!(size_of::<ObjectData>() == 128);

impl ObjectData {
    pub fn new(model: Mat4) -> ObjectData {
        let m3 = glam::Mat3::from_mat4(model);
        let sign = if m3.determinant() < 0.0 { -1.0 } else { 1.0 };
        let inv_t = m3.inverse().transpose();
        let mut normal_matrix = Mat4::from_mat3(inv_t);
        normal_matrix.w_axis.w = sign;
        ObjectData { model, normal_matrix }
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
}

const _: () = assert!(size_of::<MaterialUniforms>() == 96);

/// Push constants of a mesh draw (`DrawPush`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct DrawPush {
    pub object: u32,
    pub pad: [u32; 3],
}

const _: () = assert!(size_of::<DrawPush>() == 16);
