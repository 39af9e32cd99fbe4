//! `deform`: morph targets then skinning, once a frame, for every deformed mesh object
//! (glsl/deform.comp). Each such object draws its own copy of its mesh in the mesh pool; this
//! pass rewrites the copy's positions, normals and tangents from the rest mesh, so the shadow,
//! G-buffer, forward and culling passes all read the same deformed vertices with no change of
//! their own (the copy's bounds were grown at load to hold every pose).
//!
//! Data: per rest mesh, once, its influences (joints packed two u16 to a word, eight weights)
//! and morph deltas (position, normal, tangent per target per vertex) in one append-only
//! host-visible buffer; per frame slot, the frame's joint matrices (skin and normal matrix,
//! 32 words a joint) and morph weights. One dispatch per object, its offsets pushed.
//!
//! Last frame's positions (motion vectors): each copy has room for them right after its own
//! vertices in the pool (`PooledMesh::history`); the shader moves a vertex's old position
//! there before writing the new one, and the G-buffer's vertex stage reads it back
//! (`ObjectData::motion`). A copy not deformed the frame before (its first frame) writes its
//! new position there too: no motion, rather than a jump from the rest pose.

use crate::render::frame_refs::FrameRefs;
use crate::render::graph::{Graph, Lifetime, Queue};
use crate::render::mesh_pool::MeshPool;
use crate::render::pass::PassContext;
use crate::render::scene_input::{DeformJob, MeshId, RenderScene};
use crate::shaders;
use crate::vk::barrier::BufferAccess;
use crate::vk::compute::ComputePipeline;
use crate::vk::descriptor::{update_set, DescriptorPool, DescriptorSetLayout, Write};
use crate::vk::pipeline::PipelineLayout;
use crate::vk::pipeline_cache::PipelineCache;
use crate::vk::{Buffer, BufferDesc, Device, VkResult};
use ash::vk;
use gpu_allocator::MemoryLocation;
use std::collections::HashMap;
use std::sync::Arc;

use crate::shaders::constants::{DEFORM_GROUP, DEFORM_INFLUENCE_WORDS, DEFORM_JOINT_WORDS, DEFORM_TARGET_WORDS};
/// The set's bindings: the mesh pool's vertices, the rest meshes' data, the frame's data.
const BINDING_POOL: u32 = 0;
const BINDING_STATIC: u32 = 1;
const BINDING_FRAME: u32 = 2;
// `place` and `prepare` write these layouts word by word.
const _: () = assert!(DEFORM_INFLUENCE_WORDS == 4 + 8 && DEFORM_TARGET_WORDS == 3 * 3 && DEFORM_JOINT_WORDS == 2 * 16);

/// Marks "no influences" in the push constants.
const NONE: u32 = u32::MAX;

/// One dispatch's push constants (mirrors `Push` in glsl/deform.comp).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
struct Push {
    /// Pool vertex index of the rest mesh's first vertex, and of the copy's.
    source: u32,
    target: u32,
    vertices: u32,
    targets: u32,
    /// Word offsets into the static buffer (`NONE`: not skinned) and the frame buffer.
    influences: u32,
    deltas: u32,
    joints: u32,
    joint_count: u32,
    weights: u32,
    /// Pool vertex index of the copy's last-frame positions (`NONE`: none kept), and 1 when
    /// the copy does not hold last frame's pose.
    history: u32,
    fresh: u32,
    _pad: u32,
}

/// Where a rest mesh's data lies in the static buffer (word offsets).
#[derive(Clone, Copy)]
struct Placed {
    influences: u32,
    deltas: u32,
}

struct Slot {
    set: vk::DescriptorSet,
    frame: Option<Buffer>,
    /// The buffers the set names (rewritten when any changes).
    bound: [vk::Buffer; 3],
    dispatches: Vec<Push>,
}

pub struct DeformPass {
    pipeline: ComputePipeline,
    layout: PipelineLayout,
    _set_layout: DescriptorSetLayout,
    statics: Option<Buffer>,
    /// Every word of the static buffer, kept to refill a grown one.
    static_words: Vec<u32>,
    /// Words already written to `statics`.
    static_written: usize,
    placed: HashMap<MeshId, Placed>,
    /// Per copy, the frame (`frames`) it was last deformed in.
    deformed_in: HashMap<MeshId, u64>,
    /// Frames prepared so far.
    frames: u64,
    slots: Vec<Slot>,
    _pool: DescriptorPool,
    device: Arc<Device>,
}

