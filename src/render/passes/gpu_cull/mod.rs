//! GPU-driven culling: one compute dispatch tests every object against the camera's frustum and
//! each shadow view's, and appends a `VkDrawIndexedIndirectCommand` per survivor to its bucket.
//! The G-buffer then draws each camera bucket (one pipeline and material) with one
//! `vkCmdDrawIndexedIndirectCount`, and each shadow view its own bucket, so the CPU records a
//! handful of draws whatever the scene holds.
//!
//! Buffers, one set per frame in flight (the GPU of frame N may still read slot N's commands
//! while the CPU fills slot N+1):
//! - objects (`CullObject`, host-written, only the objects that changed since the slot's last
//!   frame: see object_store.rs): local box, mesh-pool range, camera bucket;
//! - models: the frame slot's `ObjectData` buffer, whose model matrices place the boxes (the
//!   world boxes are computed here, not on the CPU);
//! - views (`CullView`): the camera (view 0, bucketed by object) then each shadow view;
//! - buckets (`CullBucket`): where each bucket's commands begin and how many fit;
//! - commands (`DrawCommand`, GPU-only): written by the shader, read by the indirect draws;
//! - counts (host-readable): per bucket, how many commands were written, then the camera's
//!   triangle total; zeroed each frame, read back once the frame's fence has signalled.
//!
//! - visibility (GPU-only, one for every slot, since frame N+1 reads what frame N wrote): per
//!   object, 1 where occlusion culling's late pass found it visible.
//!
//! The passes it declares in the frame's graph, which records their barriers: `cull/reset`
//! (the counts zeroed, a new visibility filled), `cull/frustum` (the dispatch; the draws that
//! follow read its commands and counts as `DRAW_INDIRECT`), and with occlusion `cull_late`;
//! the visibility is a history resource: this frame's early pass reads last frame's.
//!
//! Occlusion culling (two-phase, the niagara / Bevy 0.16 scheme): the early dispatch draws, of
//! the camera's objects, only those visible last frame; after the G-buffer has drawn them,
//! `HiZ` builds the depth pyramid and the late dispatch (`record_late`, glsl/cull/late.comp)
//! tests every object inside the frustum against it, appends those newly visible to the late
//! buckets (one per camera bucket, after the shadow views' buckets) and rewrites every
//! visibility bit. Its barriers: commands and counts from the early draws' indirect reads to
//! its writes and back; visibility from the early reads to its writes. Camera only: shadow
//! views stay frustum-only.

mod occlusion;
mod types;

pub use types::{CameraBucket, CullCounters, CullingMode};

use crate::render::cull::Frustum;
use crate::render::gpu_types::{CullBucket, CullView, DrawCommand, ShadowView};
use crate::render::graph::{Graph, Lifetime, Queue, ResourceId};
pub use crate::render::grow::write_objects;
use crate::render::grow::{fit, reserve};
use crate::render::object_store::ObjectStore;
use crate::render::pass::PassContext;
use crate::shaders;
use crate::shaders::constants::SHADOW_FACE_CLASSES;
use crate::vk::barrier::BufferAccess;
use crate::vk::compute::ComputePipeline;
use crate::vk::descriptor::{update_set, DescriptorPool, DescriptorSetLayout, Write};
use crate::vk::pipeline::PipelineLayout;
use crate::vk::pipeline_cache::PipelineCache;
use crate::vk::{Buffer, BufferDesc, Device, VkError, VkResult};
use ash::vk;
use glam::{Mat4, UVec4};
use gpu_allocator::MemoryLocation;
use occlusion::visibility_buffer;
use std::sync::Arc;

/// Objects per workgroup (`CULL_GROUP_SIZE` in glsl/common/cull.glsl).
const GROUP_SIZE: u32 = 64;
pub use crate::render::cull_buckets::NO_BUCKET;
const BINDINGS: [u32; 7] = [0, 1, 2, 3, 4, 5, 6];
/// The late cull's push constants: the camera's view-projection, then 8 words.
const LATE_PUSH_BYTES: u32 = 96;

/// One frame slot's buffers and the descriptor set over them.
struct Slot {
    objects: Buffer,
    views: Buffer,
    buckets: Buffer,
    commands: Buffer,
    counts: Buffer,
    /// The `ObjectData` buffer bound as the models (the frame slot's, which it may replace).
    models: (vk::Buffer, u64),
    /// The visibility buffer bound in `set`.
    visibility: vk::Buffer,
    /// Where the debug view's copy of the visibility statuses lands (host-readable, grown as
    /// needed), and how many objects this slot's frame copied.
    status: Option<Buffer>,
    status_copied: u32,
    set: vk::DescriptorSet,
    /// What this slot's last recorded frame dispatched, for reading its counts back.
    recorded: Option<Dispatched>,
}

