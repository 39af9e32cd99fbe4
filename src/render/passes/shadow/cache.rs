//! Cached shadow maps: a shadow view is re-rendered only when what it would draw changed. Each
//! layer and cube face remembers the view it was last rendered from; a frame re-renders it when
//! that view differs (the light or, for a cascade, the camera moved), when a caster that moved
//! this frame touches its frustum (at its old or its new place), or when the maps lost their
//! contents (new maps, a failed frame). Otherwise the map still holds exactly what rendering it
//! again would write, so the picture is the same as re-rendering every frame, bit for bit.
//!
//! Moving casters come from the object store's last sync (`ObjectStore::moved`); a change it
//! cannot narrow down to objects (a new object list, re-bucketed materials) moves its epoch and
//! every map is re-rendered.
//!
//! One exception to bit for bit: a cascade whose view drifted by less than half a texel since
//! its map was rendered (a sun that sinks a little each frame, as the demo's script does) keeps
//! its map, and the frame samples it with the view it was rendered with (the cache writes that
//! view back into the plan), so map and lookup agree exactly and the shadow lags the light by
//! under half a texel. The cascade re-renders once the drift reaches half a texel. Cascades
//! only: their views move in whole texels as the camera moves, so a camera move always
//! re-renders, and a spot or point light's map is re-rendered on any change.
//!
//! A refresh budget (`--shadow-budget N`, the viewer's default on a CPU device) goes further,
//! as engines do for their far cascades: at most N cascades a frame are re-rendered because
//! their light turned or a caster in them moved, the longest-waiting first; the others keep their
//! map and are sampled with its view, as above, so map and lookup still agree and the shadow
//! lags by a few frames. A kept map must still cover its slice of the view (the part of the
//! view the lighting pass looks up in it, with a margin for the filter kernel; a camera move
//! uncovers it at last) and have waited at most [`MAX_AGE`] frames; otherwise it is re-rendered
//! whatever the budget. While the light stays still, a kept map under a moving camera is no
//! approximation at all: it holds the same static casters at the same resolution, on a grid
//! a whole number of texels away. Without a budget (`render`, `profile`,
//! GPUs) every due cascade is re-rendered and the picture is as described above.

use super::plan::{ShadowPlan, ShadowRender, ShadowTarget};
use crate::assets::Aabb;
use crate::render::cull::Frustum;
use glam::{Mat4, Vec3};
use std::collections::HashMap;

/// How far a cascade's view may drift from the one its map was rendered with, in texels (across
/// the map, and along the light in texel widths of depth), before the map is rendered again.
pub const MAX_DRIFT_TEXELS: f32 = 0.5;

/// The most frames a cascade's map is kept past its refresh under a budget.
pub const MAX_AGE: u32 = 4;

/// What one frame's shadow views do.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CacheOutcome {
    /// Views rendered this frame, and views whose map was kept from an earlier frame.
    pub rendered: u32,
    pub kept: u32,
    /// Of `kept`: cascades that were due (turned past half a texel, or a caster moved in them)
    /// and waited for the refresh budget.
    pub deferred: u32,
}

/// The caster state a frame's maps were rendered against.
pub struct CasterState<'a> {
    /// World boxes (old and new) of the casters that moved since the last frame.
    pub moved: &'a [Aabb],
    /// Moves when the object store changed in a way it does not list object by object.
    pub epoch: u64,
}

#[derive(Default)]
pub struct ShadowCache {
    /// Off: every view is rendered every frame (`--shadow-cache off`, for comparison).
    pub disabled: bool,
    /// At most this many due cascades re-rendered a frame (`None`: all of them).
    pub budget: Option<u32>,
    /// What each layer or face holds.
    held: HashMap<ShadowTarget, Held>,
    epoch: Option<u64>,
    /// Due cascades the last `select` kept for the budget.
    deferred: u32,
}

/// A map's view (the one it was rendered with) and how many frames it has been kept while due.
#[derive(Clone, Copy, Debug)]
struct Held {
    view_proj: Mat4,
    waited: u32,
}

/// What the cache decides for one render before the budget is applied.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Verdict {
    /// The map holds what a render would write (or within half a texel): keep it.
    Keep(Mat4),
    /// A cascade whose refresh may wait for the budget: its map still covers the slice.
    Due {
        held: Mat4,
        waited: u32,
    },
    Render,
}

