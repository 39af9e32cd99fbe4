//! Draw lists: a packed 64-bit sort key per draw, sorting that reuses last frame's order, and
//! counts of the state changes a walk of the sorted list costs. No Vulkan here.
//!
//! Key layout, most significant bit first (sorting the `u64` sorts the draws):
//!
//! - opaque: pass (4 bits, 63..60) | 0 (59) | pipeline (11, 58..48) | material (16, 47..32) |
//!   mesh (16, 31..16) | depth (16, 15..0)
//! - translucent: pass (4, 63..60) | 1 (59) | inverted depth (16, 58..43) | pipeline (11, 42..32) |
//!   material (16, 31..16) | mesh (16, 15..0)
//!
//! Opaque draws group by state (pipeline, then material, then mesh) so each bind happens once,
//! and use depth only to order draws within a group front to back, which helps early-Z. Blending
//! is order dependent, so translucent draws put depth *above* state: back to front across the
//! whole pass (bgfx's key does the same), state grouping only among equal depths.
//!
//! Ids that do not fit their field are an error ([`KeyOverflow`]): clamping would give two
//! pipelines or materials the same key bits and a bind walk would skip a bind it needs. Depth is
//! only an ordering hint, so it saturates instead.

use crate::render::pipelines::PipelineKey;
use crate::render::scene_input::{MaterialId, MeshId};
use thiserror::Error;

/// One draw of the pass, after culling and sorting.
#[derive(Clone, Copy, Debug)]
pub struct MeshDraw {
    /// Index into the frame's object buffer (the scene's object index).
    pub object: u32,
    pub mesh: MeshId,
    pub material: MaterialId,
    pub pipeline: PipelineKey,
    pub mirrored: bool,
    pub first_index: u32,
    /// 0 draws the whole mesh.
    pub index_count: u32,
}

pub const PASS_BITS: u32 = 4;
pub const PIPELINE_BITS: u32 = 11;
pub const MATERIAL_BITS: u32 = 16;
pub const MESH_BITS: u32 = 16;
pub const DEPTH_BITS: u32 = 16;

const TRANSLUCENT_BIT: u64 = 1 << 59;
const PASS_SHIFT: u32 = 60;

/// A draw's identities as the sort key stores them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct KeyIds {
    /// Which pass of the frame (shadow, gbuffer, ...), sorted first.
    pub pass: u32,
    /// The cached pipeline, per (material shader, pass, render state).
    pub pipeline: u32,
    /// The material, i.e. its descriptor set.
    pub material: u32,
    /// The mesh, i.e. its vertex and index buffers.
    pub mesh: u32,
}

/// An id too large for its field of the sort key.
#[derive(Clone, Copy, Debug, Error, PartialEq, Eq)]
#[error(
    "{field} id {value} does not fit the draw sort key's {bits}-bit field (at most {max})",
    max = (1u64 << bits) - 1
)]
pub struct KeyOverflow {
    pub field: &'static str,
    pub value: u32,
    pub bits: u32,
}

fn field(name: &'static str, value: u32, bits: u32) -> Result<u64, KeyOverflow> {
    if u64::from(value) >> bits == 0 {
        Ok(u64::from(value))
    } else {
        Err(KeyOverflow { field: name, value, bits })
    }
}

/// Quantises a view-space depth (distance along the view axis, positive in front) to 16 bits
/// that increase with depth. The top bits of a positive `f32` are its exponent and leading
/// mantissa bits, so this keeps a constant relative precision (1 part in 256) over every range
/// without knowing near or far. Depths behind the camera and NaN map to 0; +inf saturates.
pub fn quantize_depth(view_depth: f32) -> u16 {
    #[allow(clippy::neg_cmp_op_on_partial_ord, reason = "NaN must take this branch: `!(d > 0)` says so")]
    if !(view_depth > 0.0) {
        return 0;
    }
    // Bit 31 (sign) is zero here, so bits 30..15 are the whole top of the value.
    (view_depth.to_bits() >> 15) as u16
}

/// A packed 64-bit draw sort key; see the module docs for the layout.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct SortKey(pub u64);

impl SortKey {
    /// An opaque draw: grouped by pipeline, material and mesh, front to back within a group.
    pub fn opaque(ids: KeyIds, view_depth: f32) -> Result<SortKey, KeyOverflow> {
        let (pass, pipeline, material, mesh) = checked(ids)?;
        let depth = u64::from(quantize_depth(view_depth));
        Ok(SortKey(pass << PASS_SHIFT | pipeline << 48 | material << 32 | mesh << 16 | depth))
    }

    /// A translucent draw: after the pass's opaque draws, back to front (depth bits inverted).
    pub fn translucent(ids: KeyIds, view_depth: f32) -> Result<SortKey, KeyOverflow> {
        let (pass, pipeline, material, mesh) = checked(ids)?;
        let depth = u64::from(!quantize_depth(view_depth));
        Ok(SortKey(pass << PASS_SHIFT | TRANSLUCENT_BIT | depth << 43 | pipeline << 32 | material << 16 | mesh))
    }

