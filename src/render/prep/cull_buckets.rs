//! GPU culling's camera buckets: the opaque objects grouped by (pipeline, material, winding),
//! each group drawn with one `vkCmdDrawIndexedIndirectCount`, in the order the CPU's sort keys
//! would draw them (pipeline, then material). Assigned once and kept: rebuilt only when an
//! object changes group (another material, or a transform that flips its winding) or the object
//! list is replaced, so a frame where objects only move costs nothing here.

use crate::assets::Cull;
use crate::render::materials::Materials;
use crate::render::pipelines::{layered_also, MeshPass, PipelineKey};
use crate::render::scene_input::{DrawObject, MaterialId};
use crate::shaders::constants::{
    CULL_SHADOW_FACES_SHIFT, SHADOW_FACES_BOTH, SHADOW_FACES_CCW, SHADOW_FACES_CW, SHADOW_FACES_NONE,
    SHADOW_FACE_CLASSES,
};
use crate::vk::{VkError, VkResult};

/// An object drawn by no camera bucket (`CULL_NO_BUCKET`): blended, sorted on the CPU instead.
pub const NO_BUCKET: u32 = crate::shaders::constants::CULL_NO_BUCKET;

/// One camera bucket: the G-buffer draws it as one indirect multi-draw.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CameraBucket {
    pub pipeline: PipelineKey,
    pub material: MaterialId,
    /// Drawn with clockwise front faces (a mirroring transform).
    pub mirrored: bool,
}

/// How an object is drawn into shadow maps (`SHADOW_FACES_*`): not at all unless it casts,
/// else with the faces its material draws (both for a two-sided one), as wound on screen after
/// its transform (a mirroring one flips them). A closed mesh's far faces never reach a shadow
/// map's depth (its near faces are nearer the light), so drawing only the faces a material
/// shows leaves the maps as they were at half the triangles; a single-sided surface seen from
/// behind by the light casts nothing, as engines' shadow passes that follow the material's
/// culling do.
pub fn shadow_faces(cull: Cull, mirrored: bool, casts: bool) -> u32 {
    match (casts, cull, mirrored) {
        (false, _, _) => SHADOW_FACES_NONE,
        (true, Cull::None, _) => SHADOW_FACES_BOTH,
        (true, Cull::Back, false) | (true, Cull::Front, true) => SHADOW_FACES_CCW,
        (true, Cull::Back, true) | (true, Cull::Front, false) => SHADOW_FACES_CW,
    }
}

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
    /// The objects in camera buckets that the layered pass shades again (extension layers):
    /// it draws them from the CPU's list.
    pub layered: Vec<u32>,
    /// Objects in some camera bucket.
    pub tested: u32,
    /// Per object, how it is drawn into shadow maps (`SHADOW_FACES_*`).
    pub shadow_faces: Vec<u32>,
    /// Objects in each casting class (`SHADOW_FACES_BOTH`, `_CCW`, `_CW`): the room each shadow
    /// view's bucket of that class needs.
    pub shadow_sizes: [u32; SHADOW_FACE_CLASSES as usize],
}

impl CullBuckets {
    /// The group `object` (index `i`) falls in.
    pub fn group_of(&mut self, i: usize, object: &DrawObject, materials: &Materials) -> VkResult<GroupKey> {
        let pipeline = self.pipeline_of(i, object, materials)?;
        if pipeline.pass == MeshPass::Forward {
            return Ok(NO_BUCKET);
        }
        let mirrored = object.world.determinant() < 0.0;
        Ok(2 * object.material.0 as u32 + u32::from(mirrored))
    }

    /// How `object` (index `i`) is drawn into shadow maps.
    pub fn shadow_faces_of(&mut self, i: usize, object: &DrawObject, materials: &Materials) -> VkResult<u32> {
        let pipeline = self.pipeline_of(i, object, materials)?;
        Ok(shadow_faces(pipeline.cull, object.world.determinant() < 0.0, object.cast_shadows))
    }

