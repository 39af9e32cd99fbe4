//! The frame's uniform block: camera, viewport, fog, tonemap operator and counts, as the
//! shaders read them (`FrameUniforms` in shared.glsl).

use crate::render::gpu_types::{FrameUniforms, FOG_EXPONENTIAL, FOG_EXPONENTIAL_SQUARED, FOG_LINEAR, FOG_NONE};
use crate::render::scene_input::RenderScene;
use crate::scene::{Fog, FogMode, TonemapOperator};
use ash::vk;
use glam::{UVec4, Vec4};

/// The uniforms of `scene` at `extent` with `lights` lights and `objects` objects; the renderer
/// fills in what depends on bound resources (sky, environment mips, tile columns).
pub fn frame_uniforms(scene: &RenderScene, extent: vk::Extent2D, lights: usize, objects: usize) -> FrameUniforms {
    let (w, h) = (extent.width as f32, extent.height.max(1) as f32);
    let view_proj = scene.camera.view_projection(w / h);
    let projection = scene.camera.projection(w / h);
    let (fog_color, fog_params) = fog_uniforms(scene.fog.as_ref());
    FrameUniforms {
        view_proj,
        inverse_view_proj: view_proj.inverse(),
        view: scene.camera.view(),
        camera_position: scene.camera.position().extend(1.0),
        ambient: scene.ambient.extend(0.0),
        sky_color: scene.sky_color.extend(1.0),
        exposure: Vec4::new(scene.exposure, 0.0, 0.0, 0.0),
        counts: UVec4::new(lights as u32, objects as u32, 0, 0),
        viewport: Vec4::new(w, h, 1.0 / w, 1.0 / h),
        projection,
        inverse_projection: projection.inverse(),
        fog_color,
        fog_params,
        post: UVec4::new(
            tonemap_operator(scene.tonemap),
            0,
            u32::from(scene.transparent_background),
            u32::from(scene.sample_viewer_sky),
        ),
        fog_height: scene
            .fog
            .and_then(|f| f.height)
            .map_or(Vec4::ZERO, |h| Vec4::new(h.base, h.falloff.max(1e-4), h.density, 1.0)),
        environment: crate::render::ibl::look_uniform(None, 0.0),
        previous_view_proj: view_proj,
        temporal: Vec4::ZERO,
    }
}

/// The operator's number in tonemap.frag's switch (`TONEMAP_*`, shared with the shaders).
pub(crate) fn tonemap_operator(op: TonemapOperator) -> u32 {
    use crate::shaders::constants as c;
    match op {
        TonemapOperator::None => c::TONEMAP_NONE,
        TonemapOperator::Reinhard => c::TONEMAP_REINHARD,
        TonemapOperator::Aces => c::TONEMAP_ACES,
        TonemapOperator::Agx => c::TONEMAP_AGX,
        TonemapOperator::Uncharted2 => c::TONEMAP_UNCHARTED2,
        TonemapOperator::KhronosNeutral => c::TONEMAP_KHRONOS_NEUTRAL,
        TonemapOperator::AcesHill => c::TONEMAP_ACES_HILL,
        TonemapOperator::AcesHillExposureBoost => c::TONEMAP_ACES_HILL_EXPOSURE_BOOST,
    }
}

/// The fog's mode as the composite shader numbers it (`FOG_*`).
pub(crate) fn fog_mode(fog: Option<&Fog>) -> u32 {
    fog_uniforms(fog).0.w as u32
}

/// (colour with the mode in w, parameters) of the fog, as the composite shader reads them.
fn fog_uniforms(fog: Option<&Fog>) -> (Vec4, Vec4) {
    let Some(fog) = fog else { return (Vec4::new(0.0, 0.0, 0.0, FOG_NONE), Vec4::ZERO) };
    match fog.mode {
        FogMode::Linear { start, end } => (fog.color.extend(FOG_LINEAR), Vec4::new(start, end, 0.0, 0.0)),
        FogMode::Exponential { density } => (fog.color.extend(FOG_EXPONENTIAL), Vec4::new(0.0, 0.0, density, 0.0)),
        FogMode::ExponentialSquared { density } => {
            (fog.color.extend(FOG_EXPONENTIAL_SQUARED), Vec4::new(0.0, 0.0, density, 0.0))
        }
    }
}
