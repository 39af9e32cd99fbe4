//! Deferred destruction: an owner's `Drop` hands its handle here, tagged with the frame being
//! recorded, and it is destroyed once that frame's fence has signalled (Granite's scheme). Only
//! resize, shader reload and shutdown wait for the whole device.

use ash::vk;
use gpu_allocator::vulkan::{Allocation, Allocator};

/// A handle whose owner is gone but which a frame in flight may still use.
pub enum Retired {
    Buffer(vk::Buffer, Allocation),
    Image(vk::Image, Allocation),
    /// An image bound to memory it shares with others ([`super::memory::SharedMemory`]), which
    /// is retired on its own once no image holds it.
    SharedImage(vk::Image),
    /// Memory several images were bound to.
    Memory(Allocation),
    ImageView(vk::ImageView),
    Sampler(vk::Sampler),
    ShaderModule(vk::ShaderModule),
    Pipeline(vk::Pipeline),
    PipelineCache(vk::PipelineCache),
    PipelineLayout(vk::PipelineLayout),
    DescriptorSetLayout(vk::DescriptorSetLayout),
    DescriptorPool(vk::DescriptorPool),
    QueryPool(vk::QueryPool),
    CommandPool(vk::CommandPool),
    Fence(vk::Fence),
    Semaphore(vk::Semaphore),
}

/// Retired handles in the order they were retired, each with the frame that last used it.
#[derive(Default)]
pub struct RetireQueue {
    entries: Vec<(u64, Retired)>,
}

impl RetireQueue {
    pub fn push(&mut self, frame: u64, handle: Retired) {
        self.entries.push((frame, handle));
    }

    pub fn len(&self) -> usize {
        self.entries.len()
    }

    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// Removes the handles whose last frame is `<= completed`, oldest first.
    pub fn take_completed(&mut self, completed: u64) -> Vec<Retired> {
        let (done, pending): (Vec<_>, Vec<_>) = self.entries.drain(..).partition(|(f, _)| *f <= completed);
        self.entries = pending;
        done.into_iter().map(|(_, r)| r).collect()
    }

    pub fn take_all(&mut self) -> Vec<Retired> {
        self.entries.drain(..).map(|(_, r)| r).collect()
    }
}

/// Destroys one retired handle.
///
/// # Safety
/// No submitted work that uses `handle` may still be executing.
pub unsafe fn destroy(device: &ash::Device, allocator: &mut Allocator, handle: Retired) {
    // SAFETY: guaranteed by the caller; each handle was created from `device`.
    unsafe {
        match handle {
            Retired::Buffer(b, a) => {
                device.destroy_buffer(b, None);
                free(allocator, a);
            }
            Retired::Image(i, a) => {
                device.destroy_image(i, None);
                free(allocator, a);
            }
            Retired::SharedImage(i) => device.destroy_image(i, None),
            Retired::Memory(a) => free(allocator, a),
            Retired::ImageView(v) => device.destroy_image_view(v, None),
            Retired::Sampler(s) => device.destroy_sampler(s, None),
            Retired::ShaderModule(m) => device.destroy_shader_module(m, None),
            Retired::Pipeline(p) => device.destroy_pipeline(p, None),
            Retired::PipelineCache(c) => device.destroy_pipeline_cache(c, None),
            Retired::PipelineLayout(l) => device.destroy_pipeline_layout(l, None),
            Retired::DescriptorSetLayout(l) => device.destroy_descriptor_set_layout(l, None),
            Retired::DescriptorPool(p) => device.destroy_descriptor_pool(p, None),
            Retired::QueryPool(q) => device.destroy_query_pool(q, None),
            Retired::CommandPool(p) => device.destroy_command_pool(p, None),
            Retired::Fence(f) => device.destroy_fence(f, None),
            Retired::Semaphore(s) => device.destroy_semaphore(s, None),
        }
    }
}

fn free(allocator: &mut Allocator, allocation: Allocation) {
    if let Err(e) = allocator.free(allocation) {
        log::error!("freeing GPU memory: {e}");
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ash::vk::Handle;

    fn fence(n: u64) -> Retired {
        Retired::Fence(vk::Fence::from_raw(n))
    }

    fn ids(v: &[Retired]) -> Vec<u64> {
        v.iter().map(|r| if let Retired::Fence(f) = r { f.as_raw() } else { 0 }).collect()
    }

    #[test]
    fn releases_only_handles_of_completed_frames_in_retire_order() {
        let mut q = RetireQueue::default();
        q.push(1, fence(10));
        q.push(3, fence(30));
        q.push(2, fence(20));
        q.push(1, fence(11));
        assert!(q.take_completed(0).is_empty());
        assert_eq!(ids(&q.take_completed(2)), [10, 20, 11]);
        assert_eq!(q.len(), 1);
        assert_eq!(ids(&q.take_all()), [30]);
        assert!(q.is_empty());
    }
}