/// Texels a kept cascade must hold beyond its slice of the view: the shadow filter's reach.
pub const COVER_MARGIN_TEXELS: f32 = 8.0;

/// Whether every corner of `slice` lies inside the box of the held cascade view, across the
/// light, at least [`COVER_MARGIN_TEXELS`] from its sides (`size`: the map's texels per side).
/// Not along the light: a cascade's depth range spans the scene's casters, not the slice (whose
/// corners may lie in empty sky), and is widened to a grid an eighth of the cascade wide, so a
/// light turned for a few frames still spans them.
fn covers(held: &Held, slice: &[Vec3; 8], size: u32) -> bool {
    let limit = 1.0 - 2.0 * COVER_MARGIN_TEXELS / size.max(1) as f32;
    slice.iter().all(|&corner| {
        let c = held.view_proj.project_point3(corner);
        c.x.abs() <= limit && c.y.abs() <= limit
    })
}

/// The most a world point inside `now`'s box moves between `now`'s and `held`'s view, in texels
/// of a `size` map: across the map, and along the light in texel widths (`texel_world` over the
/// view's `depth_range`, both in world units).
pub fn drift_texels(held: &Mat4, now: &Mat4, size: f32, texel_world: f32, depth_range: f32) -> f32 {
    let back = now.inverse();
    let depth_texels = depth_range / texel_world.max(f32::MIN_POSITIVE);
    let mut worst = 0.0f32;
    for corner in 0..8 {
        let ndc = Vec3::new(
            if corner & 1 == 0 { -1.0 } else { 1.0 },
            if corner & 2 == 0 { -1.0 } else { 1.0 },
            if corner & 4 == 0 { 0.0 } else { 1.0 },
        );
        let seen = held.project_point3(back.project_point3(ndc));
        let across = (seen.x - ndc.x).abs().max((seen.y - ndc.y).abs()) * size * 0.5;
        let along = (seen.z - ndc.z).abs() * depth_texels;
        worst = worst.max(across).max(along);
    }
    if worst.is_finite() {
        worst
    } else {
        f32::INFINITY
    }
}

impl ShadowCache {
    /// Forgets every map (shader reload, anything that changes what a render writes).
    pub fn invalidate(&mut self) {
        self.held.clear();
    }

    /// Which of `plan`'s renders must be recorded this frame (`true` at the render's index), and
    /// notes that they will be; a cascade kept across a drift below [`MAX_DRIFT_TEXELS`] gets
    /// its map's view written back into `plan`. `lost_2d`/`lost_cubes`: that array's contents
    /// are undefined. `size`: the maps' texels per side.
    pub fn select(
        &mut self,
        plan: &mut ShadowPlan,
        casters: &CasterState,
        (lost_2d, lost_cubes): (bool, bool),
        size: u32,
    ) -> Vec<bool> {
        if self.disabled || self.epoch != Some(casters.epoch) {
            self.held.clear();
            self.epoch = Some(casters.epoch);
        }
        if lost_2d {
            self.held.retain(|t, _| !matches!(t, ShadowTarget::Layer(_)));
        }
        if lost_cubes {
            self.held.retain(|t, _| !matches!(t, ShadowTarget::CubeFace { .. }));
        }
        let verdicts: Vec<Verdict> = plan.renders.iter().map(|r| self.verdict(plan, r, casters, size)).collect();
        // The budget: forced cascade renders count against it, then the longest-waiting due ones.
        let forced =
            plan.renders.iter().zip(&verdicts).filter(|(r, v)| is_cascade(r) && **v == Verdict::Render).count();
        let left = self.budget.map_or(usize::MAX, |b| (b as usize).saturating_sub(forced));
        let mut due: Vec<(usize, u32)> = (verdicts.iter().enumerate())
            .filter_map(|(i, v)| match v {
                Verdict::Due { waited, .. } => Some((i, *waited)),
                _ => None,
            })
            .collect();
        // Stable: among equals, the nearer cascade first.
        due.sort_by_key(|&(_, waited)| std::cmp::Reverse(waited));
        let mut refreshed = vec![false; verdicts.len()];
        for &(i, _) in due.iter().take(left) {
            refreshed[i] = true;
        }
        let mut selected = Vec::with_capacity(plan.renders.len());
        self.deferred = 0;
        for (i, (render, verdict)) in plan.renders.iter().zip(verdicts).enumerate() {
            let view = &mut plan.views[render.view as usize];
            match verdict {
                Verdict::Keep(held) => {
                    view.view_proj = held;
                    selected.push(false);
                }
                Verdict::Due { held, waited } if !refreshed[i] => {
                    view.view_proj = held;
                    if let Some(h) = self.held.get_mut(&render.target) {
                        h.waited = waited + 1;
                    }
                    self.deferred += 1;
                    selected.push(false);
                }
                _ => {
                    self.held.insert(render.target, Held { view_proj: view.view_proj, waited: 0 });
                    selected.push(true);
                }
            }
        }
        selected
    }