/// A frame [`GpuCull::begin_frame`] started.
#[derive(Clone, Copy, Debug)]
pub struct CullFrame {
    slot: usize,
    /// The visibility is new: filled with 1 (everything visible) before it is read.
    reset: bool,
}

/// The culler's buffers as resources of one frame's graph.
#[derive(Clone, Copy, Debug)]
pub struct CullIds {
    /// The frame slot whose buffers these are.
    pub slot: usize,
    pub counts: ResourceId,
    pub commands: ResourceId,
    /// What the late pass found visible, read by the next frame's early pass.
    pub visibility: ResourceId,
    /// The host copy of the statuses, where the debug view asked for it.
    pub status: Option<ResourceId>,
}

/// What one frame's cull dispatches covered.
#[derive(Clone, Copy)]
struct Dispatched {
    tested: u32,
    /// Every bucket: camera, shadow views, then (with occlusion) the late camera buckets.
    buckets: usize,
    camera: usize,
    /// The late pass ran (occlusion culling).
    late: bool,
}

pub struct GpuCull {
    pipeline: ComputePipeline,
    layout: PipelineLayout,
    /// Occlusion culling's phase 2 (glsl/cull/late.comp): set 0 as the early pass, set 1 the
    /// depth pyramid.
    late_pipeline: ComputePipeline,
    late_layout: PipelineLayout,
    /// Per object, visible after last frame's late pass (shared by every slot).
    visibility: Buffer,
    /// `visibility` is new: fill it with 1 (everything visible) before this frame reads it.
    visibility_reset: bool,
    /// This frame's occlusion culling: the camera's view-projection (`None`: off).
    occlusion: Option<Mat4>,
    /// Per object, what the camera's culling found in the last finished frame that copied
    /// it (`CULL_STATUS_*` of glsl/common/cull.glsl), for the debug view.
    last_status: Vec<u32>,
    _set_layout: DescriptorSetLayout,
    _pool: DescriptorPool,
    slots: Vec<Slot>,
    /// This frame's data, built by `prepare` (scratch reused across frames).
    /// Objects this frame tests (every object of the store).
    objects: u32,
    views: Vec<CullView>,
    buckets: Vec<CullBucket>,
    camera_buckets: Vec<CameraBucket>,
    /// Objects in some camera bucket this frame.
    tested: u32,
    device: Arc<Device>,
}

fn buffer(
    device: &Arc<Device>,
    name: &str,
    size: u64,
    usage: vk::BufferUsageFlags,
    location: MemoryLocation,
) -> VkResult<Buffer> {
    Buffer::new(device, &BufferDesc { name, size: size.max(256), usage, location })
}