    pub fn pass(self) -> u32 {
        (self.0 >> PASS_SHIFT) as u32
    }

    pub fn is_translucent(self) -> bool {
        self.0 & TRANSLUCENT_BIT != 0
    }

    pub fn pipeline(self) -> u32 {
        self.bits(if self.is_translucent() { 32 } else { 48 }, PIPELINE_BITS)
    }

    pub fn material(self) -> u32 {
        self.bits(if self.is_translucent() { 16 } else { 32 }, MATERIAL_BITS)
    }

    pub fn mesh(self) -> u32 {
        self.bits(if self.is_translucent() { 0 } else { 16 }, MESH_BITS)
    }

    /// The quantised depth ([`quantize_depth`]), un-inverted for translucent draws.
    pub fn depth(self) -> u16 {
        if self.is_translucent() {
            !(self.bits(43, DEPTH_BITS) as u16)
        } else {
            self.bits(0, DEPTH_BITS) as u16
        }
    }

    fn bits(self, shift: u32, width: u32) -> u32 {
        ((self.0 >> shift) & ((1 << width) - 1)) as u32
    }
}

fn checked(ids: KeyIds) -> Result<(u64, u64, u64, u64), KeyOverflow> {
    Ok((
        field("pass", ids.pass, PASS_BITS)?,
        field("pipeline", ids.pipeline, PIPELINE_BITS)?,
        field("material", ids.material, MATERIAL_BITS)?,
        field("mesh", ids.mesh, MESH_BITS)?,
    ))
}

/// One draw in a list: its key and the index of the draw (object) it stands for. Ordered by key,
/// then index, a total order, so stable and unstable sorts agree and frames are reproducible.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct DrawEntry {
    pub key: SortKey,
    pub draw: u32,
}

/// A pass's draws in submission order. Keep one per pass alive across frames and call
/// [`DrawList::rebuild`]: last frame's order is nearly this frame's, and the sort exploits that
/// (re-sorting after a camera step costs about a third of sorting from random order).
#[derive(Clone, Debug, Default)]
pub struct DrawList {
    entries: Vec<DrawEntry>,
    /// Per draw index, whether `rebuild` kept it from last frame (reused to avoid allocating).
    seen: Vec<bool>,
}

impl DrawList {
    pub fn new() -> DrawList {
        DrawList::default()
    }

    pub fn entries(&self) -> &[DrawEntry] {
        &self.entries
    }

    pub fn len(&self) -> usize {
        self.entries.len()
    }

    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    pub fn clear(&mut self) {
        self.entries.clear();
    }

    /// Appends a draw; call [`DrawList::sort`] before walking the list.
    pub fn push(&mut self, key: SortKey, draw: u32) {
        self.entries.push(DrawEntry { key, draw });
    }

    /// Sorts a list pushed from scratch (an order unrelated to the keys). Measured in
    /// `benches/sort.rs` (docs/performance.md): on random order `sort_unstable` (ipnsort) takes
    /// about half the time of the stable driftsort.
    pub fn sort(&mut self) {
        self.entries.sort_unstable();
    }

    /// Sorts a list still in last frame's order with this frame's keys: nearly sorted. Both std
    /// sorts detect an existing run, but for a few scattered inversions (a camera step) the
    /// stable driftsort merges short runs and measured ~2x faster than `sort_unstable`, which
    /// falls back to quicksort once the one-run scan fails. The order is total, so both agree.
    pub fn resort(&mut self) {
        self.entries.sort();
    }

    /// This frame's list from `keys[draw]` (`None`: not drawn, e.g. culled), reusing last
    /// frame's order: kept draws take their new keys in their old places, newly visible draws go
    /// at the end, then [`DrawList::resort`]. Draw indices beyond `u32::MAX` are not representable.
    pub fn rebuild(&mut self, keys: &[Option<SortKey>]) {
        self.seen.clear();
        self.seen.resize(keys.len(), false);
        let seen = &mut self.seen;
        self.entries.retain_mut(|e| match keys.get(e.draw as usize) {
            Some(Some(key)) if !seen[e.draw as usize] => {
                seen[e.draw as usize] = true;
                e.key = *key;
                true
            }
            _ => false,
        });
        for ((key, &was_kept), draw) in keys.iter().zip(seen.iter()).zip(0u32..) {
            if let (Some(key), false) = (key, was_kept) {
                self.entries.push(DrawEntry { key: *key, draw });
            }
        }
        self.resort();
    }

