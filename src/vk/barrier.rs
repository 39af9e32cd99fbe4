//! Synchronization2 barriers from named accesses. Every barrier in piazza goes through here:
//! the validation layers (1.3.239) do not see hazards on dynamic-rendering attachments, so this
//! small table, and its tests, are what keeps those right.

use ash::vk;
use std::cell::Cell;
use std::rc::Rc;

/// How an image was last used. It lives with the image's owner (a render target, the shadow
/// maps, a pass's own image), so it carries over to the next frame and is forgotten with the
/// image's contents; the frame graph holds a second handle to it for the frame, so the passes
/// keep borrowing the owner while the graph moves the image from access to access.
pub type ImageState = Rc<Cell<ImageAccess>>;

/// How a buffer was last used; `None`: not since it was made (nothing to wait for).
pub type BufferState = Rc<Cell<Option<BufferAccess>>>;

/// One way a pass uses an image; it fixes the stages, the access mask and the layout.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ImageAccess {
    /// Contents are discarded (first use, or the old contents do not matter).
    #[default]
    Undefined,
    ColorAttachmentWrite,
    /// Depth tested and written.
    DepthAttachmentWrite,
    /// Sampled by a fragment shader (full-screen passes, materials).
    FragmentSampled,
    /// Depth tested without writes and sampled by the same pass's fragment shader: a full-screen
    /// pass bounded to the pixels geometry covers (`pass::record_fullscreen_on_geometry`).
    DepthTestedSampled,
    /// Sampled by a compute shader.
    ComputeSampled,
    /// Read and written as a storage image by a compute shader.
    ComputeStorage,
    TransferSrc,
    TransferDst,
    /// A swapchain image just acquired: its contents are discarded, and the transition waits
    /// for the acquire semaphore, which the frame's submit waits on at ALL_TRANSFER.
    SwapchainAcquired,
    Present,
}

impl ImageAccess {
    pub fn stages(self) -> vk::PipelineStageFlags2 {
        use vk::PipelineStageFlags2 as S;
        match self {
            Self::Undefined => S::NONE,
            Self::ColorAttachmentWrite => S::COLOR_ATTACHMENT_OUTPUT,
            Self::DepthAttachmentWrite => S::EARLY_FRAGMENT_TESTS | S::LATE_FRAGMENT_TESTS,
            Self::FragmentSampled => S::FRAGMENT_SHADER,
            Self::DepthTestedSampled => S::EARLY_FRAGMENT_TESTS | S::LATE_FRAGMENT_TESTS | S::FRAGMENT_SHADER,
            Self::ComputeSampled | Self::ComputeStorage => S::COMPUTE_SHADER,
            Self::TransferSrc | Self::TransferDst | Self::SwapchainAcquired => S::ALL_TRANSFER,
            // The semaphore wait before present covers it; nothing runs after.
            Self::Present => S::NONE,
        }
    }

    pub fn access(self) -> vk::AccessFlags2 {
        use vk::AccessFlags2 as A;
        match self {
            Self::Undefined | Self::Present | Self::SwapchainAcquired => A::NONE,
            // Read too: blending and load-op LOAD read the attachment.
            Self::ColorAttachmentWrite => A::COLOR_ATTACHMENT_READ | A::COLOR_ATTACHMENT_WRITE,
            Self::DepthAttachmentWrite => A::DEPTH_STENCIL_ATTACHMENT_READ | A::DEPTH_STENCIL_ATTACHMENT_WRITE,
            Self::FragmentSampled | Self::ComputeSampled => A::SHADER_SAMPLED_READ,
            Self::DepthTestedSampled => A::DEPTH_STENCIL_ATTACHMENT_READ | A::SHADER_SAMPLED_READ,
            Self::ComputeStorage => A::SHADER_STORAGE_READ | A::SHADER_STORAGE_WRITE,
            Self::TransferSrc => A::TRANSFER_READ,
            Self::TransferDst => A::TRANSFER_WRITE,
        }
    }

    pub fn layout(self) -> vk::ImageLayout {
        use vk::ImageLayout as L;
        match self {
            Self::Undefined | Self::SwapchainAcquired => L::UNDEFINED,
            Self::ColorAttachmentWrite => L::COLOR_ATTACHMENT_OPTIMAL,
            Self::DepthAttachmentWrite => L::DEPTH_ATTACHMENT_OPTIMAL,
            Self::FragmentSampled | Self::ComputeSampled => L::SHADER_READ_ONLY_OPTIMAL,
            // Core since 1.0 and valid for depth-only formats (DEPTH_READ_ONLY_OPTIMAL would need
            // the separateDepthStencilLayouts feature).
            Self::DepthTestedSampled => L::DEPTH_STENCIL_READ_ONLY_OPTIMAL,
            Self::ComputeStorage => L::GENERAL,
            Self::TransferSrc => L::TRANSFER_SRC_OPTIMAL,
            Self::TransferDst => L::TRANSFER_DST_OPTIMAL,
            Self::Present => L::PRESENT_SRC_KHR,
        }
    }
}

