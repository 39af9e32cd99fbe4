//! The one place in `assets` that touches Vulkan: moving CPU meshes to the GPU.

use super::mesh::{Aabb, MeshData, Vertex};
use crate::vk::barrier::BufferAccess;
use crate::vk::upload::upload_buffer;
use crate::vk::{Buffer, Device, VkError, VkResult};
use ash::vk;
use std::sync::Arc;

/// A mesh in GPU memory: interleaved vertices and `u32` indices.
pub struct GpuMesh {
    pub vertices: Buffer,
    pub indices: Buffer,
    pub index_count: u32,
    pub aabb: Aabb,
    pub name: String,
}

impl GpuMesh {
    pub fn upload(device: &Arc<Device>, mesh: &MeshData) -> VkResult<GpuMesh> {
        if mesh.vertices.is_empty() || mesh.indices.is_empty() {
            return Err(VkError::InvalidData { what: mesh.name.clone(), problem: "mesh has no triangles".into() });
        }
        let vertices = upload_buffer(
            device,
            &format!("{} vertices", mesh.name),
            vk::BufferUsageFlags::VERTEX_BUFFER,
            bytemuck::cast_slice::<Vertex, u8>(&mesh.vertices),
            BufferAccess::VertexInput,
        )?;
        let indices = upload_buffer(
            device,
            &format!("{} indices", mesh.name),
            vk::BufferUsageFlags::INDEX_BUFFER,
            bytemuck::cast_slice::<u32, u8>(&mesh.indices),
            BufferAccess::VertexInput,
        )?;
        Ok(GpuMesh {
            vertices,
            indices,
            index_count: mesh.indices.len() as u32,
            aabb: mesh.aabb,
            name: mesh.name.clone(),
        })
    }
}
