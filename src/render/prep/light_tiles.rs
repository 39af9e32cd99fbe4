//! Screen-space light tiles: which lights can reach each 16 x 16 pixel tile, binned on the CPU
//! once per frame, so the lighting pass loops over a tile's lights instead of every light.
//!
//! A point or spot light reaches nothing beyond its range (the falloff window is exactly zero
//! there, `lights.glsl`), so a light is binned into the tiles its range sphere covers on screen:
//! the screen rectangle of the sphere's bounding box, conservative, and the whole screen when the
//! box crosses the camera plane. Skipped lights would have added exactly zero, and each tile keeps
//! lights in their original order, so the image is the same as looping over every light.
//!
//! The buffer is one `u32` array: `[offset, count]` per tile (row-major), then the light indices
//! every tile's offset points into.

use crate::render::gpu_types::{GpuLight, LIGHT_DIRECTIONAL};
use ash::vk;
use glam::{Mat4, Vec3};

/// Tile side in pixels (`LIGHT_TILE_SIZE`, shared with the shaders).
pub const TILE_SIZE: u32 = crate::shaders::constants::LIGHT_TILE_SIZE;

/// The tiles of one frame.
#[derive(Debug, Default)]
pub struct LightTiles {
    pub tiles_x: u32,
    pub tiles_y: u32,
    /// `[offset, count]` per tile, then the indices (see the module doc).
    pub words: Vec<u32>,
    /// Scratch: the tile rectangle of each light, reused every frame.
    rects: Vec<Option<[u32; 4]>>,
}

impl LightTiles {
    /// Bins `lights` for a camera with `view_proj` on a screen of `extent`. With `cull` false,
    /// every tile lists every light (the reference the tests compare against).
    pub fn bin(&mut self, lights: &[GpuLight], view_proj: &Mat4, extent: vk::Extent2D, cull: bool) {
        let (tiles_x, tiles_y) = (extent.width.div_ceil(TILE_SIZE).max(1), extent.height.div_ceil(TILE_SIZE).max(1));
        let full = [0, 0, tiles_x - 1, tiles_y - 1];
        self.rects.clear();
        self.rects
            .extend(lights.iter().map(|l| if cull { light_rect(l, view_proj, extent, full) } else { Some(full) }));
        let tile_count = (tiles_x * tiles_y) as usize;
        self.words.clear();
        self.words.resize(tile_count * 2, 0);
        // Counts first, then offsets by a prefix sum, then the indices in light order.
        for rect in self.rects.iter().flatten() {
            for y in rect[1]..=rect[3] {
                for x in rect[0]..=rect[2] {
                    self.words[((y * tiles_x + x) * 2 + 1) as usize] += 1;
                }
            }
        }
        let mut offset = (tile_count * 2) as u32;
        for t in 0..tile_count {
            self.words[t * 2] = offset;
            offset += self.words[t * 2 + 1];
            self.words[t * 2 + 1] = 0;
        }
        self.words.resize(offset as usize, 0);
        for (i, rect) in self.rects.iter().enumerate() {
            let Some(rect) = rect else { continue };
            for y in rect[1]..=rect[3] {
                for x in rect[0]..=rect[2] {
                    let t = ((y * tiles_x + x) * 2) as usize;
                    let at = (self.words[t] + self.words[t + 1]) as usize;
                    self.words[at] = i as u32;
                    self.words[t + 1] += 1;
                }
            }
        }
        (self.tiles_x, self.tiles_y) = (tiles_x, tiles_y);
    }

    /// The lights listed for tile (x, y).
    pub fn lights_of(&self, x: u32, y: u32) -> &[u32] {
        let t = ((y * self.tiles_x + x) * 2) as usize;
        let (offset, count) = (self.words[t] as usize, self.words[t + 1] as usize);
        &self.words[offset..offset + count]
    }

    /// Light indices over all tiles (what the lighting pass loops over, summed).
    pub fn total_entries(&self) -> usize {
        self.words.len() - (self.tiles_x * self.tiles_y * 2) as usize
    }
}