impl GpuCull {
    /// `pyramid_layout`: the depth pyramid's set layout (`HiZ::read_layout`), set 1 of the late cull.
    pub fn new(
        device: &Arc<Device>,
        cache: &PipelineCache,
        frames: usize,
        pyramid_layout: &DescriptorSetLayout,
    ) -> VkResult<GpuCull> {
        use vk::DescriptorType as T;
        let set_layout = DescriptorSetLayout::new(
            device,
            "gpu cull",
            &BINDINGS.map(|b| (b, T::STORAGE_BUFFER, vk::ShaderStageFlags::COMPUTE)),
        )?;
        let pool = DescriptorPool::new(device, "gpu cull", frames as u32, &[(T::STORAGE_BUFFER, 7 * frames as u32)])?;
        let layout = PipelineLayout::compute(device, "gpu cull", &[set_layout.raw], 16)?;
        let pipeline = ComputePipeline::new(device, "cull/frustum", &layout, &shaders::CULL_FRUSTUM_COMP, cache)?;
        let late_layout =
            PipelineLayout::compute(device, "gpu cull late", &[set_layout.raw, pyramid_layout.raw], LATE_PUSH_BYTES)?;
        let late_pipeline = ComputePipeline::new(device, "cull/late", &late_layout, &shaders::CULL_LATE_COMP, cache)?;
        let visibility = visibility_buffer(device, 1 << 10)?;
        let mut slots = Vec::new();
        for i in 0..frames {
            let storage = vk::BufferUsageFlags::STORAGE_BUFFER;
            let indirect = storage | vk::BufferUsageFlags::INDIRECT_BUFFER;
            let commands = indirect | vk::BufferUsageFlags::TRANSFER_SRC;
            let host = MemoryLocation::CpuToGpu;
            let slot = Slot {
                objects: buffer(device, &format!("cull {i} objects"), 1 << 12, storage, host)?,
                views: buffer(device, &format!("cull {i} views"), 1 << 10, storage, host)?,
                buckets: buffer(device, &format!("cull {i} buckets"), 1 << 10, storage, host)?,
                commands: buffer(device, &format!("cull {i} commands"), 1 << 12, commands, MemoryLocation::GpuOnly)?,
                counts: buffer(
                    device,
                    &format!("cull {i} counts"),
                    1 << 10,
                    indirect | vk::BufferUsageFlags::TRANSFER_DST,
                    MemoryLocation::GpuToCpu,
                )?,
                models: (vk::Buffer::null(), 0),
                visibility: vk::Buffer::null(),
                status: None,
                status_copied: 0,
                set: pool.allocate(&set_layout, &format!("gpu cull {i}"))?,
                recorded: None,
            };
            slots.push(slot);
        }
        Ok(GpuCull {
            pipeline,
            layout,
            late_pipeline,
            late_layout,
            visibility,
            visibility_reset: true,
            occlusion: None,
            last_status: Vec::new(),
            _set_layout: set_layout,
            _pool: pool,
            slots,
            objects: 0,
            views: Vec::new(),
            buckets: Vec::new(),
            camera_buckets: Vec::new(),
            tested: 0,
            device: device.clone(),
        })
    }

    /// Objects of the frame last prepared that are in a camera bucket (opaque ones).
    pub fn tested(&self) -> u32 {
        self.tested
    }

    /// The camera buckets of the frame last prepared, in draw order (pipeline, then material).
    pub fn camera_buckets(&self) -> &[CameraBucket] {
        &self.camera_buckets
    }

    /// Whether this frame (as last prepared) culls occluded objects: the late passes run.
    pub fn occlusion(&self) -> bool {
        self.occlusion.is_some()
    }

    /// Writes this frame's views and buckets into `slot`'s buffers, and the objects `store`
    /// says the slot lacks: `camera` is the view-projection culled against (the camera's, or
    /// the frozen one), `shadow_views` one view each, `models` the slot's `ObjectData` buffer
    /// (the frame set's objects) whose model matrices place each object's box; `occlusion`
    /// the view-projection that draws the depth, for occlusion culling (`None`: off).
    pub fn prepare(
        &mut self,
        slot: usize,
        store: &ObjectStore,
        models: &Buffer,
        camera: &Mat4,
        shadow_views: &[ShadowView],
        occlusion: Option<Mat4>,
    ) -> VkResult<()> {
        let n = store.len() as u32;
        self.objects = n;
        self.occlusion = occlusion;
        self.tested = store.buckets.tested;
        self.camera_buckets.clear();
        self.camera_buckets.extend_from_slice(&store.buckets.camera);
        // Commands: each camera bucket has room for its objects, each shadow view's bucket of a
        // casting class for the objects of that class.
        self.buckets.clear();
        let mut first = 0u32;
        for &capacity in &store.buckets.sizes {
            self.buckets.push(CullBucket { first_command: first, capacity, ..CullBucket::default() });
            first += capacity;
        }
        for _ in shadow_views {
            for &capacity in &store.buckets.shadow_sizes {
                self.buckets.push(CullBucket { first_command: first, capacity, ..CullBucket::default() });
                first = first
                    .checked_add(capacity)
                    .ok_or_else(|| VkError::Limit { what: "gpu cull".into(), limit: "2^32 draw commands" })?;
            }
        }
        if occlusion.is_some() {
            // The late buckets: room for each camera bucket's objects again.
            for &capacity in &store.buckets.sizes {
                self.buckets.push(CullBucket { first_command: first, capacity, ..CullBucket::default() });
                first = first
                    .checked_add(capacity)
                    .ok_or_else(|| VkError::Limit { what: "gpu cull".into(), limit: "2^32 draw commands" })?;
            }
        }
        self.views.clear();
        self.views
            .push(CullView { planes: Frustum::from_view_projection(camera).planes, params: UVec4::new(0, 1, 0, 0) });
        for (k, view) in shadow_views.iter().enumerate() {
            let planes = Frustum::from_view_projection(&view.view_proj).planes;
            let first = self.shadow_bucket(k as u32, 0) as u32;
            self.views.push(CullView { planes, params: UVec4::new(first, 0, 0, 0) });
        }
        self.upload(slot, first as u64, store, models)
    }

