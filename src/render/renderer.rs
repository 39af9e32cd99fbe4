//! The renderer: owns the targets, the passes and the frames in flight, and records a frame as
//! the list of passes in DESIGN.md's order (those built so far).

use super::forward::ForwardPass;
use super::frame::FrameResources;
use super::gpu_types::FrameUniforms;
use super::pass::PassContext;
use super::present::{record_present_blit, PresentTarget};
use super::readback::{read_target, Pixels};
use super::scene_input::{MeshId, RenderScene};
use super::targets::Targets;
use super::tonemap::TonemapPass;
use crate::assets::upload::GpuMesh;
use crate::assets::MeshData;
use crate::vk::descriptor::{DescriptorPool, DescriptorSetLayout};
use crate::vk::error::Context as _;
use crate::vk::query::SpanTiming;
use crate::vk::{Device, VkError, VkResult};
use ash::vk;
use std::sync::Arc;
use std::time::Instant;

#[derive(Clone, Copy, Debug)]
pub struct RendererDesc {
    pub extent: vk::Extent2D,
    /// 2 for the viewer; headless rendering waits for each frame, so 1 is enough there.
    pub frames_in_flight: usize,
}

/// What one finished frame cost.
#[derive(Clone, Debug, Default)]
pub struct FrameReport {
    /// GPU time per pass, in the order recorded (children follow their parent).
    pub passes: Vec<SpanTiming>,
    /// CPU time spent recording and submitting, milliseconds.
    pub cpu_record_ms: f64,
}

impl FrameReport {
    /// The GPU milliseconds of the span named `name` (full path), if it was timed.
    pub fn gpu_ms(&self, name: &str) -> Option<f64> {
        self.passes.iter().find(|p| p.name == name).map(|p| p.ms)
    }
}

/// Teardown: fields drop in declaration order, every owner retiring its handles to the device,
/// which destroys them when it is dropped last.
pub struct Renderer {
    frames: Vec<FrameResources>,
    next_frame: usize,
    forward: ForwardPass,
    tonemap: TonemapPass,
    meshes: Vec<GpuMesh>,
    pub targets: Targets,
    _frame_descriptors: DescriptorPool,
    frame_layout: DescriptorSetLayout,
    /// The slot `begin_frame` reserved for the next submit.
    reserved: Option<usize>,
    /// Timings of the most recently completed frame.
    last_report: FrameReport,
    last_cpu_ms: f64,
    device: Arc<Device>,
}

impl Renderer {
    pub fn new(device: &Arc<Device>, desc: &RendererDesc) -> VkResult<Renderer> {
        let frame_layout = DescriptorSetLayout::new(
            device,
            "frame uniforms",
            &[(0, vk::DescriptorType::UNIFORM_BUFFER, vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT)],
        )?;
        let n = desc.frames_in_flight.max(1);
        let frame_descriptors =
            DescriptorPool::new(device, "frame uniforms", n as u32, &[(vk::DescriptorType::UNIFORM_BUFFER, n as u32)])?;
        let frames = (0..n)
            .map(|i| FrameResources::new(device, i, &frame_layout, &frame_descriptors))
            .collect::<VkResult<Vec<_>>>()?;
        let targets = Targets::new(device, desc.extent)?;
        Ok(Renderer {
            frames,
            next_frame: 0,
            forward: ForwardPass::new(device, &frame_layout)?,
            tonemap: TonemapPass::new(device, &frame_layout, &targets)?,
            meshes: Vec::new(),
            targets,
            _frame_descriptors: frame_descriptors,
            frame_layout,
            reserved: None,
            last_report: FrameReport::default(),
            last_cpu_ms: 0.0,
            device: device.clone(),
        })
    }

    pub fn device(&self) -> &Arc<Device> {
        &self.device
    }

    pub fn extent(&self) -> vk::Extent2D {
        self.targets.extent
    }

    /// Uploads `mesh` and returns the id draws refer to it by.
    pub fn add_mesh(&mut self, mesh: &MeshData) -> VkResult<MeshId> {
        self.meshes.push(GpuMesh::upload(&self.device, mesh)?);
        Ok(MeshId(self.meshes.len() - 1))
    }

    pub fn mesh(&self, id: MeshId) -> Option<&GpuMesh> {
        self.meshes.get(id.0)
    }

    /// Recreates every screen-sized target at `extent`, together, and repoints the passes.
    pub fn resize(&mut self, extent: vk::Extent2D) -> VkResult<()> {
        if extent == self.targets.extent {
            return Ok(());
        }
        self.device.wait_idle()?;
        self.targets = Targets::new(&self.device, extent)?;
        self.tonemap.resize(&self.device, &self.targets);
        Ok(())
    }

    /// Renders one frame and waits for it: the headless path (PNG output, tests, profiling).
    pub fn render_and_wait(&mut self, scene: &RenderScene) -> VkResult<FrameReport> {
        let slot = self.submit(scene, None)?;
        self.finish(slot)?;
        Ok(self.last_report.clone())
    }