    /// The binds a walk of the list in its current order costs, with state read from the keys
    /// ([`DrawState::from_key`]).
    pub fn bind_counts(&self) -> BindCounts {
        BindCounts::count(self.entries.iter().map(|e| DrawState::from_key(e.key)))
    }

    /// The binds a walk of the list costs, with each draw's state given by `state`.
    pub fn bind_counts_with(&self, state: impl FnMut(&DrawEntry) -> DrawState) -> BindCounts {
        BindCounts::count(self.entries.iter().map(state))
    }
}

/// What a draw needs bound. Equal values mean the same object, so no bind between them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct DrawState {
    pub pipeline: u32,
    pub descriptor_set: u32,
    pub vertex_buffer: u32,
    pub index_buffer: u32,
}

impl DrawState {
    /// State from a key: the pipeline (made distinct per pass, since pipelines are per pass),
    /// the material's descriptor set, and the mesh's vertex and index buffers.
    pub fn from_key(key: SortKey) -> DrawState {
        DrawState {
            pipeline: key.pass() << PIPELINE_BITS | key.pipeline(),
            descriptor_set: key.material(),
            vertex_buffer: key.mesh(),
            index_buffer: key.mesh(),
        }
    }
}

/// State changes counted over a walk of draws: a bind happens for the first draw and then only
/// where a value differs from the previous draw's. A pipeline change alone does not rebind the
/// descriptor set (Vulkan keeps sets bound across pipelines with compatible layouts).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BindCounts {
    pub pipelines: u32,
    pub descriptor_sets: u32,
    pub vertex_buffers: u32,
    pub index_buffers: u32,
}

