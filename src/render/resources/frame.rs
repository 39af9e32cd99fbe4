//! What one frame in flight owns: its command buffer, fence, and a ring slot of mapped buffers
//! (uniforms, lights, per-object data) with the descriptor set that points at them.

use crate::render::gpu_types::{FrameUniforms, GpuLight, ObjectData, ShadowView};
use crate::render::object_store::SlotWrites;
use crate::vk::command::{CommandPool, Fence, Semaphore};
use crate::vk::descriptor::{update_set, DescriptorPool, DescriptorSetLayout, Write};
use crate::vk::error::Context as _;
use crate::vk::pipeline_stats::PipelineStatsQueries;
use crate::vk::query::TimestampQueries;
use crate::vk::swapchain::PresentMethod;
use crate::vk::{Buffer, BufferDesc, Device, VkResult};
use ash::vk;
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

/// The swapchain image a frame ends in, and the semaphore that says it is done.
#[derive(Clone, Copy, Debug)]
pub struct PresentTarget {
    pub image: vk::Image,
    /// A colour view of `image`, for [`PresentMethod::Draw`].
    pub view: vk::ImageView,
    pub format: vk::Format,
    pub extent: vk::Extent2D,
    /// Blit, or draw where the swapchain does not allow a blit (see `vk::swapchain`).
    pub method: PresentMethod,
    /// Signalled when the frame has written `image` (the swapchain's per-image semaphore).
    pub render_finished: vk::Semaphore,
}

/// Timestamp spans per frame: passes and their children, with room to spare.
const SPANS_PER_FRAME: u32 = 128;
/// Initial capacities; buffers grow (to the next power of two) when a scene needs more.
const INITIAL_LIGHTS: usize = 64;
const INITIAL_OBJECTS: usize = 256;
/// A 1280x720 screen's tiles with a few lights each.
const INITIAL_TILE_WORDS: usize = 16384;

/// Frame set bindings (`BINDING_*` in shared.glsl).
pub const BINDING_FRAME_UNIFORMS: u32 = 0;
pub const BINDING_LIGHTS: u32 = 1;
pub const BINDING_OBJECTS: u32 = 2;
pub const BINDING_SHADOW_VIEWS: u32 = 3;
pub const BINDING_LIGHT_TILES: u32 = 4;
pub const BINDING_VERTICES: u32 = 5;

/// The frame set's layout: uniforms, lights, objects, shadow views, light tiles, and the mesh
/// pool's vertices (the G-buffer's vertex stage reads deformed meshes' last positions there).
pub fn frame_set_layout(device: &Arc<Device>) -> VkResult<DescriptorSetLayout> {
    use vk::ShaderStageFlags as S;
    DescriptorSetLayout::new(
        device,
        "frame",
        &[
            (BINDING_FRAME_UNIFORMS, vk::DescriptorType::UNIFORM_BUFFER, S::VERTEX | S::FRAGMENT | S::COMPUTE),
            (BINDING_LIGHTS, vk::DescriptorType::STORAGE_BUFFER, S::FRAGMENT | S::COMPUTE),
            (BINDING_OBJECTS, vk::DescriptorType::STORAGE_BUFFER, S::VERTEX),
            (BINDING_SHADOW_VIEWS, vk::DescriptorType::STORAGE_BUFFER, S::VERTEX | S::FRAGMENT),
            (BINDING_LIGHT_TILES, vk::DescriptorType::STORAGE_BUFFER, S::FRAGMENT),
            (BINDING_VERTICES, vk::DescriptorType::STORAGE_BUFFER, S::VERTEX),
        ],
    )
}

pub struct FrameResources {
    pub index: usize,
    pub cmd: vk::CommandBuffer,
    pub pool: CommandPool,
    /// Signalled when this slot's last submission has finished.
    pub fence: Fence,
    /// Signalled by the swapchain when the image this frame presents to may be written.
    pub image_available: Semaphore,
    pub uniforms: Buffer,
    pub lights: Buffer,
    pub objects: Buffer,
    pub shadow_views: Buffer,
    /// `LightTiles::words`: per-tile offsets and counts, then light indices.
    pub light_tiles: Buffer,
    pub set: vk::DescriptorSet,
    /// The mesh pool's vertex buffer the set names (null: none yet; the objects buffer stands
    /// in, read by no draw as there is no mesh).
    vertices: vk::Buffer,
    pub timestamps: Option<TimestampQueries>,
    /// Each span's pipeline statistics, where the device counts them (`None`: it cannot); the
    /// renderer resets and begins them only when asked (`Renderer::set_pipeline_stats`), so a
    /// frame without `--stats` records no query command.
    pub pipeline_stats: Option<PipelineStatsQueries>,
    /// The device frame number last submitted from this slot (0: never).
    pub submitted: u64,
}

