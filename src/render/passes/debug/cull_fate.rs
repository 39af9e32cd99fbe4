//! The culling debug view: with `bounds`, each object's box is drawn in the colour of what the
//! camera's culling did with it, on either path: drawn, frustum-culled or occlusion-culled.
//! With GPU culling the fates are the GPU's own (its per-object statuses, read back after the
//! frame that wrote them, so a frame late); on the CPU path (and for the blended objects the
//! CPU sorts either way) they come from the CPU's draw list.

use crate::render::gbuffer::MeshDraw;
use crate::render::gpu_cull::NO_BUCKET;
use crate::shaders::constants::{CULL_STATUS_HIDDEN_NOW, CULL_STATUS_OCCLUDED, CULL_STATUS_VISIBLE};
use glam::Vec4;

/// A box the camera drew.
pub const DRAWN: Vec4 = super::lines::BOUNDS;
/// A box outside the camera's frustum.
pub const FRUSTUM_CULLED: Vec4 = Vec4::new(0.9, 0.25, 0.1, 1.0);
/// A box inside the frustum that the depth pyramid proved hidden.
pub const OCCLUSION_CULLED: Vec4 = Vec4::new(0.0, 0.9, 1.0, 1.0);

/// What the GPU culler found, for [`fate_colors`]: per object its status (`CULL_STATUS_*`,
/// a frame late) and its camera bucket (`NO_BUCKET`: blended, on the CPU list).
pub struct GpuFates<'a> {
    pub status: &'a [u32],
    pub bucket_of_object: &'a [u32],
}

/// The colour of each of `objects` boxes: from `gpu` where it has the object's status, else from
/// `cpu_draws` (drawn when listed, else frustum-culled).
pub fn fate_colors(objects: usize, cpu_draws: &[MeshDraw], gpu: Option<GpuFates>) -> Vec<Vec4> {
    let mut colors = vec![FRUSTUM_CULLED; objects];
    for draw in cpu_draws {
        if let Some(c) = colors.get_mut(draw.object as usize) {
            *c = DRAWN;
        }
    }
    let Some(gpu) = gpu else { return colors };
    for (i, color) in colors.iter_mut().enumerate() {
        if gpu.bucket_of_object.get(i).is_none_or(|&b| b == NO_BUCKET) {
            continue;
        }
        // No status yet (the first frame): drawn, the overlay's colour before it knew more.
        *color = match gpu.status.get(i).copied() {
            None | Some(CULL_STATUS_VISIBLE | CULL_STATUS_HIDDEN_NOW) => DRAWN,
            Some(CULL_STATUS_OCCLUDED) => OCCLUSION_CULLED,
            Some(_) => FRUSTUM_CULLED,
        };
    }
    colors
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::pipelines::{MeshPass, PipelineKey};
    use crate::render::scene_input::{Cull, MaterialId, MeshId, Shader};
    use crate::shaders::constants::CULL_STATUS_CULLED;

    #[test]
    fn gpu_statuses_colour_bucketed_objects_and_the_cpu_list_the_rest() {
        let draw = |object| MeshDraw {
            object,
            mesh: MeshId(0),
            material: MaterialId(0),
            pipeline: PipelineKey {
                pass: MeshPass::GBuffer,
                shader: Shader::Pbr,
                cull: Cull::Back,
                wireframe: false,
                maps: 0,
                layers: 0,
            },
            mirrored: false,
            first_index: 0,
            index_count: 0,
        };
        assert_eq!(fate_colors(3, &[draw(1)], None), vec![FRUSTUM_CULLED, DRAWN, FRUSTUM_CULLED]);
        let status = [CULL_STATUS_CULLED, CULL_STATUS_VISIBLE, CULL_STATUS_OCCLUDED, CULL_STATUS_HIDDEN_NOW, 0];
        let bucket_of_object = [0, 0, 0, 0, NO_BUCKET, 0];
        let gpu = GpuFates { status: &status, bucket_of_object: &bucket_of_object };
        assert_eq!(
            fate_colors(6, &[draw(4)], Some(gpu)),
            vec![FRUSTUM_CULLED, DRAWN, OCCLUSION_CULLED, DRAWN, DRAWN, DRAWN],
            "the blended object 4 is the CPU's; object 5 has no status yet"
        );
    }
}