    fn upload(&mut self, slot: usize, commands: u64, store: &ObjectStore, models: &Buffer) -> VkResult<()> {
        let device = self.device.clone();
        let s = &mut self.slots[slot];
        let visibility_bytes = store.len() as u64 * 4;
        if visibility_bytes > self.visibility.size {
            // Slots still in flight keep the old one (retired after them); new bits start visible.
            self.visibility = visibility_buffer(&device, visibility_bytes.next_power_of_two())?;
            self.visibility_reset = true;
        }
        let mut grown = write_objects(&device, &mut s.objects, &store.cull, store.writes(slot))?;
        if s.visibility != self.visibility.raw {
            s.visibility = self.visibility.raw;
            grown = true;
        }
        if s.models != (models.raw, models.size) {
            s.models = (models.raw, models.size);
            grown = true;
        }
        grown |= fit(&device, &mut s.views, bytemuck::cast_slice(&self.views))?;
        grown |= fit(&device, &mut s.buckets, bytemuck::cast_slice(&self.buckets))?;
        let (storage, indirect) = (vk::BufferUsageFlags::STORAGE_BUFFER, vk::BufferUsageFlags::INDIRECT_BUFFER);
        let command_bytes = commands * size_of::<DrawCommand>() as u64;
        let usage = storage | indirect | vk::BufferUsageFlags::TRANSFER_SRC;
        grown |= reserve(&device, &mut s.commands, command_bytes, usage, MemoryLocation::GpuOnly)?;
        // Per bucket a count, then the camera's triangles, then the occlusion-culled objects.
        let count_bytes = (self.buckets.len() as u64 + 2) * 4;
        let usage = storage | indirect | vk::BufferUsageFlags::TRANSFER_DST;
        grown |= reserve(&device, &mut s.counts, count_bytes, usage, MemoryLocation::GpuToCpu)?;
        if grown {
            write_set(&device, s, &self.visibility);
        }
        Ok(())
    }

    /// Starts `slot`'s frame (prepared with `prepare`): whether the visibility must be filled
    /// first (it is new), and with `copy_status`, a host buffer for the per-object statuses the
    /// culling debug view reads. What [`GpuCull::add_to`] declares.
    pub fn begin_frame(&mut self, slot: usize, copy_status: bool) -> VkResult<CullFrame> {
        let reset = std::mem::take(&mut self.visibility_reset);
        let bytes = u64::from(self.objects) * 4;
        let s = &mut self.slots[slot];
        s.status_copied = 0;
        if copy_status && bytes > 0 && s.status.as_ref().is_none_or(|b| b.size < bytes) {
            let usage = vk::BufferUsageFlags::TRANSFER_DST;
            s.status =
                Some(buffer(&self.device, "cull status", bytes.next_power_of_two(), usage, MemoryLocation::GpuToCpu)?);
        }
        if copy_status && bytes > 0 {
            s.status_copied = self.objects;
        }
        s.recorded = Some(Dispatched {
            tested: self.tested,
            buckets: self.buckets.len(),
            camera: self.camera_buckets.len(),
            late: self.occlusion.is_some(),
        });
        Ok(CullFrame { slot, reset })
    }

