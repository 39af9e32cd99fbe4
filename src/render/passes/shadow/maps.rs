//! The shadow-map images: one 2D array (cascades and spot lights) and one cube-map array (point
//! lights), D32 with reverse-Z, plus a view of every layer to render into. Recreated when a scene
//! needs more layers or another size.

use crate::render::graph::{Graph, ImageState, Lifetime, ResourceId};
use crate::vk::barrier::ImageAccess;
use crate::vk::image::SubView;
use crate::vk::{Device, Image, ImageDesc, VkResult};
use ash::vk;
use std::sync::Arc;

pub const SHADOW_FORMAT: vk::Format = vk::Format::D32_SFLOAT;

pub struct ShadowMaps {
    pub size: u32,
    pub layers_2d: u32,
    pub cubes: u32,
    /// A view of every layer and every cube face to render into (owned by their images).
    pub layer_views: Vec<vk::ImageView>,
    pub face_views: Vec<vk::ImageView>,
    /// Every cube face as a layer of one 2D array: the lighting pass reads faces by texel (a
    /// cube sampler picks the face itself and offers no texel addressing for the filter taps).
    pub faces: vk::ImageView,
    pub maps_2d: Image,
    pub cube_maps: Image,
    /// How each array was last used (moved by the frame graph).
    pub state_2d: ImageState,
    pub state_cubes: ImageState,
}

/// The two arrays as resources of a frame's graph.
#[derive(Clone, Copy, Debug)]
pub struct ShadowIds {
    pub maps_2d: ResourceId,
    pub cube_maps: ResourceId,
}

impl ShadowMaps {
    /// At least one layer and one cube, so the lighting pass always has arrays to bind.
    pub fn new(device: &Arc<Device>, size: u32, layers_2d: u32, cubes: u32) -> VkResult<ShadowMaps> {
        let (layers_2d, cubes) = (layers_2d.max(1), cubes.max(1));
        // Transfer source too: tests and the debug view read maps back.
        let usage = vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT
            | vk::ImageUsageFlags::SAMPLED
            | vk::ImageUsageFlags::TRANSFER_SRC;
        let extent = vk::Extent2D { width: size, height: size };
        let mut desc = ImageDesc::new_2d("shadow maps", extent, SHADOW_FORMAT, usage);
        desc.layers = layers_2d;
        desc.array = true;
        let mut maps_2d = Image::new(device, &desc)?;
        let mut cube_desc = ImageDesc::new_2d("shadow cubes", extent, SHADOW_FORMAT, usage);
        cube_desc.layers = cubes * 6;
        cube_desc.cube = true;
        cube_desc.array = true;
        let mut cube_maps = Image::new(device, &cube_desc)?;
        let layer_views = (0..layers_2d).map(|l| maps_2d.sub_view(SubView::Layer(l))).collect::<VkResult<_>>()?;
        let face_views = (0..cubes * 6).map(|l| cube_maps.sub_view(SubView::Layer(l))).collect::<VkResult<_>>()?;
        let faces = cube_maps.sub_view(SubView::LayersAs2dArray)?;
        Ok(ShadowMaps {
            size,
            layers_2d,
            cubes,
            layer_views,
            face_views,
            faces,
            maps_2d,
            cube_maps,
            state_2d: ImageState::default(),
            state_cubes: ImageState::default(),
        })
    }

    /// Forgets what the maps hold (see [`crate::render::targets::Targets::forget_contents`]).
    pub fn forget_contents(&mut self) {
        self.state_2d.set(ImageAccess::Undefined);
        self.state_cubes.set(ImageAccess::Undefined);
    }

    /// Adds both arrays to `graph`: history, since a map the shadow cache keeps is read in a
    /// later frame than the one that rendered it.
    pub fn add_to(&self, graph: &mut Graph) -> ShadowIds {
        ShadowIds {
            maps_2d: graph.image("shadow_maps", Lifetime::History, &self.maps_2d, &self.state_2d),
            cube_maps: graph.image("shadow_cubes", Lifetime::History, &self.cube_maps, &self.state_cubes),
        }
    }

    /// Whether the 2D array's and the cube array's contents are lost (never rendered, or
    /// forgotten after a failed frame).
    pub fn lost(&self) -> (bool, bool) {
        (self.state_2d.get() == ImageAccess::Undefined, self.state_cubes.get() == ImageAccess::Undefined)
    }

    /// Whether these maps can hold a plan needing `layers_2d` layers and `cubes` cubes at `size`.
    pub fn fits(&self, size: u32, layers_2d: u32, cubes: u32) -> bool {
        self.size == size && self.layers_2d >= layers_2d && self.cubes >= cubes
    }
}
