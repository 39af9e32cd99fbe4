//! The sub-pixel jitter of temporal anti-aliasing, and what the next frame needs of this one.
//! Each frame's projection is offset by a point of the Halton (2, 3) sequence (Karis 2014: well
//! spread over any run of frames, so a still image converges to a supersampled one); sixteen
//! phases repeat: a still view averages 16 samples a pixel, as a 4x4 supersampled render does.

use glam::{Mat4, Vec2, Vec3};

/// Frames before the jitter repeats.
pub const JITTER_PHASES: u32 = 16;

/// The radical inverse of `index` in `base`: 1/2, 1/4, 3/4, ... for base 2.
pub fn halton(mut index: u32, base: u32) -> f32 {
    let (mut result, mut fraction) = (0.0, 1.0);
    while index > 0 {
        fraction /= base as f32;
        result += fraction * (index % base) as f32;
        index /= base;
    }
    result
}

/// Frame `frame`'s jitter in pixels, each axis in [-0.5, 0.5): Halton (2, 3) from index 1 (index
/// 0 is the origin of both, which would put two samples at one point per cycle).
pub fn jitter_pixels(frame: u64) -> Vec2 {
    let i = (frame % u64::from(JITTER_PHASES)) as u32 + 1;
    Vec2::new(halton(i, 2) - 0.5, halton(i, 3) - 0.5)
}

/// `jitter` (pixels of a `size` image) as an offset in NDC, and the matrix that applies it to
/// clip space (`clip.xy += offset * clip.w`): NDC spans 2 per image, +y up.
pub fn jitter_ndc(jitter: Vec2, size: Vec2) -> (Vec2, Mat4) {
    let ndc = Vec2::new(2.0 * jitter.x / size.x, -2.0 * jitter.y / size.y);
    (ndc, Mat4::from_translation(Vec3::new(ndc.x, ndc.y, 0.0)))
}

/// What the next frame's motion vectors and jitter start from.
#[derive(Clone, Debug, Default)]
pub struct TemporalState {
    /// Frames since the jitter started.
    pub frame: u64,
    /// The last frame's unjittered view-projection (`None`: no frame before, or a cut).
    pub previous_view_proj: Option<Mat4>,
    /// The last frame's lights as uploaded: a light that changed changes the shading under it.
    previous_lights: Vec<u8>,
}

impl TemporalState {
    /// A cut: the next frame has no frame before it to move from.
    pub fn reset(&mut self) {
        self.previous_view_proj = None;
    }

    /// Whether a frame lit by `lights` (as uploaded) is lit as the frame before was.
    pub fn lights_unchanged(&self, lights: &[u8]) -> bool {
        self.previous_view_proj.is_some() && self.previous_lights == lights
    }

    /// This frame, drawn with `view_proj` (unjittered) and `lights`, is the next one's frame
    /// before.
    pub fn advance(&mut self, view_proj: Mat4, lights: &[u8]) {
        self.previous_view_proj = Some(view_proj);
        self.previous_lights.clear();
        self.previous_lights.extend_from_slice(lights);
        self.frame += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn halton_is_the_radical_inverse() {
        let base2: Vec<f32> = (1..8).map(|i| halton(i, 2)).collect();
        assert_eq!(base2, vec![0.5, 0.25, 0.75, 0.125, 0.625, 0.375, 0.875]);
        let base3: Vec<f32> = (1..6).map(|i| halton(i, 3)).collect();
        let expected = [1.0 / 3.0, 2.0 / 3.0, 1.0 / 9.0, 4.0 / 9.0, 7.0 / 9.0];
        for (got, want) in base3.iter().zip(expected) {
            assert!((got - want).abs() < 1e-6, "{base3:?}");
        }
    }

    #[test]
    fn the_jitter_cycle_is_sixteen_distinct_points_inside_the_pixel_whose_mean_is_near_its_centre() {
        let points: Vec<Vec2> = (0..u64::from(JITTER_PHASES)).map(jitter_pixels).collect();
        for (i, p) in points.iter().enumerate() {
            assert!(p.x >= -0.5 && p.x < 0.5 && p.y >= -0.5 && p.y < 0.5, "{p}");
            for q in &points[i + 1..] {
                assert!(p.distance(*q) > 0.05, "{p} and {q} nearly coincide");
            }
        }
        let mean = points.iter().sum::<Vec2>() / points.len() as f32;
        // Eight Halton points: within a sixteenth of a pixel of the centre on each axis.
        assert!(mean.abs().max_element() < 1.0 / 16.0, "mean {mean}");
        assert_eq!(jitter_pixels(3), jitter_pixels(3 + u64::from(JITTER_PHASES)), "the cycle repeats");
    }

    #[test]
    fn the_jitter_matrix_moves_a_projected_point_by_the_jitter_in_pixels() {
        let size = Vec2::new(320.0, 180.0);
        let projection = Mat4::perspective_rh(1.0, size.x / size.y, 0.1, 100.0);
        let jitter = Vec2::new(0.25, -0.375);
        let (_, offset) = jitter_ndc(jitter, size);
        let point = glam::Vec4::new(0.3, -0.2, -5.0, 1.0);
        let pixel = |clip: glam::Vec4| {
            // NDC to pixels with row 0 at the top (+y up in NDC).
            Vec2::new((clip.x / clip.w * 0.5 + 0.5) * size.x, (0.5 - clip.y / clip.w * 0.5) * size.y)
        };
        let moved = pixel(offset * projection * point) - pixel(projection * point);
        assert!((moved - jitter).abs().max_element() < 1e-3, "moved {moved}, jitter {jitter}");
    }
}