    /// Declares `cull/reset` (the counts zeroed, a new visibility filled with 1) and
    /// `cull/frustum` (the dispatch) for the frame `begin_frame` started; the draws that read
    /// the commands declare [`CullIds::commands`] and [`CullIds::counts`].
    pub fn add_to<'a>(&'a self, g: &mut Graph<'a>, frame: CullFrame) -> CullIds {
        let CullFrame { slot, reset } = frame;
        let s = &self.slots[slot];
        let ids = CullIds {
            slot,
            counts: g.buffer("cull_counts", Lifetime::Imported, &s.counts),
            commands: g.buffer("cull_commands", Lifetime::Imported, &s.commands),
            visibility: g.buffer("cull_visibility", Lifetime::History, &self.visibility),
            status: s
                .status
                .as_ref()
                .filter(|_| s.status_copied > 0)
                .map(|b| g.buffer("cull_status", Lifetime::Imported, b)),
        };
        let mut pass =
            g.pass("cull/reset", Queue::Transfer).untimed().write_buffer(ids.counts, BufferAccess::TransferDst);
        if reset {
            pass = pass.write_buffer(ids.visibility, BufferAccess::TransferDst);
        }
        pass.record(move |ctx| {
            self.record_reset(ctx, slot, reset);
            Ok(())
        });
        g.pass("cull/frustum", Queue::Compute)
            .untimed()
            .modify_buffer(ids.counts, BufferAccess::ComputeReadWrite)
            .write_buffer(ids.commands, BufferAccess::ComputeReadWrite)
            .modify_buffer(ids.visibility, BufferAccess::ComputeReadWrite)
            .record(move |ctx| {
                self.record(ctx, slot);
                Ok(())
            });
        ids
    }

    /// Zeroes `slot`'s counts and, when the visibility is new, fills it with 1.
    fn record_reset(&self, ctx: &PassContext, slot: usize, reset: bool) {
        let (d, cmd) = (&ctx.device.raw, ctx.cmd);
        let count_bytes = (self.buckets.len() as u64 + 2) * 4;
        // SAFETY: `cmd` is recording outside any rendering; the ranges lie inside the buffers.
        unsafe {
            d.cmd_fill_buffer(cmd, self.slots[slot].counts.raw, 0, count_bytes, 0);
            if reset {
                d.cmd_fill_buffer(cmd, self.visibility.raw, 0, vk::WHOLE_SIZE, 1);
            }
        }
    }

    /// Records the cull dispatch for `slot` (prepared this frame).
    fn record(&self, ctx: &PassContext, slot: usize) {
        let (d, cmd) = (&ctx.device.raw, ctx.cmd);
        let s = &self.slots[slot];
        let views = self.views.len() as u32;
        let objects = self.objects;
        if objects > 0 && views > 0 {
            let push = [objects, self.buckets.len() as u32, views, u32::from(self.occlusion.is_some())];
            // SAFETY: the set's buffers hold this frame's data (written in `prepare`, host writes
            // are visible at submit); the dispatch stays inside every buffer by construction.
            unsafe {
                d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, self.pipeline.raw);
                d.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::COMPUTE, self.layout.raw, 0, &[s.set], &[]);
                d.cmd_push_constants(cmd, self.layout.raw, self.layout.push_stages, 0, bytemuck::cast_slice(&push));
                d.cmd_dispatch(cmd, objects.div_ceil(GROUP_SIZE), 1, 1);
            }
        }
    }

    /// Records bucket `bucket`'s draws as one `vkCmdDrawIndexedIndirectCount` (inside a
    /// rendering scope with the pipeline, sets and mesh pool bound).
    pub fn draw_bucket(&self, device: &Device, cmd: vk::CommandBuffer, slot: usize, bucket: usize) {
        let (s, Some(b)) = (&self.slots[slot], self.buckets.get(bucket)) else { return };
        if b.capacity == 0 {
            return;
        }
        let stride = size_of::<DrawCommand>() as u32;
        // SAFETY: `cmd` is recording inside a rendering scope; the commands and count were made
        // ready for indirect reads by `record`'s last barrier; at most `capacity` are read.
        unsafe {
            device.raw.cmd_draw_indexed_indirect_count(
                cmd,
                s.commands.raw,
                u64::from(b.first_command) * u64::from(stride),
                s.counts.raw,
                bucket as u64 * 4,
                b.capacity,
                stride,
            )
        };
    }

    /// The bucket of shadow view `view` (an index into the frame's shadow views) for the casters
    /// of casting class `class` (`cull_buckets::class_index`: both faces, CCW, CW).
    pub fn shadow_bucket(&self, view: u32, class: usize) -> usize {
        self.camera_buckets.len() + view as usize * SHADOW_FACE_CLASSES as usize + class
    }

    /// The first late camera bucket (occlusion culling's phase 2), after every shadow bucket.
    pub(super) fn late_base(&self) -> usize {
        self.shadow_bucket(self.views.len().saturating_sub(1) as u32, 0)
    }

    /// Reads `slot`'s counts back once its frame's fence has signalled (`None`: that frame did
    /// not cull on the GPU).
    pub fn read_counters(&mut self, slot: usize) -> VkResult<Option<CullCounters>> {
        let s = &mut self.slots[slot];
        let Some(Dispatched { tested, buckets, camera, late }) = s.recorded else { return Ok(None) };
        if let (Some(status), n @ 1..) = (s.status.as_mut(), s.status_copied) {
            let bytes = status.mapped_mut()?;
            self.last_status.clear();
            self.last_status.extend_from_slice(bytemuck::cast_slice(&bytes[..n as usize * 4]));
            s.status_copied = 0;
        }
        let bytes = s.counts.mapped_mut()?;
        let counts: &[u32] = bytemuck::cast_slice(&bytes[..(buckets + 2) * 4]);
        let shadow_end = if late { buckets - camera } else { buckets };
        let drawn: u32 = counts[..camera].iter().chain(&counts[shadow_end..buckets]).sum();
        let shadow_draws: u32 = counts[camera..shadow_end].iter().sum();
        let occlusion_culled = if late { counts[buckets + 1] } else { 0 };
        Ok(Some(CullCounters {
            tested,
            frustum_culled: tested.saturating_sub(drawn + occlusion_culled),
            occlusion_culled,
            drawn,
            triangles: u64::from(counts[buckets]),
            shadow_draws,
        }))
    }

    /// Forgets what `slot` recorded (its frame failed before it was submitted).
    pub fn forget(&mut self, slot: usize) {
        self.slots[slot].recorded = None;
        self.slots[slot].status_copied = 0;
    }

    /// For tests: the objects each bucket of `slot`'s last frame drew, per bucket in bucket
    /// order (camera buckets, with their late buckets' objects after their own, then each shadow
    /// view's, its casting classes together), read back from the GPU's commands (waits).
    #[doc(hidden)]
    pub fn read_visible(&mut self, slot: usize) -> VkResult<Vec<Vec<u32>>> {
        let device = self.device.clone();
        let s = &mut self.slots[slot];
        let Some(Dispatched { buckets, camera, late, .. }) = s.recorded else { return Ok(Vec::new()) };
        let mut readback = buffer(
            &device,
            "cull readback",
            s.commands.size,
            vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuToCpu,
        )?;
        let mut g = Graph::default();
        let commands = g.buffer("cull_commands", Lifetime::Imported, &s.commands);
        let into = g.buffer("cull readback", Lifetime::Imported, &readback);
        g.export_as(into, crate::render::graph::Access::Buffer(BufferAccess::HostRead));
        let (from, to, size) = (s.commands.raw, readback.raw, s.commands.size);
        g.pass("cull readback", Queue::Transfer)
            .read_buffer(commands, BufferAccess::TransferSrc)
            .write_buffer(into, BufferAccess::TransferDst)
            .record(|ctx| {
                // SAFETY: both buffers hold `size` bytes; the frame that wrote `commands` has finished.
                unsafe { ctx.device.raw.cmd_copy_buffer(ctx.cmd, from, to, &[vk::BufferCopy::default().size(size)]) };
                Ok(())
            });
        g.submit_and_wait(&device, "cull readback")?;
        let counts: Vec<u32> = bytemuck::cast_slice(&s.counts.mapped_mut()?[..buckets * 4]).to_vec();
        let all: Vec<DrawCommand> = bytemuck::pod_collect_to_vec(readback.mapped_mut()?);
        let mut per_bucket: Vec<Vec<u32>> = self.buckets[..buckets]
            .iter()
            .zip(counts)
            .map(|(b, count)| {
                let n = count.min(b.capacity) as usize;
                let start = b.first_command as usize;
                all[start..start + n].iter().map(|c| c.first_instance).collect()
            })
            .collect();
        if late {
            let late_buckets = per_bucket.split_off(buckets - camera);
            for (early, late) in per_bucket.iter_mut().zip(late_buckets) {
                early.extend(late);
            }
        }
        // Each shadow view's casting classes as one list.
        let shadow = per_bucket.split_off(camera);
        per_bucket.extend(shadow.chunks(SHADOW_FACE_CLASSES as usize).map(|classes| classes.concat()));
        Ok(per_bucket)
    }
}

fn write_set(device: &Device, s: &Slot, visibility: &Buffer) {
    let write = |binding, b: &Buffer| Write::StorageBuffer { binding, buffer: b.raw, range: b.size };
    let (models, models_size) = s.models;
    update_set(
        device,
        s.set,
        &[
            write(0, &s.objects),
            write(1, &s.views),
            write(2, &s.buckets),
            write(3, &s.commands),
            write(4, &s.counts),
            Write::StorageBuffer { binding: 5, buffer: models, range: models_size },
            write(6, visibility),
        ],
    );
}
