//! The frames in flight: one [`FrameResources`] per slot, taken in turn, with the descriptor
//! pool their frame sets come from and the CPU timeline of the frame each slot is running.
//! A slot is reserved by `Renderer::begin_frame` (after waiting for its previous frame) and
//! consumed by the next submit.

use crate::render::cpu_timeline::CpuTimeline;
use crate::render::frame::{frame_set_layout, FrameResources};
use crate::vk::descriptor::{DescriptorPool, DescriptorSetLayout};
use crate::vk::{Device, VkError, VkResult};
use ash::vk;
use std::sync::Arc;

/// Teardown: the frames (whose sets come from `_descriptors`) drop before the pool and layout.
pub struct FrameSlots {
    frames: Vec<FrameResources>,
    /// The slot whose turn is next.
    next: usize,
    /// The slot `begin_frame` reserved for the next submit.
    reserved: Option<usize>,
    /// The CPU steps of the frame in flight in each slot, until it is reported.
    cpu_timelines: Vec<Option<CpuTimeline>>,
    _descriptors: DescriptorPool,
    layout: DescriptorSetLayout,
}

impl FrameSlots {
    pub fn new(device: &Arc<Device>, frames_in_flight: usize) -> VkResult<FrameSlots> {
        let layout = frame_set_layout(device)?;
        let n = frames_in_flight.max(1);
        let descriptors = DescriptorPool::new(
            device,
            "frames",
            n as u32,
            &[(vk::DescriptorType::UNIFORM_BUFFER, n as u32), (vk::DescriptorType::STORAGE_BUFFER, 4 * n as u32)],
        )?;
        let frames =
            (0..n).map(|i| FrameResources::new(device, i, &layout, &descriptors)).collect::<VkResult<Vec<_>>>()?;
        Ok(FrameSlots {
            frames,
            next: 0,
            reserved: None,
            cpu_timelines: vec![None; n],
            _descriptors: descriptors,
            layout,
        })
    }

    /// How many frames may be in flight (the number of slots).
    #[allow(clippy::len_without_is_empty, reason = "there is always at least one slot")]
    pub fn len(&self) -> usize {
        self.frames.len()
    }

    /// The layout of every slot's frame set (set 0 of the passes' pipelines).
    pub fn set_layout(&self) -> &DescriptorSetLayout {
        &self.layout
    }

    /// The slot already reserved for the next submit, if any.
    pub fn reserved(&self) -> Option<usize> {
        self.reserved
    }

    /// Takes the next slot in turn; the caller waits for its previous frame, then [`reserve`]s it.
    ///
    /// [`reserve`]: FrameSlots::reserve
    pub fn advance(&mut self) -> usize {
        let slot = self.next;
        self.next = (self.next + 1) % self.frames.len();
        slot
    }

    pub fn reserve(&mut self, slot: usize) {
        self.reserved = Some(slot);
    }

    /// The reserved slot, for the submit that uses it.
    pub fn take_reserved(&mut self) -> VkResult<usize> {
        self.reserved.take().ok_or_else(|| VkError::Internal("no frame slot reserved".into()))
    }

    pub fn get(&self, slot: usize) -> &FrameResources {
        &self.frames[slot]
    }

    pub fn get_mut(&mut self, slot: usize) -> &mut FrameResources {
        &mut self.frames[slot]
    }

    /// Keeps the CPU steps of the frame just submitted from `slot` until it is reported.
    pub fn keep_cpu_timeline(&mut self, slot: usize, cpu: CpuTimeline) {
        self.cpu_timelines[slot] = Some(cpu);
    }

    pub fn take_cpu_timeline(&mut self, slot: usize) -> Option<CpuTimeline> {
        self.cpu_timelines[slot].take()
    }
}
