//! The bindings the lighting resolve and the forward pass both read, at the same numbers in
//! their sets: the shadow maps where shadow.glsl puts them, then the environment's prefiltered
//! cube, irradiance cube and DFG table (src/render/resources/ibl/). One place writes them for both.

use crate::vk::descriptor::Write;
use ash::vk;

/// The 2D shadow-map array (cascades and spot lights).
pub const BINDING_SHADOW_MAPS: u32 = 5;
/// Every point-light cube face as a layer of one 2D array.
pub const BINDING_SHADOW_FACES: u32 = 6;
/// The first of the environment's three views.
pub const BINDING_IBL_FIRST: u32 = 7;
pub const IBL_VIEWS: u32 = 3;

/// The writes pointing a set at shadow maps `(maps_2d, faces)`, sampled with `sampler`.
pub fn shadow_writes((maps_2d, faces): (vk::ImageView, vk::ImageView), sampler: vk::Sampler) -> [Write; 2] {
    [
        Write::SampledImage { binding: BINDING_SHADOW_MAPS, view: maps_2d, sampler },
        Write::SampledImage { binding: BINDING_SHADOW_FACES, view: faces, sampler },
    ]
}

/// The writes pointing a set at an environment's (prefiltered, irradiance, DFG) views.
pub fn ibl_writes(views: [vk::ImageView; 3], sampler: vk::Sampler) -> [Write; 3] {
    let write = |i: usize| Write::SampledImage { binding: BINDING_IBL_FIRST + i as u32, view: views[i], sampler };
    [write(0), write(1), write(2)]
}
