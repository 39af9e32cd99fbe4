//! Measuring pixels in linear light: patch means, luminance, bounding boxes of what was drawn.

use crate::render::Pixels;
use glam::Vec4;

/// A read-back target as linear RGBA floats, row-major from the top-left.
#[derive(Clone, Debug)]
pub struct LinearImage {
    pub width: u32,
    pub height: u32,
    pub texels: Vec<Vec4>,
}

impl From<&Pixels> for LinearImage {
    fn from(p: &Pixels) -> Self {
        LinearImage { width: p.width, height: p.height, texels: p.to_linear().into_iter().map(Vec4::from).collect() }
    }
}

/// Rec. 709 luminance of a linear colour.
pub fn luminance(c: Vec4) -> f32 {
    0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z
}

impl LinearImage {
    pub fn at(&self, x: u32, y: u32) -> Vec4 {
        self.texels[(y * self.width + x) as usize]
    }

    /// The mean of the `w` x `h` patch whose top-left is (`x`, `y`), clipped to the image.
    pub fn patch_mean(&self, x: u32, y: u32, w: u32, h: u32) -> Vec4 {
        let (x1, y1) = ((x + w).min(self.width), (y + h).min(self.height));
        let mut sum = Vec4::ZERO;
        let mut n = 0.0;
        for yy in y.min(y1)..y1 {
            for xx in x.min(x1)..x1 {
                sum += self.at(xx, yy);
                n += 1.0;
            }
        }
        if n == 0.0 {
            Vec4::ZERO
        } else {
            sum / n
        }
    }

    /// The mean of the `size` x `size` patch centred on (`cx`, `cy`).
    pub fn patch_mean_around(&self, cx: u32, cy: u32, size: u32) -> Vec4 {
        self.patch_mean(cx.saturating_sub(size / 2), cy.saturating_sub(size / 2), size, size)
    }

    /// The smallest rectangle `(x0, y0, x1, y1)` (inclusive) holding every pixel for which
    /// `drawn` is true; `None` if there is none.
    pub fn bounds_where(&self, drawn: impl Fn(Vec4) -> bool) -> Option<(u32, u32, u32, u32)> {
        let mut b: Option<(u32, u32, u32, u32)> = None;
        for y in 0..self.height {
            for x in 0..self.width {
                if drawn(self.at(x, y)) {
                    b = Some(match b {
                        None => (x, y, x, y),
                        Some((x0, y0, x1, y1)) => (x0.min(x), y0.min(y), x1.max(x), y1.max(y)),
                    });
                }
            }
        }
        b
    }

    /// How many distinct colours the image holds, counting colours within `tolerance` (per
    /// channel) of an already-seen one as the same. Quadratic in the answer: for small counts.
    pub fn distinct_colors(&self, tolerance: f32) -> usize {
        let mut seen: Vec<Vec4> = Vec::new();
        for &t in &self.texels {
            if !seen.iter().any(|s| (*s - t).abs().max_element() <= tolerance) {
                seen.push(t);
            }
        }
        seen.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image() -> LinearImage {
        // 4x2: left half black, right half white, one red pixel at (3, 1).
        let mut texels = vec![Vec4::new(0.0, 0.0, 0.0, 1.0); 8];
        for y in 0..2 {
            for x in 2..4 {
                texels[y * 4 + x] = Vec4::ONE;
            }
        }
        texels[7] = Vec4::new(1.0, 0.0, 0.0, 1.0);
        LinearImage { width: 4, height: 2, texels }
    }

    #[test]
    fn patch_means_average_and_clip() {
        let img = image();
        assert_eq!(img.patch_mean(0, 0, 2, 2), Vec4::new(0.0, 0.0, 0.0, 1.0));
        assert_eq!(img.patch_mean(2, 0, 1, 2), Vec4::ONE);
        assert_eq!(img.patch_mean(3, 0, 10, 10), Vec4::new(1.0, 0.5, 0.5, 1.0));
        assert_eq!(img.patch_mean(9, 9, 2, 2), Vec4::ZERO);
    }

    #[test]
    fn bounds_and_distinct_colours() {
        let img = image();
        assert_eq!(img.bounds_where(|c| c.x > 0.5), Some((2, 0, 3, 1)));
        assert_eq!(img.bounds_where(|c| c.y < 0.5 && c.x > 0.5), Some((3, 1, 3, 1)));
        assert_eq!(img.bounds_where(|c| c.w < 0.5), None);
        assert_eq!(img.distinct_colors(0.01), 3);
    }
}
