//! The scene's objects as the GPU holds them between frames: each object's `ObjectData`
//! (model and normal matrices) and `CullObject` (local box, mesh-pool range, camera bucket), and
//! on the CPU its world box. A frame writes only the objects that changed since a slot's
//! buffers were last written, so a static object costs nothing after its first frame and a
//! moving one one write per frame slot.
//!
//! What changed comes from the frame's [`ObjectChanges`] (the scene's hierarchy revisions, see
//! `SceneGpu::frame`); a frame that cannot say (a hand-built [`RenderScene`]) is compared object
//! by object with the copy kept here, which is correct for any edit, and slower.

use crate::assets::Aabb;
use crate::render::cull::AabbSoa;
use crate::render::cull_buckets::CullBuckets;
use crate::render::gpu_types::{CullObject, ObjectData};
use crate::render::materials::Materials;
use crate::render::mesh_pool::MeshPool;
use crate::render::scene_input::{DrawObject, ObjectChanges, RenderScene};
use crate::vk::VkResult;
use glam::{UVec4, Vec4};

/// Which objects a frame slot's buffers lack.
#[derive(Clone, Debug)]
enum Pending {
    /// Every object (a new list, grown buffers, re-bucketed objects).
    All,
    /// These, each once (`marked[i]`: `i` is listed).
    Some { list: Vec<u32>, marked: Vec<bool> },
}

/// The objects a slot must write this frame: `None` all of them, else these indices.
pub type SlotWrites<'a> = Option<&'a [u32]>;

#[derive(Default)]
pub struct ObjectStore {
    /// What the GPU copies describe, compared with when a frame does not say what changed.
    objects: Vec<DrawObject>,
    pub data: Vec<ObjectData>,
    pub cull: Vec<CullObject>,
    /// World boxes by object (the CPU culler's input, and the shadow plan's scene bounds).
    pub boxes: AabbSoa,
    /// The union of `boxes` (`None` until the first sync: empty).
    bounds: Option<Aabb>,
    pub buckets: CullBuckets,
    /// The (list, revision) the copies hold, when the frame named one.
    synced: Option<(u64, u64)>,
    pending: Vec<Pending>,
    /// Scratch: this frame's changed objects.
    changed: Vec<u32>,
    /// Objects written into the CPU copies by the last `sync` (for profiling and tests).
    pub last_changed: usize,
    /// The world boxes, before and after, of every object the last `sync` changed (what the
    /// shadow cache tests its views against).
    moved: Vec<Aabb>,
    /// Moves when a `sync` changes more than it lists in `moved`: a new object list, new buckets.
    epoch: u64,
    /// Objects whose matrix the last `sync` changed: their `previous_model` is last frame's,
    /// and the next frame they do not move in must write it again (the object stopped).
    in_motion: Vec<u32>,
    /// Scratch, one flag per object: listed in this frame's `changed`.
    flagged: Vec<bool>,
}

impl ObjectStore {
    /// The union of every object's world box.
    pub fn bounds(&self) -> Aabb {
        self.bounds.unwrap_or(Aabb::EMPTY)
    }

    pub fn len(&self) -> usize {
        self.objects.len()
    }

    pub fn is_empty(&self) -> bool {
        self.objects.is_empty()
    }

    /// The world boxes, old and new, of the objects the last `sync` changed.
    pub fn moved(&self) -> &[Aabb] {
        &self.moved
    }

    /// Moves whenever the objects changed in a way `moved` does not list.
    pub fn epoch(&self) -> u64 {
        self.epoch
    }

    /// Brings the CPU copies in line with `scene.objects` and notes, for each of `slots` frame
    /// slots, what its buffers now lack.
    pub fn sync(
        &mut self,
        scene: &RenderScene,
        meshes: &MeshPool,
        materials: &Materials,
        slots: usize,
    ) -> VkResult<()> {
        if self.pending.len() != slots {
            self.pending = vec![Pending::All; slots];
        }
        let n = scene.objects.len();
        let known = scene.object_changes.as_ref().map(|c| (c.list, c.revision));
        self.moved.clear();
        if n != self.objects.len() {
            self.replace_all(scene, meshes, materials)?;
            self.last_changed = n;
            self.synced = known;
            return Ok(());
        }
        self.changed.clear();
        if known.is_some() && known == self.synced {
            // Nothing changed; objects that moved the frame before still stop moving.
            self.last_changed = 0;
            self.settle(n, false);
            return Ok(());
        }
        match &scene.object_changes {
            Some(ObjectChanges { list, base: Some(base), moved, .. }) if self.synced == Some((*list, *base)) => {
                self.changed.extend(moved.iter().copied().filter(|&i| (i as usize) < n));
            }
            // Unknown or from another revision: compare every object.
            _ => {
                let kept = &self.objects;
                self.changed.extend((0..n as u32).filter(|&i| !same(&kept[i as usize], &scene.objects[i as usize])));
            }
        }
        self.last_changed = self.changed.len();
        let mut rebucket = false;
        let changed = std::mem::take(&mut self.changed);
        for &i in &changed {
            let i = i as usize;
            let object = &scene.objects[i];
            let group = self.buckets.group_of(i, object, materials)?;
            rebucket |= self.buckets.group(i) != Some(group);
            let faces = self.buckets.shadow_faces_of(i, object, materials)?;
            self.buckets.set_shadow_faces(i, faces);
            let previous = std::mem::replace(&mut self.objects[i], *object).world;
            let before = self.boxes.get(i);
            self.write_object(i, meshes);
            self.data[i].previous_model = previous;
            self.moved.extend(before.into_iter().chain(self.boxes.get(i)).filter(|b| !b.is_empty()));
        }
        if !changed.is_empty() {
            self.bounds = Some(union(&self.boxes));
        }
        self.changed = changed;
        self.synced = known;
        self.settle(n, rebucket);
        if rebucket {
            self.buckets.rebuild(&self.objects, materials)?;
            self.apply_buckets();
            self.pending.iter_mut().for_each(|p| *p = Pending::All);
        }
        Ok(())
    }

