//! A lighting-independent framing check: the intersection over union of two alpha masks
//! (alpha > 0.5), and each mask's centroid.

use super::RgbaImage;

/// How well two silhouettes overlap.
#[derive(Clone, Copy, Debug)]
pub struct Silhouette {
    /// |A and B| / |A or B| of the masks; 1 when both are empty.
    pub iou: f64,
    /// Mask centroids in pixels (x, y), `None` for an empty mask.
    pub centroid_a: Option<(f64, f64)>,
    pub centroid_b: Option<(f64, f64)>,
}

fn covered(p: &[u8]) -> bool {
    p[3] > 127
}

fn centroid(img: &RgbaImage) -> Option<(f64, f64)> {
    let (mut sx, mut sy, mut n) = (0.0, 0.0, 0usize);
    for (i, p) in img.data.chunks_exact(4).enumerate() {
        if covered(p) {
            sx += (i % img.width as usize) as f64;
            sy += (i / img.width as usize) as f64;
            n += 1;
        }
    }
    (n > 0).then(|| (sx / n as f64, sy / n as f64))
}

/// The silhouettes of two same-sized images (the caller checks the sizes).
pub fn silhouette(a: &RgbaImage, b: &RgbaImage) -> Silhouette {
    let (mut both, mut either) = (0usize, 0usize);
    for (p, q) in a.data.chunks_exact(4).zip(b.data.chunks_exact(4)) {
        let (p, q) = (covered(p), covered(q));
        both += (p && q) as usize;
        either += (p || q) as usize;
    }
    let iou = if either == 0 { 1.0 } else { both as f64 / either as f64 };
    Silhouette { iou, centroid_a: centroid(a), centroid_b: centroid(b) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn half_overlapping_squares() {
        // 4x1 images: a covers x 0..2, b covers x 1..3: both 1 pixel, either 3.
        let px = |on: bool| if on { [0u8, 0, 0, 255] } else { [0u8, 0, 0, 0] };
        let a = RgbaImage::new(4, 1, [px(true), px(true), px(false), px(false)].concat()).unwrap();
        let b = RgbaImage::new(4, 1, [px(false), px(true), px(true), px(false)].concat()).unwrap();
        let s = silhouette(&a, &b);
        assert!((s.iou - 1.0 / 3.0).abs() < 1e-12);
        assert_eq!(s.centroid_a, Some((0.5, 0.0)));
        assert_eq!(s.centroid_b, Some((1.5, 0.0)));
    }
}