    /// Whether `render`'s map can be kept as it is, may wait for the budget, or must be drawn.
    fn verdict(&self, plan: &ShadowPlan, render: &ShadowRender, casters: &CasterState, size: u32) -> Verdict {
        let view = &plan.views[render.view as usize];
        let Some(held) = self.held.get(&render.target).filter(|_| !self.disabled) else { return Verdict::Render };
        let touched = |view_proj: &Mat4| {
            let frustum = Frustum::from_view_projection(view_proj);
            casters.moved.iter().any(|b| frustum.intersects(b))
        };
        let same = held.view_proj == view.view_proj;
        let close = same || {
            is_cascade(render) && {
                let (texel_world, depth_range) = (view.params.x, view.params.w);
                drift_texels(&held.view_proj, &view.view_proj, size as f32, texel_world, depth_range) < MAX_DRIFT_TEXELS
            }
        };
        if close && !touched(&held.view_proj) {
            return Verdict::Keep(held.view_proj);
        }
        let may_wait = self.budget.is_some()
            && held.waited < MAX_AGE
            && render.slice.as_ref().is_some_and(|slice| is_cascade(render) && covers(held, slice, size));
        if may_wait {
            Verdict::Due { held: held.view_proj, waited: held.waited }
        } else {
            Verdict::Render
        }
    }

    /// How many of `selected` render and how many keep their map (and of those, how many
    /// waited for the budget in the last `select`).
    pub fn outcome(&self, selected: &[bool]) -> CacheOutcome {
        let rendered = selected.iter().filter(|&&r| r).count() as u32;
        CacheOutcome { rendered, kept: selected.len() as u32 - rendered, deferred: self.deferred }
    }
}

fn is_cascade(render: &ShadowRender) -> bool {
    render.part.as_deref().is_some_and(|p| p.starts_with("cascade"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cascade() -> Mat4 {
        let light = Mat4::look_at_rh(Vec3::ZERO, Vec3::new(-0.8, -0.25, 0.55).normalize(), Vec3::Y);
        Mat4::orthographic_rh(-8.0, 8.0, -8.0, 8.0, 60.0, -40.0) * light
    }

    #[test]
    fn drift_is_nothing_for_the_same_view_and_a_texel_for_a_texel_of_scroll() {
        let size = 1024.0;
        let (texel, range) = (16.0 / size, 100.0);
        let view = cascade();
        // Through the inverse and back: float rounding only.
        assert!(drift_texels(&view, &view, size, texel, range) < 1e-3);
        // Scrolled one texel across the map (2 / size in NDC).
        let scrolled = Mat4::from_translation(Vec3::new(2.0 / size, 0.0, 0.0)) * view;
        let d = drift_texels(&view, &scrolled, size, texel, range);
        assert!((d - 1.0).abs() < 1e-3, "{d}");
    }

    #[test]
    fn a_light_turned_by_a_hundredth_of_a_degree_drifts_under_half_a_texel_and_by_a_degree_well_over() {
        let size = 2048.0;
        let (texel, range) = (16.0 / size, 100.0);
        let view = cascade();
        let turned = |degrees: f32| view * Mat4::from_rotation_y(degrees.to_radians());
        // A 16-unit cascade 100 units deep, its corners up to ~60 units from the centre of the
        // turn: 0.001 degree (1.7e-5 rad) moves them by ~0.001 units, an eighth of its 0.0078
        // texel; a degree by ~1 unit, over a hundred texels.
        let small = drift_texels(&view, &turned(0.001), size, texel, range);
        assert!(small < MAX_DRIFT_TEXELS, "{small}");
        let large = drift_texels(&view, &turned(1.0), size, texel, range);
        assert!(large > 10.0, "{large}");
    }
}
