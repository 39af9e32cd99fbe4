//! The mesh vertex layout as pipelines declare it.

use crate::assets::Vertex;
use crate::vk::pipeline::VertexLayout;
use ash::vk;
use std::mem::offset_of;

/// The mesh vertex layout with the attributes at `locations` (0 position, 1 normal, 2 uv,
/// 3 tangent, 4 second uv, 5 colour): a pipeline declares only what its vertex shader reads, since the validation
/// layer warns about attributes no shader consumes.
pub fn mesh_vertex_layout(locations: &[u32]) -> VertexLayout {
    let all = [
        (0, vk::Format::R32G32B32_SFLOAT, offset_of!(Vertex, position) as u32),
        (1, vk::Format::R32G32B32_SFLOAT, offset_of!(Vertex, normal) as u32),
        (2, vk::Format::R32G32_SFLOAT, offset_of!(Vertex, uv) as u32),
        (3, vk::Format::R32G32B32A32_SFLOAT, offset_of!(Vertex, tangent) as u32),
        (4, vk::Format::R32G32_SFLOAT, offset_of!(Vertex, uv1) as u32),
        (5, vk::Format::R32G32B32A32_SFLOAT, offset_of!(Vertex, color) as u32),
    ];
    VertexLayout {
        stride: std::mem::size_of::<Vertex>() as u32,
        attributes: all.into_iter().filter(|(l, _, _)| locations.contains(l)).collect(),
    }
}
