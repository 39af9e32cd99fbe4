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

use super::plan::{ShadowPlan, ShadowTarget};
use crate::assets::Aabb;
use crate::render::cull::Frustum;
use glam::Mat4;
use std::collections::HashMap;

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
    /// The view each layer or face holds (the matrix's bits: a view is the same only if equal).
    held: HashMap<ShadowTarget, [u32; 16]>,
    epoch: Option<u64>,
}

fn bits(m: &Mat4) -> [u32; 16] {
    m.to_cols_array().map(f32::to_bits)
}

impl ShadowCache {
    /// Forgets every map (shader reload, anything that changes what a render writes).
    pub fn invalidate(&mut self) {
        self.held.clear();
    }

    /// Which of `plan`'s renders must be recorded this frame (`true` at the render's index), and
    /// notes that they will be. `lost_2d`/`lost_cubes`: that array's contents are undefined.
    pub fn select(&mut self, plan: &ShadowPlan, casters: &CasterState, lost_2d: bool, lost_cubes: bool) -> Vec<bool> {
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
        plan.renders
            .iter()
            .map(|render| {
                let view_proj = plan.views[render.view as usize].view_proj;
                let key = bits(&view_proj);
                let same_view = self.held.get(&render.target) == Some(&key);
                let touched = || {
                    let frustum = Frustum::from_view_projection(&view_proj);
                    casters.moved.iter().any(|b| frustum.intersects(b))
                };
                let render_it = self.disabled || !same_view || touched();
                self.held.insert(render.target, key);
                render_it
            })
            .collect()
    }

    /// How many of `selected` render and how many keep their map.
    pub fn outcome(selected: &[bool]) -> CacheOutcome {
        let rendered = selected.iter().filter(|&&r| r).count() as u32;
        CacheOutcome { rendered, kept: selected.len() as u32 - rendered }
    }
}
