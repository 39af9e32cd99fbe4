//! GPU culling's camera buckets: the opaque objects grouped by (pipeline, material, winding),
//! each group drawn with one `vkCmdDrawIndexedIndirectCount`, in the order the CPU's sort keys
//! would draw them (pipeline, then material). Assigned once and kept: rebuilt only when an
//! object changes group (another material, or a transform that flips its winding) or the object
//! list is replaced, so a frame where objects only move costs nothing here.

use super::gpu_cull::{CameraBucket, NO_BUCKET};
use super::materials::Materials;
use super::pipelines::{MeshPass, PipelineKey};
use super::scene_input::{DrawObject, MaterialId};
use crate::vk::{VkError, VkResult};

/// An object's group before ranking: `2 * material + mirrored`, or [`NO_BUCKET`] (blended).
pub type GroupKey = u32;

#[derive(Default)]
pub struct CullBuckets {
    /// Per material, its pipeline (materials never change pipeline once added).
    pipeline_of: Vec<Option<PipelineKey>>,
    /// Per object, its group.
    groups: Vec<GroupKey>,
    /// Per object, its camera bucket (ranked), or [`NO_BUCKET`].
    pub bucket_of_object: Vec<u32>,
    /// The camera buckets in draw order.
    pub camera: Vec<CameraBucket>,
    /// Objects in each camera bucket.
    pub sizes: Vec<u32>,
    /// The objects the forward pass draws (blended materials), sorted on the CPU instead.
    pub blended: Vec<u32>,
    /// Objects in some camera bucket.
    pub tested: u32,
}

impl CullBuckets {
    /// The group `object` (index `i`) falls in.
    pub fn group_of(&mut self, i: usize, object: &DrawObject, materials: &Materials) -> VkResult<GroupKey> {
        let m = object.material.0;
        if self.pipeline_of.len() <= m {
            self.pipeline_of.resize(m + 1, None);
        }
        let pipeline = match self.pipeline_of[m] {
            Some(p) => p,
            None => {
                let (material, _) = materials
                    .get(object.material)
                    .ok_or_else(|| VkError::Unknown { kind: "material", id: format!("{m} (named by object {i})") })?;
                let pass = if material.blend { MeshPass::Forward } else { MeshPass::GBuffer };
                let key = PipelineKey::of(pass, material);
                self.pipeline_of[m] = Some(key);
                key
            }
        };
        if pipeline.pass == MeshPass::Forward {
            return Ok(NO_BUCKET);
        }
        let mirrored = object.world.determinant() < 0.0;
        Ok(2 * m as u32 + u32::from(mirrored))
    }

    /// The group object `i` was last assigned.
    pub fn group(&self, i: usize) -> Option<GroupKey> {
        self.groups.get(i).copied()
    }

    /// Assigns every object its group and bucket, buckets ranked by pipeline then material
    /// (then winding), as the CPU's sort keys order them.
    pub fn rebuild(&mut self, objects: &[DrawObject], materials: &Materials) -> VkResult<()> {
        self.groups.clear();
        for (i, o) in objects.iter().enumerate() {
            let g = self.group_of(i, o, materials)?;
            self.groups.push(g);
        }
        let mut used: Vec<GroupKey> = self.groups.iter().copied().filter(|&g| g != NO_BUCKET).collect();
        used.sort_unstable();
        used.dedup();
        // Every used group's material was looked up above, so each has its pipeline.
        let bucket = |g: GroupKey| {
            let material = MaterialId((g / 2) as usize);
            let pipeline = self.pipeline_of.get(material.0).copied().flatten()?;
            Some(CameraBucket { pipeline, material, mirrored: g % 2 == 1 })
        };
        let mut camera: Vec<CameraBucket> = used.iter().filter_map(|&g| bucket(g)).collect();
        camera.sort_by_key(|b| (b.pipeline.ordinal(), b.material.0, b.mirrored));
        let rank_of = |g: GroupKey| {
            let b = bucket(g)?;
            camera.iter().position(|c| *c == b).map(|r| r as u32)
        };
        // Group keys are dense in the material index, so a table maps them to ranks.
        let mut rank = vec![NO_BUCKET; used.last().map_or(0, |&g| g as usize + 1)];
        for &g in &used {
            rank[g as usize] = rank_of(g).unwrap_or(NO_BUCKET);
        }
        self.sizes = vec![0; camera.len()];
        self.blended.clear();
        self.bucket_of_object.clear();
        for (i, &g) in self.groups.iter().enumerate() {
            let b = if g == NO_BUCKET { NO_BUCKET } else { rank[g as usize] };
            if b == NO_BUCKET {
                self.blended.push(i as u32);
            } else {
                self.sizes[b as usize] += 1;
            }
            self.bucket_of_object.push(b);
        }
        self.tested = self.sizes.iter().sum();
        self.camera = camera;
        Ok(())
    }
}
