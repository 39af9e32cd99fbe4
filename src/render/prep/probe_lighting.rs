//! What the lighting pass chose for one pixel, mirrored on the CPU for the probe: the lights its
//! tile lists (`lighting.frag` reads the same `LightTiles` words) and, for each shadowed
//! directional light, the cascade its view depth falls in and how far it blends into the next
//! (`directional_visibility` in glsl/common/shadow.glsl, line for line). The frame's lights and
//! shadow views are the renderer's latest, so a moving camera's probe (read a frame late) may
//! pair one frame's sample with the next frame's choice.

use crate::render::gpu_types::{GpuLight, ShadowView, LIGHT_DIRECTIONAL};
use crate::render::light_tiles::{LightTiles, TILE_SIZE};

/// The cascade a directional light samples at one pixel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CascadeChoice {
    /// The light's index in the frame's light list.
    pub light: u32,
    /// Its cascade (0 nearest), or `None` beyond the last one (unshadowed there).
    pub cascade: Option<u32>,
    /// 0..1: how much of the next cascade is mixed in (the last tenth of each range).
    pub blend_next: f32,
}

/// The lighting pass's choices at one pixel.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ProbeLighting {
    /// The pixel's light tile (column, row).
    pub tile: (u32, u32),
    /// The lights that tile lists, in the order they are summed.
    pub tile_lights: Vec<u32>,
    /// One entry per shadowed directional light.
    pub cascades: Vec<CascadeChoice>,
}

/// The choices at `pixel` (top-left origin) for a surface at `view_depth` (view-space -z, the
/// lighting pass's `view_distance`); `None` while no frame has been binned.
pub fn probe_lighting(
    tiles: &LightTiles,
    lights: &[GpuLight],
    views: &[ShadowView],
    pixel: (u32, u32),
    view_depth: f32,
) -> Option<ProbeLighting> {
    if tiles.tiles_x == 0 || tiles.tiles_y == 0 {
        return None;
    }
    let tile = ((pixel.0 / TILE_SIZE).min(tiles.tiles_x - 1), (pixel.1 / TILE_SIZE).min(tiles.tiles_y - 1));
    let cascades = lights
        .iter()
        .enumerate()
        .filter(|(_, l)| l.direction_kind.w == LIGHT_DIRECTIONAL && l.cone.z >= 0.0 && l.cone.w > 0.0)
        .map(|(i, l)| {
            let (cascade, blend_next) = cascade_at(l, views, view_depth).map_or((None, 0.0), |(c, t)| (Some(c), t));
            CascadeChoice { light: i as u32, cascade, blend_next }
        })
        .collect();
    Some(ProbeLighting { tile, tile_lights: tiles.lights_of(tile.0, tile.1).to_vec(), cascades })
}

/// The cascade of directional `light` holding `view_depth`, and the blend into the next; `None`
/// beyond the last (as the shader returns 1: unshadowed).
pub fn cascade_at(light: &GpuLight, views: &[ShadowView], view_depth: f32) -> Option<(u32, f32)> {
    let (first, count) = (light.cone.z as usize, light.cone.w as usize);
    let split = |c: usize| views.get(first + c).map_or(f32::INFINITY, |v| v.params.y);
    for c in 0..count {
        let far = split(c);
        if view_depth > far && c + 1 < count {
            continue;
        }
        if view_depth > far {
            return None;
        }
        let start = if c == 0 { 0.0 } else { split(c - 1) };
        let band = (far - start) * 0.1;
        let t = ((view_depth - (far - band)) / band.max(1e-4)).clamp(0.0, 1.0);
        return Some((c as u32, if c + 1 < count { t } else { 0.0 }));
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{Mat4, Vec4};

    fn sun_with(splits: &[f32]) -> (GpuLight, Vec<ShadowView>) {
        let mut sun: GpuLight = bytemuck::Zeroable::zeroed();
        sun.direction_kind = Vec4::new(0.0, -1.0, 0.0, LIGHT_DIRECTIONAL);
        sun.cone = Vec4::new(1.0, 1.0, 0.0, splits.len() as f32);
        let views = splits
            .iter()
            .map(|&far| ShadowView { view_proj: Mat4::IDENTITY, params: Vec4::new(0.0, far, 0.0, 0.0) })
            .collect();
        (sun, views)
    }

    #[test]
    fn the_cascade_is_the_first_whose_far_split_holds_the_depth_blending_over_its_last_tenth() {
        let (sun, views) = sun_with(&[10.0, 30.0, 60.0, 100.0]);
        assert_eq!(cascade_at(&sun, &views, 5.0), Some((0, 0.0)));
        assert_eq!(cascade_at(&sun, &views, 20.0), Some((1, 0.0)));
        // Cascade 1 spans 10..30: its last tenth is 28..30, half way at 29.
        let (c, t) = cascade_at(&sun, &views, 29.0).unwrap();
        assert_eq!(c, 1);
        assert!((t - 0.5).abs() < 1e-4, "{t}");
        assert_eq!(cascade_at(&sun, &views, 99.5), Some((3, 0.0)), "the last cascade blends into none");
        assert_eq!(cascade_at(&sun, &views, 150.0), None, "beyond the shadow distance");
    }
}