fn storage_buffer(device: &Arc<Device>, name: &str, bytes: u64) -> VkResult<Buffer> {
    let size = bytes.next_power_of_two().max(4096);
    let usage = vk::BufferUsageFlags::STORAGE_BUFFER;
    Buffer::new(device, &BufferDesc { name, size, usage, location: MemoryLocation::CpuToGpu })
}

impl DeformPass {
    pub fn new(device: &Arc<Device>, cache: &PipelineCache, frames_in_flight: usize) -> VkResult<DeformPass> {
        use vk::DescriptorType as T;
        let compute = vk::ShaderStageFlags::COMPUTE;
        let set_layout = DescriptorSetLayout::new(
            device,
            "deform",
            &[
                (BINDING_POOL, T::STORAGE_BUFFER, compute),
                (BINDING_STATIC, T::STORAGE_BUFFER, compute),
                (BINDING_FRAME, T::STORAGE_BUFFER, compute),
            ],
        )?;
        let layout = PipelineLayout::compute(device, "deform", &[set_layout.raw], size_of::<Push>() as u32)?;
        let pipeline = ComputePipeline::new(device, "deform", &layout, &shaders::DEFORM_COMP, cache)?;
        let n = frames_in_flight as u32;
        let pool = DescriptorPool::new(device, "deform", n, &[(T::STORAGE_BUFFER, 3 * n)])?;
        let slots = (0..frames_in_flight)
            .map(|i| {
                Ok(Slot {
                    set: pool.allocate(&set_layout, &format!("deform slot {i}"))?,
                    frame: None,
                    bound: [vk::Buffer::null(); 3],
                    dispatches: Vec::new(),
                })
            })
            .collect::<VkResult<Vec<_>>>()?;
        Ok(DeformPass {
            pipeline,
            layout,
            _set_layout: set_layout,
            statics: None,
            static_words: Vec::new(),
            static_written: 0,
            placed: HashMap::new(),
            deformed_in: HashMap::new(),
            frames: 0,
            slots,
            _pool: pool,
            device: device.clone(),
        })
    }

    /// Appends `job`'s rest mesh data to the static words, once per rest mesh.
    fn place(&mut self, job: &DeformJob) -> Placed {
        if let Some(p) = self.placed.get(&job.source) {
            return *p;
        }
        let d = &job.data;
        let words = &mut self.static_words;
        let influences = match &d.influences {
            Some(inf) => {
                let at = words.len() as u32;
                for v in inf {
                    for k in 0..4 {
                        words.push(v.joints[2 * k] as u32 | (v.joints[2 * k + 1] as u32) << 16);
                    }
                    words.extend(v.weights.iter().map(|w| w.to_bits()));
                }
                at
            }
            None => NONE,
        };
        let deltas = words.len() as u32;
        for t in &d.targets {
            for i in 0..t.positions.len() {
                for v in [t.positions[i], t.normals[i], t.tangents[i]] {
                    words.extend(v.iter().map(|c| c.to_bits()));
                }
            }
        }
        let p = Placed { influences, deltas };
        self.placed.insert(job.source, p);
        p
    }

