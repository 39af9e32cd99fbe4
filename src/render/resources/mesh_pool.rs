//! Every mesh in one vertex buffer and one index buffer, so any set of draws binds them once
//! and a draw bucket can be a single indirect multi-draw (each command names its mesh by
//! `firstIndex` and `vertexOffset`).
//!
//! Meshes added since the last [`MeshPool::flush`] wait on the CPU; a flush uploads all of them
//! through one staging buffer in one submit (a scene load of hundreds of meshes is one submit,
//! not three per mesh). When the buffers are too small they are replaced by ones of the next
//! power of two and the old contents copied over on the GPU in that same submit; the old
//! buffers retire through the device, so frames in flight keep reading them.

use crate::assets::{Aabb, MeshData, Vertex};
use crate::render::graph::{Access, Graph, Lifetime, Queue};
use crate::render::scene_input::MeshId;
use crate::vk::barrier::BufferAccess;
use crate::vk::{Buffer, BufferDesc, Device, VkError, VkResult};
use ash::vk;
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

/// The smallest pool, in vertices and in indices (a few built-in meshes).
const MIN_CAPACITY: u64 = 1 << 16;

/// Where one mesh lies in the pool.
#[derive(Clone, Debug)]
pub struct PooledMesh {
    /// Its first index in the pool's index buffer.
    pub first_index: u32,
    pub index_count: u32,
    /// Added to each of its indices: where its first vertex lies in the pool.
    pub vertex_offset: i32,
    pub vertex_count: u32,
    /// A deformed mesh's copy keeps last frame's positions right after its own vertices (for
    /// motion vectors): vertex `i`'s is at pool vertex `vertex_offset + i + history`. 0: the
    /// mesh does not change, its positions are last frame's.
    pub history: u32,
    pub aabb: Aabb,
    pub name: String,
}

/// The shared vertex and index buffers and what lies where in them.
pub struct MeshPool {
    vertices: Option<Buffer>,
    indices: Option<Buffer>,
    /// Vertices and indices already on the GPU.
    uploaded: (u64, u64),
    pending_vertices: Vec<Vertex>,
    pending_indices: Vec<u32>,
    /// Every index in pool order, kept for the wireframe's line-list fallback, which builds its
    /// edge lists only if it is ever used.
    cpu_indices: Vec<u32>,
    meshes: Vec<PooledMesh>,
    /// Submits made by flushes (one per flush that had work), for tests and the load report.
    pub upload_submits: u32,
    device: Arc<Device>,
}

impl MeshPool {
    pub fn new(device: &Arc<Device>) -> MeshPool {
        MeshPool {
            vertices: None,
            indices: None,
            uploaded: (0, 0),
            pending_vertices: Vec::new(),
            pending_indices: Vec::new(),
            cpu_indices: Vec::new(),
            meshes: Vec::new(),
            upload_submits: 0,
            device: device.clone(),
        }
    }

    /// Queues `mesh` for the next flush and returns its id.
    pub fn add(&mut self, mesh: &MeshData) -> VkResult<MeshId> {
        self.add_with_history(mesh, false)
    }

    /// Adds a mesh the deform pass rewrites every frame, with room after its vertices for
    /// their positions of the frame before ([`PooledMesh::history`]), which start as its own.
    pub fn add_deformable(&mut self, mesh: &MeshData) -> VkResult<MeshId> {
        self.add_with_history(mesh, true)
    }

    fn add_with_history(&mut self, mesh: &MeshData, history: bool) -> VkResult<MeshId> {
        if mesh.vertices.is_empty() || mesh.indices.is_empty() {
            return Err(VkError::InvalidData { what: mesh.name.clone(), problem: "mesh has no triangles".into() });
        }
        let vertex_base = self.uploaded.0 + self.pending_vertices.len() as u64;
        let index_base = self.uploaded.1 + self.pending_indices.len() as u64;
        let (Ok(vertex_offset), Ok(first_index), Ok(index_count)) =
            (i32::try_from(vertex_base), u32::try_from(index_base), u32::try_from(mesh.indices.len()))
        else {
            return Err(VkError::Limit { what: format!("{}: the mesh pool", mesh.name), limit: "2^31 vertices" });
        };
        self.pending_vertices.extend_from_slice(&mesh.vertices);
        if history {
            self.pending_vertices.extend_from_slice(&mesh.vertices);
        }
        self.pending_indices.extend_from_slice(&mesh.indices);
        self.cpu_indices.extend_from_slice(&mesh.indices);
        self.meshes.push(PooledMesh {
            first_index,
            index_count,
            vertex_offset,
            vertex_count: mesh.vertices.len() as u32,
            history: if history { mesh.vertices.len() as u32 } else { 0 },
            aabb: mesh.aabb,
            name: mesh.name.clone(),
        });
        Ok(MeshId(self.meshes.len() - 1))
    }