/// The inclusive tile rectangle `light` can reach; `None` when it is wholly off screen.
fn light_rect(light: &GpuLight, view_proj: &Mat4, extent: vk::Extent2D, full: [u32; 4]) -> Option<[u32; 4]> {
    if light.direction_kind.w == LIGHT_DIRECTIONAL {
        return Some(full);
    }
    let (center, range) = (light.position_range.truncate(), light.position_range.w);
    if !(range > 0.0 && range.is_finite() && center.is_finite()) {
        return (range > 0.0 && center.is_finite()).then_some(full); // an unbounded light reaches everything
    }
    let (mut min, mut max) = (glam::Vec2::splat(f32::INFINITY), glam::Vec2::splat(f32::NEG_INFINITY));
    let mut in_front = 0;
    for corner in 0..8 {
        let sign = |bit: u32| if corner & bit == 0 { -1.0 } else { 1.0 };
        let p = center + Vec3::new(sign(1), sign(2), sign(4)) * range;
        let clip = *view_proj * p.extend(1.0);
        if clip.w <= 1e-6 {
            continue;
        }
        in_front += 1;
        let ndc = clip.truncate().truncate() / clip.w;
        min = min.min(ndc);
        max = max.max(ndc);
    }
    match in_front {
        0 => return None, // the whole box is behind the camera
        8 => {}
        _ => return Some(full), // the box crosses the camera plane: be conservative
    }
    if max.x < -1.0 || min.x > 1.0 || max.y < -1.0 || min.y > 1.0 {
        return None;
    }
    // NDC +Y is up and pixel rows count down from the top (the negative-height viewport).
    // At least one pixel, so the clamps' upper bounds are never below their lower ones.
    let (w, h) = (extent.width.max(1) as f32, extent.height.max(1) as f32);
    let px = |ndc_x: f32| ((ndc_x * 0.5 + 0.5) * w).clamp(0.0, w - 1.0);
    let py = |ndc_y: f32| ((0.5 - ndc_y * 0.5) * h).clamp(0.0, h - 1.0);
    let tile = |v: f32| (v as u32) / TILE_SIZE;
    Some([tile(px(min.x)), tile(py(max.y)), tile(px(max.x)), tile(py(min.y))])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::gpu_types::LIGHT_POINT;
    use glam::Vec4;

    fn point(at: Vec3, range: f32) -> GpuLight {
        GpuLight {
            position_range: at.extend(range),
            direction_kind: Vec4::new(0.0, 0.0, 0.0, LIGHT_POINT),
            ..bytemuck::Zeroable::zeroed()
        }
    }

    fn camera() -> Mat4 {
        // At the origin looking down -Z, 90 degrees, reverse-Z like the renderer.
        Mat4::perspective_infinite_reverse_rh(std::f32::consts::FRAC_PI_2, 2.0, 0.1)
    }

    const EXTENT: vk::Extent2D = vk::Extent2D { width: 128, height: 64 };

    #[test]
    fn a_light_is_binned_where_its_range_reaches_and_nowhere_else() {
        let lights = [
            point(Vec3::new(-8.0, 0.0, -10.0), 1.0),  // left of centre, small
            point(Vec3::new(0.0, 0.0, 10.0), 1.0),    // behind the camera
            point(Vec3::new(0.0, 0.0, 0.5), 2.0),     // around the camera
            point(Vec3::new(500.0, 0.0, -10.0), 1.0), // far off to the right
        ];
        let mut tiles = LightTiles::default();
        tiles.bin(&lights, &camera(), EXTENT, true);
        assert_eq!((tiles.tiles_x, tiles.tiles_y), (8, 4));
        let with = |light: u32| {
            (0..4)
                .flat_map(|y| (0..8).map(move |x| (x, y)))
                .filter(|&(x, y)| tiles.lights_of(x, y).contains(&light))
                .collect::<Vec<_>>()
        };
        let left = with(0);
        assert!(!left.is_empty() && left.iter().all(|&(x, _)| x < 4), "left of centre: {left:?}");
        assert!(left.len() < 8, "a small light covers a few tiles: {left:?}");
        assert!(with(1).is_empty(), "behind the camera");
        assert_eq!(with(2).len(), 32, "a light around the camera reaches every tile");
        assert!(with(3).is_empty(), "off screen");
        // Every tile lists its lights in light order, so sums run in the same order as before.
        for y in 0..4 {
            for x in 0..8 {
                assert!(tiles.lights_of(x, y).windows(2).all(|w| w[0] < w[1]));
            }
        }
    }

    #[test]
    fn without_culling_every_tile_lists_every_light_and_directional_lights_are_everywhere() {
        let mut sun: GpuLight = bytemuck::Zeroable::zeroed();
        sun.direction_kind = Vec4::new(0.0, -1.0, 0.0, LIGHT_DIRECTIONAL);
        let lights = [sun, point(Vec3::new(0.0, 0.0, 10.0), 1.0)];
        let mut tiles = LightTiles::default();
        tiles.bin(&lights, &camera(), EXTENT, true);
        assert_eq!(tiles.total_entries(), 32, "the sun in all 32 tiles, the light behind in none");
        tiles.bin(&lights, &camera(), EXTENT, false);
        assert_eq!(tiles.lights_of(7, 3), &[0, 1]);
        assert_eq!(tiles.total_entries(), 64);
    }
}