    /// Writes the frame's joint matrices and weights into `slot`'s buffer, the new rest meshes'
    /// data into the static buffer, and the slot's set if a buffer it names changed (the slot's
    /// previous frame has finished). Called before the frame's graph is declared.
    pub fn prepare(&mut self, slot: usize, scene: &RenderScene, pool: &MeshPool) -> VkResult<()> {
        let mut frame: Vec<u32> = Vec::new();
        let mut dispatches = Vec::new();
        self.frames += 1;
        for job in &scene.deforms {
            let (Some(source), Some(target)) = (pool.get(job.source), pool.get(job.target)) else { continue };
            let vertices = source.vertex_count.min(target.vertex_count);
            if vertices == 0 {
                continue;
            }
            let placed = self.place(job);
            let joints = frame.len() as u32;
            for j in &job.joints {
                frame.extend(j.to_cols_array().iter().map(|v| v.to_bits()));
                let n = glam::Mat4::from_mat3(glam::Mat3::from_mat4(*j).inverse().transpose());
                frame.extend(n.to_cols_array().iter().map(|v| v.to_bits()));
            }
            let weights = frame.len() as u32;
            frame.extend(job.weights.iter().map(|w| w.to_bits()));
            let skinned = !job.joints.is_empty() && placed.influences != NONE;
            let history = if target.history > 0 { target.vertex_offset as u32 + target.history } else { NONE };
            let fresh = self.deformed_in.insert(job.target, self.frames) != Some(self.frames - 1);
            dispatches.push(Push {
                source: source.vertex_offset as u32,
                target: target.vertex_offset as u32,
                vertices,
                targets: job.weights.len().min(job.data.targets.len()) as u32,
                influences: if skinned { placed.influences } else { NONE },
                deltas: placed.deltas,
                joints,
                joint_count: job.joints.len() as u32,
                weights,
                history,
                fresh: fresh as u32,
                _pad: 0,
            });
        }
        if dispatches.is_empty() {
            self.slots[slot].dispatches.clear();
            return Ok(());
        }
        let static_bytes = (self.static_words.len().max(1) * 4) as u64;
        if self.statics.as_ref().is_none_or(|b| b.size < static_bytes) {
            self.statics = Some(storage_buffer(&self.device, "deform rest data", static_bytes)?);
            self.static_written = 0;
        }
        if let Some(b) = self.statics.as_mut() {
            if self.static_written < self.static_words.len() {
                let new = &self.static_words[self.static_written..];
                b.write(self.static_written * 4, bytemuck::cast_slice(new))?;
                self.static_written = self.static_words.len();
            }
        }
        let s = &mut self.slots[slot];
        let frame_bytes = (frame.len().max(1) * 4) as u64;
        if s.frame.as_ref().is_none_or(|b| b.size < frame_bytes) {
            s.frame = Some(storage_buffer(&self.device, &format!("deform frame {slot}"), frame_bytes)?);
        }
        let (Some(frame_buffer), Some(statics), Some(pool_buffer)) =
            (s.frame.as_mut(), self.statics.as_ref(), pool.vertex_buffer())
        else {
            s.dispatches.clear();
            return Ok(());
        };
        frame_buffer.write(0, bytemuck::cast_slice(&frame))?;
        let bound = [pool_buffer.raw, statics.raw, frame_buffer.raw];
        if s.bound != bound {
            update_set(
                &self.device,
                s.set,
                &[
                    Write::StorageBuffer { binding: BINDING_POOL, buffer: pool_buffer.raw, range: vk::WHOLE_SIZE },
                    Write::StorageBuffer { binding: BINDING_STATIC, buffer: statics.raw, range: vk::WHOLE_SIZE },
                    Write::StorageBuffer { binding: BINDING_FRAME, buffer: frame_buffer.raw, range: vk::WHOLE_SIZE },
                ],
            );
            s.bound = bound;
        }
        s.dispatches = dispatches;
        Ok(())
    }

    /// Declares `deform` (the dispatches, writing the pool's vertices) and `deform/publish`,
    /// which reads them as vertex input (and the G-buffer's vertex stage last frame's
    /// positions as storage): the draws that follow do not declare the pool, so
    /// this is where the graph places the compute-to-vertex-input barrier (and, next frame,
    /// the vertex-input-to-compute one before the pool is written again).
    pub fn add<'a>(&'a self, g: &mut Graph<'a>, f: &FrameRefs<'a>) {
        let s = &self.slots[f.slot];
        let Some(vertices) = f.gpu.meshes.vertex_buffer().filter(|_| !s.dispatches.is_empty()) else { return };
        let pool = g.buffer("mesh pool vertices", Lifetime::Imported, vertices);
        g.pass("deform", Queue::Compute).modify_buffer(pool, BufferAccess::ComputeReadWrite).record(move |ctx| {
            self.record(ctx, s);
            Ok(())
        });
        g.pass("deform/publish", Queue::Compute)
            .read_buffer(pool, BufferAccess::VertexInputAndStorage)
            .side_effects()
            .untimed()
            .record(|_| Ok(()));
    }

    fn record(&self, ctx: &PassContext, s: &Slot) {
        let (d, cmd) = (&ctx.device.raw, ctx.cmd);
        // SAFETY: `cmd` is recording outside any rendering; the set names the pool, the rest
        // data and this slot's frame data (written in `prepare`, the slot's previous frame
        // finished); each dispatch stays inside its meshes' pool ranges (checked in the shader).
        unsafe {
            d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, self.pipeline.raw);
            d.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::COMPUTE, self.layout.raw, 0, &[s.set], &[]);
            for p in &s.dispatches {
                d.cmd_push_constants(cmd, self.layout.raw, self.layout.push_stages, 0, bytemuck::bytes_of(p));
                d.cmd_dispatch(cmd, p.vertices.div_ceil(DEFORM_GROUP), 1, 1);
            }
        }
    }
}
