//! The scene's GPU resources, uploaded at load and kept while the scene is shown: meshes,
//! materials and their textures, skybox cube maps, and the environments precomputed for
//! image-based lighting. Frames read them; only loading (and hot reload of a scene) writes them.

use crate::assets::environment::EnvironmentImage;
use crate::assets::MeshData;
use crate::render::anisotropy::AnisotropicFilter;
use crate::render::ibl::{EnvironmentId, IblDesc, IblState};
use crate::render::materials::{Materials, TextureUpload};
use crate::render::mesh_pool::{MeshPool, PooledMesh};
use crate::render::object_store::ObjectStore;
use crate::render::scene_input::{CubeMapId, MeshId, RenderScene};
use crate::vk::pipeline_cache::PipelineCache;
use crate::vk::upload::upload_image;
use crate::vk::{Device, Image, ImageDesc, VkError, VkResult};
use ash::vk;
use std::sync::Arc;

/// Teardown: each field retires its own handles to the device.
pub struct GpuScene {
    /// Every mesh, in one shared vertex and index buffer.
    pub meshes: MeshPool,
    pub materials: Materials,
    cube_maps: Vec<Image>,
    /// HDR environments precomputed for image-based lighting.
    pub ibl: IblState,
    /// The objects as the frame slots' buffers hold them (CPU copies and what each slot lacks).
    pub objects: ObjectStore,
    device: Arc<Device>,
}

impl GpuScene {
    /// `filter`: resolved (`AnisotropicFilter::resolve`), for every material of the scene's life.
    pub fn new(device: &Arc<Device>, cache: &Arc<PipelineCache>, filter: AnisotropicFilter) -> VkResult<GpuScene> {
        Ok(GpuScene {
            meshes: MeshPool::new(device),
            materials: Materials::new(device, filter)?,
            cube_maps: Vec::new(),
            ibl: IblState::new(device, cache)?,
            objects: ObjectStore::default(),
            device: device.clone(),
        })
    }

    /// Adds `mesh` to the mesh pool and returns the id draws refer to it by. The upload waits
    /// for [`GpuScene::flush_uploads`] or the next frame, so a scene's meshes go in one submit.
    pub fn add_mesh(&mut self, mesh: &MeshData) -> VkResult<MeshId> {
        self.meshes.add(mesh)
    }

    /// A mesh the deform pass rewrites each frame, with room for last frame's positions
    /// ([`MeshPool::add_deformable`]).
    pub fn add_deformable_mesh(&mut self, mesh: &MeshData) -> VkResult<MeshId> {
        self.meshes.add_deformable(mesh)
    }

    /// Uploads every mesh added since the last flush (one staging buffer, one submit).
    pub fn flush_uploads(&mut self) -> VkResult<()> {
        self.meshes.flush()
    }

    /// Brings the kept objects in line with `scene`'s (only what changed), for `slots` frame
    /// slots.
    pub fn sync_objects(&mut self, scene: &RenderScene, slots: usize) -> VkResult<()> {
        self.objects.sync(scene, &self.meshes, &self.materials, slots)
    }

    pub fn mesh(&self, id: MeshId) -> Option<&PooledMesh> {
        self.meshes.get(id)
    }

    /// Uploads a six-face cube map (each level holds the faces +X, -X, +Y, -Y, +Z, -Z back to
    /// back) for use as a skybox.
    pub fn add_cube_map(&mut self, texture: &TextureUpload) -> VkResult<CubeMapId> {
        let format = if texture.srgb { vk::Format::R8G8B8A8_SRGB } else { vk::Format::R8G8B8A8_UNORM };
        let extent = vk::Extent2D { width: texture.width, height: texture.height };
        let mut desc = ImageDesc::new_2d(texture.name, extent, format, vk::ImageUsageFlags::SAMPLED);
        desc.mip_levels = texture.levels.len() as u32;
        desc.layers = 6;
        desc.cube = true;
        let mut levels = Vec::new();
        for (i, level) in texture.levels.iter().enumerate() {
            let face = ((texture.width >> i).max(1) * (texture.height >> i).max(1) * 4) as usize;
            if level.len() != face * 6 {
                return Err(VkError::InvalidData {
                    what: texture.name.to_string(),
                    problem: format!("mip {i} holds {} bytes, not six faces of {face}", level.len()),
                });
            }
            levels.push(level.chunks_exact(face).collect::<Vec<_>>());
        }
        self.cube_maps.push(upload_image(&self.device, &desc, &levels)?);
        Ok(CubeMapId(self.cube_maps.len() - 1))
    }

    /// The view of a skybox cube map.
    pub fn cube_map_view(&self, CubeMapId(i): CubeMapId) -> VkResult<vk::ImageView> {
        self.cube_maps.get(i).map(|c| c.view).ok_or_else(|| VkError::Unknown { kind: "cube map", id: i.to_string() })
    }

    /// Precomputes an HDR environment for image-based lighting (GPU compute, waited for; its
    /// timings are one-off reports, [`IblState::one_off_reports`]).
    pub fn add_environment(&mut self, image: &EnvironmentImage, desc: &IblDesc) -> VkResult<EnvironmentId> {
        self.ibl.add(image, desc)
    }
}