    /// Ends a sync whose changed objects are in `self.changed`: objects that moved the frame
    /// before and not in this one have stopped (their `previous_model` becomes their model),
    /// the frame slots learn what to write, and the objects in motion are remembered. With
    /// `all_pending` every slot writes every object anyway.
    fn settle(&mut self, n: usize, all_pending: bool) {
        self.flagged.resize(n, false);
        for &i in &self.changed {
            self.flagged[i as usize] = true;
        }
        let mut stopped = std::mem::take(&mut self.in_motion);
        stopped.retain(|&i| (i as usize) < n && !self.flagged[i as usize]);
        for &i in &stopped {
            let d = &mut self.data[i as usize];
            d.previous_model = d.model;
        }
        if !all_pending {
            for p in &mut self.pending {
                mark(p, &self.changed, n);
                mark(p, &stopped, n);
            }
        }
        for &i in &self.changed {
            self.flagged[i as usize] = false;
        }
        let data = &self.data;
        self.in_motion.clear();
        self.in_motion.extend(self.changed.iter().copied().filter(|&i| {
            let d = &data[i as usize];
            d.previous_model != d.model
        }));
    }

    /// What slot `slot` must write this frame.
    pub fn writes(&self, slot: usize) -> SlotWrites<'_> {
        match self.pending.get(slot) {
            Some(Pending::Some { list, .. }) => Some(list),
            _ => None,
        }
    }

    /// Slot `slot`'s buffers now hold every object.
    pub fn written(&mut self, slot: usize) {
        if let Some(p) = self.pending.get_mut(slot) {
            match p {
                Pending::Some { list, marked } => {
                    for &i in list.iter() {
                        marked[i as usize] = false;
                    }
                    list.clear();
                }
                Pending::All => *p = Pending::Some { list: Vec::new(), marked: vec![false; self.objects.len()] },
            }
        }
    }

    /// Slot `slot`'s buffers were replaced (grown): they must be written in full.
    pub fn lost(&mut self, slot: usize) {
        if let Some(p) = self.pending.get_mut(slot) {
            *p = Pending::All;
        }
    }

    fn replace_all(&mut self, scene: &RenderScene, meshes: &MeshPool, materials: &Materials) -> VkResult<()> {
        let n = scene.objects.len();
        self.objects.clear();
        self.objects.extend_from_slice(&scene.objects);
        self.data.resize(n, ObjectData::new(glam::Mat4::IDENTITY));
        self.cull.resize(n, CullObject::default());
        self.boxes.clear();
        for i in 0..n {
            self.boxes.push(&Aabb::EMPTY);
            self.write_object(i, meshes);
        }
        self.data.truncate(n);
        self.cull.truncate(n);
        self.buckets.rebuild(&self.objects, materials)?;
        self.apply_buckets();
        self.bounds = Some(union(&self.boxes));
        self.pending.iter_mut().for_each(|p| *p = Pending::All);
        // A new list has no frame before to move from.
        self.in_motion.clear();
        Ok(())
    }

    /// Object `i`'s matrices, world box and cull record from `self.objects[i]`.
    fn write_object(&mut self, i: usize, meshes: &MeshPool) {
        let object = &self.objects[i];
        self.data[i] = ObjectData::new(object.world);
        let mesh = meshes.get(object.mesh);
        self.data[i].motion.x = mesh.map_or(0, |m| m.history);
        let local = mesh.map_or(Aabb::EMPTY, |m| m.aabb);
        self.boxes.set(i, &local.transformed(&object.world));
        let c = &mut self.cull[i];
        // The shader transforms the local box as `Aabb::transformed` does; an empty one (or no
        // such mesh: the CPU path skips it) has a negative extent and is culled.
        (c.local_center, c.local_extent) = if local.is_empty() {
            (Vec4::ZERO, Vec4::splat(-1.0))
        } else {
            (local.center().extend(0.0), local.half_extent().extend(0.0))
        };
        let (first_index, count, vertex_offset) = match (mesh, object.index_range) {
            (Some(m), Some((f, n))) => (m.first_index + f, n, m.vertex_offset),
            (Some(m), None) => (m.first_index, m.index_count, m.vertex_offset),
            (None, _) => (0, 0, 0),
        };
        c.draw = UVec4::new(first_index, count, vertex_offset as u32, self.buckets.draw_word(i));
    }

    fn apply_buckets(&mut self) {
        self.epoch += 1;
        for (i, c) in self.cull.iter_mut().enumerate() {
            c.draw.w = self.buckets.draw_word(i);
        }
    }
}

/// Whether two objects draw the same (bitwise, so a NaN matrix equals itself).
fn same(a: &DrawObject, b: &DrawObject) -> bool {
    a.mesh == b.mesh
        && a.material == b.material
        && a.cast_shadows == b.cast_shadows
        && a.index_range == b.index_range
        && bytemuck::bytes_of(&a.world) == bytemuck::bytes_of(&b.world)
}

fn mark(p: &mut Pending, changed: &[u32], n: usize) {
    let Pending::Some { list, marked } = p else { return };
    marked.resize(n, false);
    for &i in changed {
        if !std::mem::replace(&mut marked[i as usize], true) {
            list.push(i);
        }
    }
}

fn union(boxes: &AabbSoa) -> Aabb {
    (0..boxes.len()).filter_map(|i| boxes.get(i)).fold(Aabb::EMPTY, |b, a| b.union(&a))
}