    /// Waits until the next frame slot is free, frees what it retired and keeps its timings.
    /// Returns the semaphore to acquire the swapchain image for this frame with.
    pub fn begin_frame(&mut self) -> VkResult<vk::Semaphore> {
        let slot = match self.reserved {
            Some(slot) => slot,
            None => {
                let slot = self.next_frame;
                self.next_frame = (self.next_frame + 1) % self.frames.len();
                self.finish(slot)?;
                self.reserved = Some(slot);
                slot
            }
        };
        Ok(self.frames[slot].image_available.raw)
    }

    /// Renders a frame into `present` (acquired with [`Renderer::begin_frame`]'s semaphore)
    /// without waiting for it; the timings arrive with a later frame ([`Renderer::last_report`]).
    pub fn render_and_present(&mut self, scene: &RenderScene, present: PresentTarget) -> VkResult<()> {
        self.submit(scene, Some(present)).map(|_| ())
    }

    /// Timings of the most recently completed frame.
    pub fn last_report(&self) -> &FrameReport {
        &self.last_report
    }

    /// Records and submits a frame; returns its slot.
    fn submit(&mut self, scene: &RenderScene, present: Option<PresentTarget>) -> VkResult<usize> {
        let started = Instant::now();
        self.begin_frame()?;
        let slot = self.reserved.take().expect("begin_frame reserves a slot");
        let number = self.device.begin_frame();
        let device = self.device.clone();
        let frame = &mut self.frames[slot];
        frame.fence.reset()?;
        // SAFETY: the slot's fence has signalled, so its command buffer is no longer in use.
        unsafe { device.raw.reset_command_pool(frame.pool.raw, vk::CommandPoolResetFlags::empty()) }
            .call("vkResetCommandPool")?;
        frame.uniforms.write(0, bytemuck::bytes_of(&frame_uniforms(scene, self.targets.extent)))?;

        let cmd = frame.cmd;
        let begin = vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
        unsafe { device.raw.begin_command_buffer(cmd, &begin) }.call("vkBeginCommandBuffer")?;
        if let Some(t) = frame.timestamps.as_mut() {
            t.reset(cmd);
        }
        let set = frame.set;
        let (targets, forward, tonemap, meshes) = (&mut self.targets, &self.forward, &self.tonemap, &self.meshes);
        let mut ctx = PassContext::new(&device, cmd, frame.timestamps.as_mut());
        // The frame, pass by pass (DESIGN.md's order; later passes slot in between).
        ctx.record_pass("forward", |ctx| forward.record(ctx, targets, set, scene, meshes))?;
        ctx.record_pass("post", |ctx| ctx.record_pass("tonemap", |ctx| tonemap.record(ctx, targets, set)))?;
        if let Some(present) = &present {
            ctx.record_pass("present", |ctx| {
                record_present_blit(ctx, targets, present);
                Ok(())
            })?;
        }
        drop(ctx);

        unsafe { device.raw.end_command_buffer(cmd) }.call("vkEndCommandBuffer")?;
        let cmd_info = vk::CommandBufferSubmitInfo::default().command_buffer(cmd);
        let waits = present.map(|_| {
            vk::SemaphoreSubmitInfo::default()
                .semaphore(frame.image_available.raw)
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
        // SAFETY: the queue is only used from the renderer's thread.
        unsafe { device.raw.queue_submit2(device.queue, &[submit], frame.fence.raw) }.call("vkQueueSubmit2")?;
        frame.submitted = number;
        self.last_cpu_ms = started.elapsed().as_secs_f64() * 1e3;
        Ok(slot)
    }

    /// Waits for the last submission from `slot` (if any), frees what it retired and reads its
    /// timings into `last_report`.
    fn finish(&mut self, slot: usize) -> VkResult<()> {
        let frame = &self.frames[slot];
        frame.fence.wait()?;
        if frame.submitted == 0 {
            return Ok(());
        }
        self.device.collect_garbage(frame.submitted);
        let passes = match &frame.timestamps {
            Some(t) => t.read()?,
            None => Vec::new(),
        };
        self.last_report = FrameReport { passes, cpu_record_ms: self.last_cpu_ms };
        Ok(())
    }

    /// Reads back a target by name (see [`super::targets::TARGET_NAMES`]).
    pub fn read_target(&mut self, name: &str) -> VkResult<Pixels> {
        let device = self.device.clone();
        let target =
            self.targets.get_mut(name).ok_or_else(|| VkError::Other(format!("no render target named {name:?}")))?;
        read_target(&device, target)
    }

    pub fn frame_layout(&self) -> &DescriptorSetLayout {
        &self.frame_layout
    }
}

fn frame_uniforms(scene: &RenderScene, extent: vk::Extent2D) -> FrameUniforms {
    let aspect = extent.width as f32 / extent.height.max(1) as f32;
    let sun = &scene.sun;
    FrameUniforms {
        view_proj: scene.camera.view_projection(aspect),
        view: scene.camera.view(),
        camera_position: scene.camera.position().extend(1.0),
        sun_direction: (-sun.direction.normalize_or_zero()).extend(0.0),
        sun_radiance: (sun.color * sun.intensity).extend(0.0),
        ambient: scene.ambient.extend(0.0),
        sky_color: scene.sky_color.extend(1.0),
        exposure: glam::Vec4::new(scene.exposure, 0.0, 0.0, 0.0),
    }
}