/// One way a pass uses a buffer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BufferAccess {
    TransferDst,
    TransferSrc,
    /// Vertex and index fetch.
    VertexInput,
    /// Vertex and index fetch, and storage reads in vertex shaders: the mesh pool, where the
    /// G-buffer reads deformed meshes' positions of the frame before.
    VertexInputAndStorage,
    /// Uniform or storage reads in vertex, fragment or compute shaders.
    ShaderRead,
    HostRead,
    /// Storage reads and writes (atomics) in compute shaders.
    ComputeReadWrite,
    /// Indirect draw commands and counts read by `vkCmdDrawIndexedIndirectCount`.
    IndirectRead,
}

impl BufferAccess {
    pub fn stages(self) -> vk::PipelineStageFlags2 {
        use vk::PipelineStageFlags2 as S;
        match self {
            Self::TransferDst | Self::TransferSrc => S::ALL_TRANSFER,
            Self::VertexInput => S::VERTEX_INPUT,
            Self::VertexInputAndStorage => S::VERTEX_INPUT | S::VERTEX_SHADER,
            Self::ShaderRead => S::VERTEX_SHADER | S::FRAGMENT_SHADER | S::COMPUTE_SHADER,
            Self::HostRead => S::HOST,
            Self::ComputeReadWrite => S::COMPUTE_SHADER,
            Self::IndirectRead => S::DRAW_INDIRECT,
        }
    }

    pub fn access(self) -> vk::AccessFlags2 {
        use vk::AccessFlags2 as A;
        match self {
            Self::TransferDst => A::TRANSFER_WRITE,
            Self::TransferSrc => A::TRANSFER_READ,
            Self::VertexInput => A::VERTEX_ATTRIBUTE_READ | A::INDEX_READ,
            Self::VertexInputAndStorage => A::VERTEX_ATTRIBUTE_READ | A::INDEX_READ | A::SHADER_STORAGE_READ,
            Self::ShaderRead => A::UNIFORM_READ | A::SHADER_STORAGE_READ,
            Self::HostRead => A::HOST_READ,
            Self::ComputeReadWrite => A::SHADER_STORAGE_READ | A::SHADER_STORAGE_WRITE,
            Self::IndirectRead => A::INDIRECT_COMMAND_READ,
        }
    }
}

/// A transition of `range` of `image` from one access to the next.
pub fn image_barrier(
    image: vk::Image,
    range: vk::ImageSubresourceRange,
    from: ImageAccess,
    to: ImageAccess,
) -> vk::ImageMemoryBarrier2<'static> {
    vk::ImageMemoryBarrier2::default()
        .src_stage_mask(from.stages())
        .src_access_mask(from.access())
        .dst_stage_mask(to.stages())
        .dst_access_mask(to.access())
        .old_layout(from.layout())
        .new_layout(to.layout())
        .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .image(image)
        .subresource_range(range)
}

/// A dependency between two uses of the whole of `buffer`.
pub fn buffer_barrier(buffer: vk::Buffer, from: BufferAccess, to: BufferAccess) -> vk::BufferMemoryBarrier2<'static> {
    vk::BufferMemoryBarrier2::default()
        .src_stage_mask(from.stages())
        .src_access_mask(from.access())
        .dst_stage_mask(to.stages())
        .dst_access_mask(to.access())
        .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .buffer(buffer)
        .offset(0)
        .size(vk::WHOLE_SIZE)
}

/// Records one `vkCmdPipelineBarrier2` with all of `memory`, `images` and `buffers`.
pub fn cmd_barriers(
    device: &ash::Device,
    cmd: vk::CommandBuffer,
    memory: &[vk::MemoryBarrier2],
    images: &[vk::ImageMemoryBarrier2],
    buffers: &[vk::BufferMemoryBarrier2],
) {
    if memory.is_empty() && images.is_empty() && buffers.is_empty() {
        return;
    }
    let dependency = vk::DependencyInfo::default()
        .memory_barriers(memory)
        .image_memory_barriers(images)
        .buffer_memory_barriers(buffers);
    // SAFETY: `cmd` is recording; the barriers name live handles.
    unsafe { device.cmd_pipeline_barrier2(cmd, &dependency) };
}

#[cfg(test)]
mod tests {
    use super::*;
    use vk::AccessFlags2 as A;
    use vk::PipelineStageFlags2 as S;

    const ALL: [ImageAccess; 11] = [
        ImageAccess::Undefined,
        ImageAccess::ColorAttachmentWrite,
        ImageAccess::DepthAttachmentWrite,
        ImageAccess::FragmentSampled,
        ImageAccess::DepthTestedSampled,
        ImageAccess::ComputeSampled,
        ImageAccess::ComputeStorage,
        ImageAccess::TransferSrc,
        ImageAccess::TransferDst,
        ImageAccess::SwapchainAcquired,
        ImageAccess::Present,
    ];