    /// Sets object `i`'s shadow faces, keeping the class sizes.
    pub fn set_shadow_faces(&mut self, i: usize, faces: u32) {
        let Some(old) = self.shadow_faces.get_mut(i) else { return };
        if let Some(n) = class_index(*old).and_then(|c| self.shadow_sizes.get_mut(c)) {
            *n -= 1;
        }
        *old = faces;
        if let Some(n) = class_index(faces).and_then(|c| self.shadow_sizes.get_mut(c)) {
            *n += 1;
        }
    }

    /// `CullObject::draw.w` of object `i`: its camera bucket and its shadow faces.
    pub fn draw_word(&self, i: usize) -> u32 {
        let bucket = self.bucket_of_object.get(i).copied().unwrap_or(NO_BUCKET);
        let faces = self.shadow_faces.get(i).copied().unwrap_or(SHADOW_FACES_NONE);
        bucket | (faces << CULL_SHADOW_FACES_SHIFT)
    }

    /// The pipeline `object`'s material draws with (looked up once per material).
    fn pipeline_of(&mut self, i: usize, object: &DrawObject, materials: &Materials) -> VkResult<PipelineKey> {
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
                let key = PipelineKey::of(MeshPass::of(material), material);
                self.pipeline_of[m] = Some(key);
                key
            }
        };
        Ok(pipeline)
    }

    /// The group object `i` was last assigned.
    pub fn group(&self, i: usize) -> Option<GroupKey> {
        self.groups.get(i).copied()
    }

    /// Assigns every object its group and bucket, buckets ranked by pipeline then material
    /// (then winding), as the CPU's sort keys order them.
    pub fn rebuild(&mut self, objects: &[DrawObject], materials: &Materials) -> VkResult<()> {
        self.groups.clear();
        self.shadow_faces.clear();
        self.shadow_sizes = [0; SHADOW_FACE_CLASSES as usize];
        for (i, o) in objects.iter().enumerate() {
            let g = self.group_of(i, o, materials)?;
            self.groups.push(g);
            let faces = self.shadow_faces_of(i, o, materials)?;
            self.shadow_faces.push(SHADOW_FACES_NONE);
            self.set_shadow_faces(i, faces);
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
        self.layered.clear();
        for (i, o) in objects.iter().enumerate() {
            if materials.get(o.material).is_some_and(|(m, _)| layered_also(m)) {
                self.layered.push(i as u32);
            }
        }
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

/// The shadow bucket of a casting class within a view's (`None`: casts nothing).
pub fn class_index(faces: u32) -> Option<usize> {
    (SHADOW_FACES_BOTH..=SHADOW_FACES_CW).contains(&faces).then(|| (faces - SHADOW_FACES_BOTH) as usize)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_caster_keeps_the_faces_its_material_draws_through_its_own_winding() {
        assert_eq!(shadow_faces(Cull::Back, false, true), SHADOW_FACES_CCW);
        assert_eq!(shadow_faces(Cull::Back, true, true), SHADOW_FACES_CW, "a mirror flips the winding");
        assert_eq!(shadow_faces(Cull::Front, false, true), SHADOW_FACES_CW);
        assert_eq!(shadow_faces(Cull::Front, true, true), SHADOW_FACES_CCW);
        assert_eq!(shadow_faces(Cull::None, true, true), SHADOW_FACES_BOTH);
        for cull in [Cull::Back, Cull::Front, Cull::None] {
            assert_eq!(shadow_faces(cull, false, false), SHADOW_FACES_NONE);
        }
        let classes: Vec<_> =
            [SHADOW_FACES_NONE, SHADOW_FACES_BOTH, SHADOW_FACES_CCW, SHADOW_FACES_CW].map(class_index).to_vec();
        assert_eq!(classes, vec![None, Some(0), Some(1), Some(2)]);
    }
}
