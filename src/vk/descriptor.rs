//! Descriptor set layouts, pools and the writes piazza uses.

use super::deferred::Retired;
use super::device::Device;
use super::error::{Context, VkResult};
use ash::vk;
use std::sync::Arc;

/// A descriptor set layout; one owner.
pub struct DescriptorSetLayout {
    pub raw: vk::DescriptorSetLayout,
    device: Arc<Device>,
}

impl DescriptorSetLayout {
    /// `bindings`: (binding, type, stages), one descriptor each.
    pub fn new(
        device: &Arc<Device>,
        name: &str,
        bindings: &[(u32, vk::DescriptorType, vk::ShaderStageFlags)],
    ) -> VkResult<DescriptorSetLayout> {
        let bindings: Vec<_> = bindings
            .iter()
            .map(|&(binding, ty, stages)| {
                vk::DescriptorSetLayoutBinding::default()
                    .binding(binding)
                    .descriptor_type(ty)
                    .descriptor_count(1)
                    .stage_flags(stages)
            })
            .collect();
        let info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings);
        // SAFETY: plain creation on a live device.
        let raw =
            unsafe { device.raw.create_descriptor_set_layout(&info, None) }.call("vkCreateDescriptorSetLayout")?;
        device.set_name(raw, name);
        Ok(DescriptorSetLayout { raw, device: device.clone() })
    }
}

impl Drop for DescriptorSetLayout {
    fn drop(&mut self) {
        self.device.retire(Retired::DescriptorSetLayout(self.raw));
    }
}

/// A descriptor pool; its sets live as long as it does. One owner.
pub struct DescriptorPool {
    pub raw: vk::DescriptorPool,
    device: Arc<Device>,
}

impl DescriptorPool {
    pub fn new(
        device: &Arc<Device>,
        name: &str,
        max_sets: u32,
        sizes: &[(vk::DescriptorType, u32)],
    ) -> VkResult<DescriptorPool> {
        let sizes: Vec<_> =
            sizes.iter().map(|&(ty, n)| vk::DescriptorPoolSize::default().ty(ty).descriptor_count(n)).collect();
        let info = vk::DescriptorPoolCreateInfo::default().max_sets(max_sets).pool_sizes(&sizes);
        // SAFETY: plain creation on a live device.
        let raw = unsafe { device.raw.create_descriptor_pool(&info, None) }.call("vkCreateDescriptorPool")?;
        device.set_name(raw, name);
        Ok(DescriptorPool { raw, device: device.clone() })
    }

    pub fn allocate(&self, layout: &DescriptorSetLayout, name: &str) -> VkResult<vk::DescriptorSet> {
        let layouts = [layout.raw];
        let info = vk::DescriptorSetAllocateInfo::default().descriptor_pool(self.raw).set_layouts(&layouts);
        // SAFETY: the pool is externally synchronised by its owner.
        let set = unsafe { self.device.raw.allocate_descriptor_sets(&info) }.call("vkAllocateDescriptorSets")?[0];
        self.device.set_name(set, name);
        Ok(set)
    }
}

impl Drop for DescriptorPool {
    fn drop(&mut self) {
        self.device.retire(Retired::DescriptorPool(self.raw));
    }
}

/// One descriptor write, as piazza uses them.
pub enum Write {
    UniformBuffer {
        binding: u32,
        buffer: vk::Buffer,
        range: u64,
    },
    StorageBuffer {
        binding: u32,
        buffer: vk::Buffer,
        range: u64,
    },
    SampledImage {
        binding: u32,
        view: vk::ImageView,
        sampler: vk::Sampler,
    },
    /// A depth image sampled by a pass that also depth-tests against it (read-only), in
    /// DEPTH_STENCIL_READ_ONLY_OPTIMAL when used (`ImageAccess::DepthTestedSampled`).
    SampledTestedDepth {
        binding: u32,
        view: vk::ImageView,
        sampler: vk::Sampler,
    },
    /// A storage image, in GENERAL layout when used.
    StorageImage {
        binding: u32,
        view: vk::ImageView,
    },
}

/// Writes `writes` into `set`. The set must not be in use by a pending frame.
pub fn update_set(device: &Device, set: vk::DescriptorSet, writes: &[Write]) {
    let buffers: Vec<[vk::DescriptorBufferInfo; 1]> = writes
        .iter()
        .map(|w| match *w {
            Write::UniformBuffer { buffer, range, .. } | Write::StorageBuffer { buffer, range, .. } => {
                [vk::DescriptorBufferInfo::default().buffer(buffer).offset(0).range(range)]
            }
            Write::SampledImage { .. } | Write::SampledTestedDepth { .. } | Write::StorageImage { .. } => {
                [vk::DescriptorBufferInfo::default()]
            }
        })
        .collect();
    let images: Vec<[vk::DescriptorImageInfo; 1]> = writes
        .iter()
        .map(|w| match *w {
            Write::SampledImage { view, sampler, .. } => [vk::DescriptorImageInfo::default()
                .image_view(view)
                .sampler(sampler)
                .image_layout(vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL)],
            Write::SampledTestedDepth { view, sampler, .. } => [vk::DescriptorImageInfo::default()
                .image_view(view)
                .sampler(sampler)
                .image_layout(vk::ImageLayout::DEPTH_STENCIL_READ_ONLY_OPTIMAL)],
            Write::StorageImage { view, .. } => {
                [vk::DescriptorImageInfo::default().image_view(view).image_layout(vk::ImageLayout::GENERAL)]
            }
            _ => [vk::DescriptorImageInfo::default()],
        })
        .collect();
    let vk_writes: Vec<vk::WriteDescriptorSet> = writes
        .iter()
        .enumerate()
        .map(|(i, w)| {
            let base = vk::WriteDescriptorSet::default().dst_set(set);
            match *w {
                Write::UniformBuffer { binding, .. } => base
                    .dst_binding(binding)
                    .descriptor_type(vk::DescriptorType::UNIFORM_BUFFER)
                    .buffer_info(&buffers[i]),
                Write::StorageBuffer { binding, .. } => base
                    .dst_binding(binding)
                    .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
                    .buffer_info(&buffers[i]),
                Write::SampledImage { binding, .. } | Write::SampledTestedDepth { binding, .. } => base
                    .dst_binding(binding)
                    .descriptor_type(vk::DescriptorType::COMBINED_IMAGE_SAMPLER)
                    .image_info(&images[i]),
                Write::StorageImage { binding, .. } => {
                    base.dst_binding(binding).descriptor_type(vk::DescriptorType::STORAGE_IMAGE).image_info(&images[i])
                }
            }
        })
        .collect();
    // SAFETY: the infos borrow vectors alive for the call; the caller guarantees the set is idle.
    unsafe { device.raw.update_descriptor_sets(&vk_writes, &[]) };
}