fn mapped(device: &Arc<Device>, name: &str, size: usize, usage: vk::BufferUsageFlags) -> VkResult<Buffer> {
    Buffer::new(device, &BufferDesc { name, size: size as u64, usage, location: MemoryLocation::CpuToGpu })
}

impl FrameResources {
    /// Submits this slot's command buffer, signalling its fence. When presenting, the submit
    /// waits for the swapchain image (`image_available`, before the transfer or draw that
    /// writes it) and signals the image's `render_finished`. The fence is reset right before
    /// the submit: an error earlier in a frame leaves it signalled, so nothing waits on it
    /// forever.
    pub fn submit(&mut self, device: &Device, present: Option<&PresentTarget>) -> VkResult<()> {
        let cmd_info = vk::CommandBufferSubmitInfo::default().command_buffer(self.cmd);
        let waits = present.map(|_| {
            vk::SemaphoreSubmitInfo::default()
                .semaphore(self.image_available.raw)
                .stage_mask(vk::PipelineStageFlags2::ALL_TRANSFER)
        });
        let signals = present.map(|p| {
            vk::SemaphoreSubmitInfo::default()
                .semaphore(p.render_finished)
                .stage_mask(vk::PipelineStageFlags2::ALL_COMMANDS)
        });
        let submit = vk::SubmitInfo2::default()
            .command_buffer_infos(std::slice::from_ref(&cmd_info))
            .wait_semaphore_infos(waits.as_slice())
            .signal_semaphore_infos(signals.as_slice());
        self.fence.reset()?;
        // SAFETY: the queue is only used from the renderer's thread; the command buffer has
        // ended and nothing else of this slot is pending (its fence had signalled).
        unsafe { device.raw.queue_submit2(device.queue, &[submit], self.fence.raw) }.call("vkQueueSubmit2")
    }

    pub fn new(
        device: &Arc<Device>,
        index: usize,
        layout: &DescriptorSetLayout,
        descriptors: &DescriptorPool,
    ) -> VkResult<Self> {
        let pool = CommandPool::new(device, &format!("frame {index}"), vk::CommandPoolCreateFlags::TRANSIENT)?;
        let cmd = pool.allocate(&format!("frame {index}"))?;
        let storage = vk::BufferUsageFlags::STORAGE_BUFFER;
        let frame = FrameResources {
            index,
            cmd,
            pool,
            fence: Fence::new(device, &format!("frame {index}"), true)?,
            image_available: Semaphore::new(device, &format!("frame {index} image available"))?,
            uniforms: mapped(
                device,
                &format!("frame {index} uniforms"),
                size_of::<FrameUniforms>(),
                vk::BufferUsageFlags::UNIFORM_BUFFER,
            )?,
            lights: mapped(device, &format!("frame {index} lights"), INITIAL_LIGHTS * size_of::<GpuLight>(), storage)?,
            objects: mapped(
                device,
                &format!("frame {index} objects"),
                INITIAL_OBJECTS * size_of::<ObjectData>(),
                storage,
            )?,
            shadow_views: mapped(
                device,
                &format!("frame {index} shadow views"),
                64 * size_of::<ShadowView>(),
                storage,
            )?,
            light_tiles: mapped(device, &format!("frame {index} light tiles"), INITIAL_TILE_WORDS * 4, storage)?,
            set: descriptors.allocate(layout, &format!("frame {index}"))?,
            vertices: vk::Buffer::null(),
            timestamps: TimestampQueries::new(device, &format!("frame {index} timestamps"), SPANS_PER_FRAME)?,
            pipeline_stats: PipelineStatsQueries::new(
                device,
                &format!("frame {index} pipeline statistics"),
                SPANS_PER_FRAME,
            )?,
            submitted: 0,
        };
        frame.write_set(device);
        Ok(frame)
    }

