//! What every pass's declaration borrows for one frame: the frame's inputs and the ids its
//! shared resources have in the frame's graph. Passes depend on this; it depends on no pass.

use crate::render::frame_prep::FramePrep;
use crate::render::gpu_scene::GpuScene;
use crate::render::scene_input::RenderScene;
use crate::render::shadow::maps::{ShadowIds, ShadowMaps};
use crate::render::targets::{TargetIds, Targets};
use crate::vk::Device;
use ash::vk;
use std::sync::Arc;

#[derive(Clone, Copy)]
pub struct FrameRefs<'a> {
    pub device: &'a Arc<Device>,
    /// The frame slot being recorded, and the device's frame number.
    pub slot: usize,
    pub number: u64,
    /// Set 0 of every pass: the frame's uniforms.
    pub set: vk::DescriptorSet,
    pub scene: &'a RenderScene,
    pub prep: &'a FramePrep,
    pub gpu: &'a GpuScene,
    pub targets: &'a Targets,
    pub shadow_maps: &'a ShadowMaps,
    pub ids: TargetIds,
    pub shadows: ShadowIds,
}