    fn range() -> vk::ImageSubresourceRange {
        vk::ImageSubresourceRange::default().aspect_mask(vk::ImageAspectFlags::COLOR).level_count(1).layer_count(1)
    }

    #[test]
    fn rendered_colour_is_visible_to_the_fragment_shader_that_samples_it() {
        let b =
            image_barrier(vk::Image::null(), range(), ImageAccess::ColorAttachmentWrite, ImageAccess::FragmentSampled);
        assert_eq!(b.src_stage_mask, S::COLOR_ATTACHMENT_OUTPUT);
        assert!(b.src_access_mask.contains(A::COLOR_ATTACHMENT_WRITE));
        assert_eq!(b.dst_stage_mask, S::FRAGMENT_SHADER);
        assert_eq!(b.dst_access_mask, A::SHADER_SAMPLED_READ);
        assert_eq!(
            (b.old_layout, b.new_layout),
            (vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL, vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL)
        );
    }

    #[test]
    fn depth_writes_are_ordered_at_both_fragment_test_stages() {
        let b =
            image_barrier(vk::Image::null(), range(), ImageAccess::DepthAttachmentWrite, ImageAccess::FragmentSampled);
        assert!(b.src_stage_mask.contains(S::EARLY_FRAGMENT_TESTS | S::LATE_FRAGMENT_TESTS));
        assert!(b.src_access_mask.contains(A::DEPTH_STENCIL_ATTACHMENT_WRITE));
    }

    #[test]
    fn a_depth_bounded_pass_waits_for_depth_writes_and_keeps_a_layout_both_uses_accept() {
        let b = image_barrier(
            vk::Image::null(),
            range(),
            ImageAccess::DepthAttachmentWrite,
            ImageAccess::DepthTestedSampled,
        );
        assert!(b.dst_stage_mask.contains(S::EARLY_FRAGMENT_TESTS | S::FRAGMENT_SHADER));
        assert!(b.dst_access_mask.contains(A::DEPTH_STENCIL_ATTACHMENT_READ | A::SHADER_SAMPLED_READ));
        assert!(!b.dst_access_mask.intersects(A::DEPTH_STENCIL_ATTACHMENT_WRITE));
        assert_eq!(b.new_layout, vk::ImageLayout::DEPTH_STENCIL_READ_ONLY_OPTIMAL);
    }

    #[test]
    fn every_writing_access_names_a_stage_so_its_writes_can_be_made_available() {
        let writes =
            A::COLOR_ATTACHMENT_WRITE | A::DEPTH_STENCIL_ATTACHMENT_WRITE | A::SHADER_STORAGE_WRITE | A::TRANSFER_WRITE;
        for a in ALL {
            if a.access().intersects(writes) {
                assert_ne!(a.stages(), S::NONE, "{a:?} writes but has no stage");
            }
        }
    }

    #[test]
    fn every_access_has_a_stage_consistent_with_its_access_mask() {
        for a in ALL {
            if a == ImageAccess::SwapchainAcquired {
                continue; // an execution dependency on the acquire semaphore, with no memory access
            }
            assert_eq!(a.stages() == S::NONE, a.access() == A::NONE, "{a:?}");
        }
    }

    #[test]
    fn an_acquired_swapchain_image_is_transitioned_after_the_acquire_semaphore_wait() {
        let b = image_barrier(vk::Image::null(), range(), ImageAccess::SwapchainAcquired, ImageAccess::TransferDst);
        // The submit waits on the acquire semaphore at ALL_TRANSFER; the barrier's source scope
        // must include that stage, or the layout transition could run before the image is ours.
        assert_eq!(b.src_stage_mask, S::ALL_TRANSFER);
        assert_eq!(b.old_layout, vk::ImageLayout::UNDEFINED);
    }

    #[test]
    fn undefined_discards_and_present_hands_off_to_the_presentation_engine() {
        let b = image_barrier(vk::Image::null(), range(), ImageAccess::Undefined, ImageAccess::ColorAttachmentWrite);
        assert_eq!(b.old_layout, vk::ImageLayout::UNDEFINED);
        assert_eq!(b.src_access_mask, A::NONE);
        let p = image_barrier(vk::Image::null(), range(), ImageAccess::ColorAttachmentWrite, ImageAccess::Present);
        assert_eq!(p.new_layout, vk::ImageLayout::PRESENT_SRC_KHR);
    }

    #[test]
    fn uploads_are_visible_to_vertex_fetch() {
        let b = buffer_barrier(vk::Buffer::null(), BufferAccess::TransferDst, BufferAccess::VertexInput);
        assert_eq!((b.src_stage_mask, b.src_access_mask), (S::ALL_TRANSFER, A::TRANSFER_WRITE));
        assert!(b.dst_access_mask.contains(A::VERTEX_ATTRIBUTE_READ | A::INDEX_READ));
        assert_eq!(b.size, vk::WHOLE_SIZE);
    }
}