    fn write_set(&self, device: &Device) {
        update_set(
            device,
            self.set,
            &[
                Write::UniformBuffer {
                    binding: BINDING_FRAME_UNIFORMS,
                    buffer: self.uniforms.raw,
                    range: self.uniforms.size,
                },
                Write::StorageBuffer { binding: BINDING_LIGHTS, buffer: self.lights.raw, range: self.lights.size },
                Write::StorageBuffer { binding: BINDING_OBJECTS, buffer: self.objects.raw, range: self.objects.size },
                Write::StorageBuffer {
                    binding: BINDING_SHADOW_VIEWS,
                    buffer: self.shadow_views.raw,
                    range: self.shadow_views.size,
                },
                Write::StorageBuffer {
                    binding: BINDING_LIGHT_TILES,
                    buffer: self.light_tiles.raw,
                    range: self.light_tiles.size,
                },
                Write::StorageBuffer {
                    binding: BINDING_VERTICES,
                    buffer: if self.vertices == vk::Buffer::null() { self.objects.raw } else { self.vertices },
                    range: vk::WHOLE_SIZE,
                },
            ],
        );
    }

    /// Writes this frame's uniforms, lights, objects, shadow views and light tiles, growing the
    /// buffers if the scene needs more room. Only called once the slot's fence has signalled, so
    /// the set is not in use.
    fn upload(&mut self, device: &Arc<Device>, data: &FrameData) -> VkResult<()> {
        let FrameData { uniforms, lights, objects: (objects, only), shadow_views, light_tiles, vertices } = *data;
        let index = self.index;
        // A new pool buffer (it grew) is named again, as a grown buffer of the slot's own is.
        let mut grown = vertices != self.vertices;
        self.vertices = vertices;
        grown |= fit(device, &mut self.lights, index, "lights", bytemuck::cast_slice(lights))?;
        grown |= crate::render::grow::write_objects(device, &mut self.objects, objects, only)?;
        grown |= fit(device, &mut self.shadow_views, index, "shadow views", bytemuck::cast_slice(shadow_views))?;
        grown |= fit(device, &mut self.light_tiles, index, "light tiles", bytemuck::cast_slice(light_tiles))?;
        if grown {
            self.write_set(device);
        }
        self.uniforms.write(0, bytemuck::bytes_of(uniforms))?;
        Ok(())
    }

    /// Starts this slot's frame once its fence has signalled: resets its command pool, writes
    /// its buffers (`data`), begins its command buffer and resets its timestamp queries.
    pub fn begin(&mut self, device: &Arc<Device>, data: &FrameData) -> VkResult<vk::CommandBuffer> {
        // SAFETY: the slot's fence has signalled, so its command buffer is no longer in use.
        unsafe { device.raw.reset_command_pool(self.pool.raw, vk::CommandPoolResetFlags::empty()) }
            .call("vkResetCommandPool")?;
        self.upload(device, data)?;
        let begin = vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
        // SAFETY: the pool was just reset, so `cmd` is in the initial state.
        unsafe { device.raw.begin_command_buffer(self.cmd, &begin) }.call("vkBeginCommandBuffer")?;
        if let Some(t) = self.timestamps.as_mut() {
            t.reset(self.cmd);
        }
        Ok(self.cmd)
    }
}

/// What a frame writes into its slot's buffers before recording.
pub struct FrameData<'a> {
    pub uniforms: &'a FrameUniforms,
    pub lights: &'a [GpuLight],
    /// Every object's matrices, and which of them this slot lacks (`None`: all).
    pub objects: (&'a [ObjectData], SlotWrites<'a>),
    pub shadow_views: &'a [ShadowView],
    /// `LightTiles::words`.
    pub light_tiles: &'a [u32],
    /// The mesh pool's vertex buffer (null: no mesh yet).
    pub vertices: vk::Buffer,
}

/// Writes `bytes` into the storage buffer `buffer`, first replacing it with one of the next
/// power-of-two size when they do not fit; true when it was replaced (the set must be rewritten).
fn fit(device: &Arc<Device>, buffer: &mut Buffer, frame: usize, what: &str, bytes: &[u8]) -> VkResult<bool> {
    let grown = bytes.len() as u64 > buffer.size;
    if grown {
        let size = bytes.len().next_power_of_two();
        *buffer = mapped(device, &format!("frame {frame} {what}"), size, vk::BufferUsageFlags::STORAGE_BUFFER)?;
    }
    buffer.write(0, bytes)?;
    Ok(grown)
}