    pub fn get(&self, id: MeshId) -> Option<&PooledMesh> {
        self.meshes.get(id.0)
    }

    pub fn len(&self) -> usize {
        self.meshes.len()
    }

    pub fn is_empty(&self) -> bool {
        self.meshes.is_empty()
    }

    /// How many vertices the pool's vertex buffer holds before it must grow.
    pub fn vertex_capacity(&self) -> u64 {
        self.vertices.as_ref().map_or(0, |b| b.size / size_of::<Vertex>() as u64)
    }

    /// Every index of every mesh, in pool order (mesh `m` at its `first_index`).
    pub fn cpu_indices(&self) -> &[u32] {
        &self.cpu_indices
    }

    /// The vertex and index buffers, once something was flushed.
    pub fn buffers(&self) -> Option<(vk::Buffer, vk::Buffer)> {
        Some((self.vertices.as_ref()?.raw, self.indices.as_ref()?.raw))
    }

    /// The vertex buffer, once something was flushed (the deform pass writes into it).
    pub fn vertex_buffer(&self) -> Option<&Buffer> {
        self.vertices.as_ref()
    }

    /// For tests: mesh `id`'s vertices as the GPU holds them now (waits; copies through a
    /// host-visible buffer).
    #[doc(hidden)]
    pub fn read_vertices(&self, id: MeshId) -> VkResult<Vec<Vertex>> {
        let (Some(m), Some(vertices)) = (self.get(id), self.vertices.as_ref()) else { return Ok(Vec::new()) };
        let size = m.vertex_count as u64 * size_of::<Vertex>() as u64;
        let offset = m.vertex_offset as u64 * size_of::<Vertex>() as u64;
        let mut readback = Buffer::new(
            &self.device,
            &BufferDesc {
                name: "mesh pool readback",
                size,
                usage: vk::BufferUsageFlags::TRANSFER_DST,
                location: MemoryLocation::GpuToCpu,
            },
        )?;
        let mut g = Graph::default();
        let from = g.buffer("mesh pool vertices", Lifetime::Imported, vertices);
        let into = g.buffer("mesh pool readback", Lifetime::Imported, &readback);
        g.export_as(into, Access::Buffer(BufferAccess::HostRead));
        let (src, dst) = (vertices.raw, readback.raw);
        g.pass("mesh pool readback", Queue::Transfer)
            .read_buffer(from, BufferAccess::TransferSrc)
            .write_buffer(into, BufferAccess::TransferDst)
            .record(move |ctx| {
                // SAFETY: the range lies inside the pool (the mesh's own) and the readback holds it.
                let copy = vk::BufferCopy::default().src_offset(offset).size(size);
                unsafe { ctx.device.raw.cmd_copy_buffer(ctx.cmd, src, dst, &[copy]) };
                Ok(())
            });
        g.submit_and_wait(&self.device, "mesh pool readback")?;
        Ok(bytemuck::pod_collect_to_vec(readback.mapped_mut()?))
    }

    /// Binds the pool's buffers as vertex binding 0 and the index buffer (no-op while empty).
    pub fn bind(&self, device: &ash::Device, cmd: vk::CommandBuffer) {
        if let Some((vertices, indices)) = self.buffers() {
            // SAFETY: `cmd` is recording; the buffers retire through the device, so they
            // outlive every frame that bound them.
            unsafe {
                device.cmd_bind_vertex_buffers(cmd, 0, &[vertices], &[0]);
                device.cmd_bind_index_buffer(cmd, indices, 0, vk::IndexType::UINT32);
            }
        }
    }

