//! CPU mirrors of the structs in `glsl/common/shared.glsl`, with their sizes and offsets asserted
//! at compile time so the two cannot drift apart silently.

use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec4};
use std::mem::{offset_of, size_of};

/// Per-frame uniforms (`FrameUniforms`, set 0 binding 0).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct FrameUniforms {
    pub view_proj: Mat4,
    pub view: Mat4,
    pub camera_position: Vec4,
    /// Unit vector towards the light.
    pub sun_direction: Vec4,
    /// Colour x intensity.
    pub sun_radiance: Vec4,
    pub ambient: Vec4,
    pub sky_color: Vec4,
    /// `x`: exposure multiplier.
    pub exposure: Vec4,
}

const _: () = assert!(size_of::<FrameUniforms>() == 224);
const _: () = assert!(offset_of!(FrameUniforms, view) == 64);
const _: () = assert!(offset_of!(FrameUniforms, camera_position) == 128);
const _: () = assert!(offset_of!(FrameUniforms, exposure) == 208);

/// Push constants of a mesh draw (`DrawPush`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct DrawPush {
    pub model: Mat4,
    /// rgb linear albedo, a perceptual roughness.
    pub albedo_roughness: Vec4,
    /// `x`: metallic.
    pub metallic: Vec4,
}

const _: () = assert!(size_of::<DrawPush>() == 96);
const _: () = assert!(size_of::<DrawPush>() <= 128, "lavapipe allows 128 bytes of push constants");
const _: () = assert!(offset_of!(DrawPush, albedo_roughness) == 64);