impl BindCounts {
    pub fn count(states: impl IntoIterator<Item = DrawState>) -> BindCounts {
        let mut counts = BindCounts::default();
        let mut previous: Option<DrawState> = None;
        for s in states {
            let changed = |f: fn(&DrawState) -> u32| previous.is_none_or(|p| f(&p) != f(&s)) as u32;
            counts.pipelines += changed(|d| d.pipeline);
            counts.descriptor_sets += changed(|d| d.descriptor_set);
            counts.vertex_buffers += changed(|d| d.vertex_buffer);
            counts.index_buffers += changed(|d| d.index_buffer);
            previous = Some(s);
        }
        counts
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::{BTreeMap, BTreeSet};

    use crate::testing::Lcg;

    fn ids(pass: u32, pipeline: u32, material: u32, mesh: u32) -> KeyIds {
        KeyIds { pass, pipeline, material, mesh }
    }

    /// `n` opaque draws over 8 pipelines and 64 materials (material m uses pipeline m % 8, as a
    /// material names its shader) and 100 meshes, in random order.
    fn random_opaque(n: usize, seed: u64) -> (DrawList, Vec<KeyIds>) {
        let mut rng = Lcg(seed);
        let mut list = DrawList::new();
        let mut all = Vec::new();
        for draw in 0..n as u32 {
            let material = rng.below(64);
            let id = ids(1, material % 8, material, rng.below(100));
            let key = SortKey::opaque(id, 0.5 + rng.below(10_000) as f32 * 0.01);
            list.push(key.expect("ids fit"), draw);
            all.push(id);
        }
        (list, all)
    }

    #[test]
    fn key_fields_round_trip_in_both_layouts() {
        let id = ids(9, 2047, 65535, 1234);
        for key in [SortKey::opaque(id, 12.5), SortKey::translucent(id, 12.5)] {
            let key = key.expect("ids fit");
            assert_eq!((key.pass(), key.pipeline(), key.material(), key.mesh()), (9, 2047, 65535, 1234));
            assert_eq!(key.depth(), quantize_depth(12.5));
        }
    }

    #[test]
    fn ids_too_wide_for_their_field_are_errors_not_aliases() {
        let err = SortKey::opaque(ids(0, 2048, 0, 0), 1.0).expect_err("2048 needs 12 bits");
        assert_eq!(err, KeyOverflow { field: "pipeline", value: 2048, bits: 11 });
        assert!(err.to_string().contains("at most 2047"), "{err}");
        assert_eq!(SortKey::translucent(ids(0, 0, 70_000, 0), 1.0).map_err(|e| e.field), Err("material"));
        assert_eq!(SortKey::opaque(ids(16, 0, 0, 0), 1.0).map_err(|e| e.field), Err("pass"));
        assert_eq!(SortKey::opaque(ids(0, 0, 0, 1 << 16), 1.0).map_err(|e| e.field), Err("mesh"));
    }

    #[test]
    fn depth_quantisation_is_monotonic_with_relative_precision() {
        let mut previous = 0;
        let mut d = 1e-4f32;
        while d < 1e6 {
            let q = quantize_depth(d);
            assert!(q >= previous, "{d}");
            // 1% further always lands in a later bucket (the precision is 1/256).
            assert!(quantize_depth(d * 1.01) > q, "{d}");
            previous = q;
            d *= 1.07;
        }
        assert_eq!(quantize_depth(-3.0), 0);
        assert_eq!(quantize_depth(f32::NAN), 0);
        assert!(quantize_depth(f32::INFINITY) >= quantize_depth(f32::MAX));
    }

    #[test]
    fn sorted_pipeline_binds_equal_distinct_pipelines_and_material_binds_distinct_materials() {
        let (mut list, all) = random_opaque(10_000, 1);
        let unsorted = list.bind_counts();
        list.sort();
        let sorted = list.bind_counts();
        let pipelines: BTreeSet<u32> = all.iter().map(|i| i.pipeline).collect();
        let mut per_pipeline: BTreeMap<u32, BTreeSet<u32>> = BTreeMap::new();
        for i in &all {
            per_pipeline.entry(i.pipeline).or_default().insert(i.material);
        }
        let materials_in_groups: usize = per_pipeline.values().map(BTreeSet::len).sum();
        let meshes_in_groups: BTreeSet<(u32, u32)> = all.iter().map(|i| (i.material, i.mesh)).collect();
        assert_eq!(sorted.pipelines as usize, pipelines.len());
        assert_eq!(sorted.descriptor_sets as usize, materials_in_groups);
        assert!(sorted.vertex_buffers as usize <= meshes_in_groups.len());
        assert!(unsorted.pipelines > 8000 && unsorted.descriptor_sets > 9000, "{unsorted:?}");
    }

    #[test]
    fn a_set_shared_across_a_pipeline_change_is_not_rebound() {
        let s = |pipeline, descriptor_set| DrawState { pipeline, descriptor_set, vertex_buffer: 0, index_buffer: 0 };
        let counts = BindCounts::count([s(0, 5), s(0, 5), s(1, 5), s(1, 6), s(1, 5)]);
        assert_eq!(counts, BindCounts { pipelines: 2, descriptor_sets: 3, vertex_buffers: 1, index_buffers: 1 });
        assert_eq!(BindCounts::count([]), BindCounts::default());
    }

    #[test]
    fn opaque_draws_in_one_group_go_front_to_back() {
        let mut list = DrawList::new();
        for (draw, depth) in [30.0, 2.0, 500.0, 0.3, 7.0].into_iter().enumerate() {
            list.push(SortKey::opaque(ids(0, 3, 4, 5), depth).expect("ids fit"), draw as u32);
        }
        list.sort();
        let order: Vec<u32> = list.entries().iter().map(|e| e.draw).collect();
        assert_eq!(order, [3, 1, 4, 0, 2]);
    }

    #[test]
    fn translucent_draws_follow_opaque_ones_back_to_front() {
        let mut rng = Lcg(5);
        let mut list = DrawList::new();
        let mut depths = Vec::new();
        for draw in 0..2000u32 {
            let depth = 0.1 + rng.below(100_000) as f32 * 0.01;
            let id = ids(2, rng.below(8), rng.below(64), rng.below(50));
            let key = if draw % 3 == 0 { SortKey::translucent(id, depth) } else { SortKey::opaque(id, depth) };
            list.push(key.expect("ids fit"), draw);
            depths.push(depth);
        }
        list.sort();
        let first_translucent = list.entries().iter().position(|e| e.key.is_translucent()).expect("some");
        let (opaque, translucent) = list.entries().split_at(first_translucent);
        assert!(opaque.iter().all(|e| !e.key.is_translucent()));
        assert!(translucent.iter().all(|e| e.key.is_translucent()));
        assert_eq!(translucent.len(), 667);
        for pair in translucent.windows(2) {
            let (a, b) = (depths[pair[0].draw as usize], depths[pair[1].draw as usize]);
            // Equal quantised depths may come in either order; otherwise far before near.
            assert!(a >= b || pair[0].key.depth() == pair[1].key.depth(), "{a} before {b}");
        }
    }

    #[test]
    fn coherent_rebuild_matches_a_fresh_sort() {
        let (mut list, all) = random_opaque(3000, 9);
        list.sort();
        let mut rng = Lcg(3);
        // Next frame: a tenth culled, depths moved, and 200 draws more.
        let keys: Vec<Option<SortKey>> = (0..3200)
            .map(|d| {
                let id = all.get(d).copied().unwrap_or(ids(1, 7, 63, 99));
                (rng.below(10) != 0).then(|| SortKey::opaque(id, 1.0 + rng.below(5000) as f32 * 0.1).expect("fits"))
            })
            .collect();
        list.rebuild(&keys);
        let mut fresh = DrawList::new();
        for (draw, key) in keys.iter().enumerate() {
            if let Some(key) = key {
                fresh.push(*key, draw as u32);
            }
        }
        fresh.sort();
        assert_eq!(list.entries(), fresh.entries());
        assert_eq!(list.len(), keys.iter().flatten().count());
    }
}