    /// Uploads every queued mesh: one staging buffer, one submit (waited for).
    pub fn flush(&mut self) -> VkResult<()> {
        if self.pending_vertices.is_empty() {
            return Ok(());
        }
        let device = self.device.clone();
        let vertex_bytes: &[u8] = bytemuck::cast_slice(&self.pending_vertices);
        let index_bytes: &[u8] = bytemuck::cast_slice(&self.pending_indices);
        let vertex_size = size_of::<Vertex>() as u64;
        let need =
            (self.uploaded.0 + self.pending_vertices.len() as u64, self.uploaded.1 + self.pending_indices.len() as u64);
        let grow_vertices = grown(
            &device,
            &self.vertices,
            need.0 * vertex_size,
            "mesh pool vertices",
            // Storage too: the deform pass writes deformed meshes' copies in place.
            vk::BufferUsageFlags::VERTEX_BUFFER | vk::BufferUsageFlags::STORAGE_BUFFER,
        )?;
        let grow_indices =
            grown(&device, &self.indices, need.1 * 4, "mesh pool indices", vk::BufferUsageFlags::INDEX_BUFFER)?;

        let mut staging = Buffer::new(
            &device,
            &BufferDesc {
                name: "mesh pool staging",
                size: (vertex_bytes.len() + index_bytes.len()) as u64,
                usage: vk::BufferUsageFlags::TRANSFER_SRC,
                location: MemoryLocation::CpuToGpu,
            },
        )?;
        staging.write(0, vertex_bytes)?;
        staging.write(vertex_bytes.len(), index_bytes)?;
        let old = (self.uploaded.0 * vertex_size, self.uploaded.1 * 4);
        let (Some(vertices), Some(indices)) =
            (grow_vertices.as_ref().or(self.vertices.as_ref()), grow_indices.as_ref().or(self.indices.as_ref()))
        else {
            return Err(VkError::Internal("mesh pool: no buffers after growing".into()));
        };
        // A graph of one pass: copies into the pool (an old, smaller pool's contents first), the
        // pool then ready for vertex input. Earlier flushes were waited for, so the old buffers
        // are only read.
        let mut g = Graph::default();
        let vertex_id = g.buffer("mesh pool vertices", Lifetime::Imported, vertices);
        let index_id = g.buffer("mesh pool indices", Lifetime::Imported, indices);
        g.export_as(vertex_id, Access::Buffer(BufferAccess::VertexInput));
        g.export_as(index_id, Access::Buffer(BufferAccess::VertexInput));
        // The pool's old contents, read when it grew.
        let grown_from = [(&grow_vertices, &self.vertices, old.0), (&grow_indices, &self.indices, old.1)];
        let old_ids: Vec<_> = grown_from
            .into_iter()
            .filter_map(|(new, old_buffer, bytes)| match (new, old_buffer) {
                (Some(_), Some(old_buffer)) if bytes > 0 => {
                    Some(g.buffer(format!("{} (old)", old_buffer.name), Lifetime::Imported, old_buffer))
                }
                _ => None,
            })
            .collect();
        let mut pass = g
            .pass("mesh pool upload", Queue::Transfer)
            .modify_buffer(vertex_id, BufferAccess::TransferDst)
            .modify_buffer(index_id, BufferAccess::TransferDst);
        for id in old_ids {
            pass = pass.read_buffer(id, BufferAccess::TransferSrc);
        }
        let (old_vertices, old_indices) = (&self.vertices, &self.indices);
        let (new_vertices, new_indices) = (&grow_vertices, &grow_indices);
        pass.record(|ctx| {
            let (d, cmd) = (&ctx.device.raw, ctx.cmd);
            // SAFETY: every range lies inside its buffer (sizes computed above); `cmd` is
            // recording; the pass declared the accesses.
            unsafe {
                if let (Some(new), Some(old_buffer), 1..) = (new_vertices, old_vertices, old.0) {
                    d.cmd_copy_buffer(cmd, old_buffer.raw, new.raw, &[vk::BufferCopy::default().size(old.0)]);
                }
                if let (Some(new), Some(old_buffer), 1..) = (new_indices, old_indices, old.1) {
                    d.cmd_copy_buffer(cmd, old_buffer.raw, new.raw, &[vk::BufferCopy::default().size(old.1)]);
                }
                let v = vk::BufferCopy::default().dst_offset(old.0).size(vertex_bytes.len() as u64);
                d.cmd_copy_buffer(cmd, staging.raw, vertices.raw, &[v]);
                let i = vk::BufferCopy::default()
                    .src_offset(vertex_bytes.len() as u64)
                    .dst_offset(old.1)
                    .size(index_bytes.len() as u64);
                d.cmd_copy_buffer(cmd, staging.raw, indices.raw, &[i]);
            }
            Ok(())
        });
        g.submit_and_wait(&device, "mesh pool upload")?;
        if let Some(b) = grow_vertices {
            self.vertices = Some(b);
        }
        if let Some(b) = grow_indices {
            self.indices = Some(b);
        }
        self.uploaded = need;
        self.pending_vertices.clear();
        self.pending_indices.clear();
        self.upload_submits += 1;
        Ok(())
    }
}

/// A bigger buffer (the next power of two of `bytes`, at least [`MIN_CAPACITY`] elements' worth)
/// when `current` cannot hold `bytes`; `None` when it can.
fn grown(
    device: &Arc<Device>,
    current: &Option<Buffer>,
    bytes: u64,
    name: &str,
    usage: vk::BufferUsageFlags,
) -> VkResult<Option<Buffer>> {
    if current.as_ref().is_some_and(|b| b.size >= bytes) {
        return Ok(None);
    }
    let size = bytes.next_power_of_two().max(MIN_CAPACITY * 4);
    let usage = usage | vk::BufferUsageFlags::TRANSFER_DST | vk::BufferUsageFlags::TRANSFER_SRC;
    Buffer::new(device, &BufferDesc { name, size, usage, location: MemoryLocation::GpuOnly }).map(Some)
}
