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

use super::plan::{ShadowPlan, ShadowRender, ShadowTarget};
use crate::assets::Aabb;
use crate::render::cull::Frustum;
use glam::{Mat4, Vec3};
use std::collections::HashMap;

/// How far a cascade's view may drift from the one its map was rendered with, in texels (across
/// the map, and along the light in texel widths of depth), before the map is rendered again.
pub const MAX_DRIFT_TEXELS: f32 = 0.5;

/// What one frame's shadow views do.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CacheOutcome {
    /// Views rendered this frame, and views whose map was kept from an earlier frame.
    pub rendered: u32,
    pub kept: u32,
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
    /// The view each layer or face holds: the one it was rendered with.
    held: HashMap<ShadowTarget, Mat4>,
    epoch: Option<u64>,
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
        let mut selected = Vec::with_capacity(plan.renders.len());
        for render in &plan.renders {
            let view = &mut plan.views[render.view as usize];
            let kept_view = match self.held.get(&render.target) {
                _ if self.disabled => None,
                Some(held) if *held == view.view_proj => Some(*held),
                Some(held) if is_cascade(render) => {
                    let (texel_world, depth_range) = (view.params.x, view.params.w);
                    let drift = drift_texels(held, &view.view_proj, size as f32, texel_world, depth_range);
                    (drift < MAX_DRIFT_TEXELS).then_some(*held)
                }
                _ => None,
            };
            let touched = |view_proj: &Mat4| {
                let frustum = Frustum::from_view_projection(view_proj);
                casters.moved.iter().any(|b| frustum.intersects(b))
            };
            match kept_view {
                Some(held) if !touched(&held) => {
                    view.view_proj = held;
                    selected.push(false);
                }
                _ => {
                    self.held.insert(render.target, view.view_proj);
                    selected.push(true);
                }
            }
        }
        selected
    }

    /// How many of `selected` render and how many keep their map.
    pub fn outcome(selected: &[bool]) -> CacheOutcome {
        let rendered = selected.iter().filter(|&&r| r).count() as u32;
        CacheOutcome { rendered, kept: selected.len() as u32 - rendered }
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
