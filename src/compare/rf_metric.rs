//! The Khronos glTF-Render-Fidelity generator's score (`src/common.ts`, `ImageComparator`),
//! re-implemented: pixelmatch's YIQ colour delta between candidate and golden, both blended over
//! white, counted only where the candidate's alpha is above 0, as an RMS ratio of the largest
//! possible delta, in decibels. More negative is closer; the generator fails a scenario above
//! -22 dB. (`tests/data/gltf/METRIC.md`.)

use super::{CompareError, RgbaImage};

/// pixelmatch's MAX_COLOR_DISTANCE: the YIQ delta between black and white.
pub const MAX_COLOR_DISTANCE: f64 = 35215.0;

/// The generator's FIDELITY_TEST_THRESHOLD: a scenario above this fails.
pub const PASS_DB: f64 = -22.0;

/// One score.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RfScore {
    /// `sqrt(sum(delta^2) / counted) / MAX_COLOR_DISTANCE`.
    pub rms_ratio: f64,
    /// Pixels with candidate alpha > 0.
    pub counted: usize,
    /// The generator refuses a candidate that is uniformly black or white (over white); flagged.
    pub degenerate: bool,
}

impl RfScore {
    /// `10 log10(rms_ratio)`; minus infinity for identical images.
    pub fn db(&self) -> f64 {
        10.0 * self.rms_ratio.log10()
    }

    /// At or below the generator's pass line.
    pub fn passes(&self) -> bool {
        self.db() <= PASS_DB
    }
}

/// pixelmatch's `blend`: a colour channel over white by alpha `a` in 0..1.
fn over_white(c: u8, a: f64) -> f64 {
    255.0 + (c as f64 - 255.0) * a
}

/// pixelmatch's RGB -> YIQ (NTSC, as in Kotsarenko and Ramos 2010).
fn yiq(p: [u8; 4]) -> [f64; 3] {
    let a = p[3] as f64 / 255.0;
    let (r, g, b) = (over_white(p[0], a), over_white(p[1], a), over_white(p[2], a));
    [
        r * 0.29889531 + g * 0.58662247 + b * 0.11448223,
        r * 0.59597799 - g * 0.27417610 - b * 0.32180189,
        r * 0.21147017 - g * 0.52261711 + b * 0.31114694,
    ]
}

/// pixelmatch's `colorDelta` (the squared, weighted YIQ distance, 0..35215).
pub fn color_delta(a: [u8; 4], b: [u8; 4]) -> f64 {
    if a == b {
        return 0.0;
    }
    let (p, q) = (yiq(a), yiq(b));
    let (dy, di, dq) = (p[0] - q[0], p[1] - q[1], p[2] - q[2]);
    0.5053 * dy * dy + 0.299 * di * di + 0.1957 * dq * dq
}

/// The generator's score of `candidate` against `golden` (same size, checked by the caller).
pub fn score(candidate: &RgbaImage, golden: &RgbaImage) -> Result<RfScore, CompareError> {
    let (mut square_sum, mut counted) = (0.0f64, 0usize);
    let (mut all_black, mut all_white) = (true, true);
    for (c, g) in candidate.data.chunks_exact(4).zip(golden.data.chunks_exact(4)) {
        let (c, g) = ([c[0], c[1], c[2], c[3]], [g[0], g[1], g[2], g[3]]);
        if c[3] == 0 {
            continue;
        }
        let delta = color_delta(c, g);
        square_sum += delta * delta;
        counted += 1;
        let a = c[3] as f64 / 255.0;
        let lum = [over_white(c[0], a), over_white(c[1], a), over_white(c[2], a)];
        all_black &= lum.iter().all(|&v| v < 0.5);
        all_white &= lum.iter().all(|&v| v > 254.5);
    }
    if counted == 0 {
        return Err(CompareError::EmptyCandidate);
    }
    let rms_ratio = (square_sum / counted as f64).sqrt() / MAX_COLOR_DISTANCE;
    Ok(RfScore { rms_ratio, counted, degenerate: all_black || all_white })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image(pixels: &[[u8; 4]]) -> RgbaImage {
        RgbaImage::new(pixels.len() as u32, 1, pixels.concat()).unwrap()
    }

    #[test]
    fn black_against_white_is_all_luma_and_the_largest_delta_is_35215() {
        let d = color_delta([0, 0, 0, 255], [255, 255, 255, 255]);
        assert!((d - 0.5053 * 255.0 * 255.0).abs() < 0.1, "{d}");
        // The delta is a quadratic form, so its maximum over the RGB cube is at two corners.
        let corners: Vec<[u8; 4]> =
            (0..8).map(|i| [255 * (i & 1) as u8, 255 * (i >> 1 & 1) as u8, 255 * (i >> 2 & 1) as u8, 255]).collect();
        let max = corners.iter().flat_map(|a| corners.iter().map(|b| color_delta(*a, *b))).fold(0.0, f64::max);
        assert!((max - MAX_COLOR_DISTANCE).abs() < 1.0, "{max}");
    }

    #[test]
    fn transparent_candidate_pixels_are_not_counted_and_alpha_blends_with_white() {
        // Pixel 0: transparent in the candidate, ignored however different. Pixel 1: a fully
        // transparent golden pixel is white; the candidate is white-ish grey at half alpha.
        let cand = image(&[[0, 0, 0, 0], [0, 0, 0, 128]]);
        let gold = image(&[[0, 0, 0, 255], [9, 9, 9, 0]]);
        let s = score(&cand, &gold).unwrap();
        assert_eq!(s.counted, 1);
        let grey: f64 = 255.0 - 255.0 * 128.0 / 255.0; // black over white at alpha 128/255
        let expected = 0.5053 * ((255.0 - grey) * (0.29889531 + 0.58662247 + 0.11448223)).powi(2);
        let ratio = (expected * expected).sqrt() / MAX_COLOR_DISTANCE;
        assert!((s.rms_ratio - ratio).abs() < 1e-9, "{} vs {ratio}", s.rms_ratio);
    }

    #[test]
    fn identical_images_score_minus_infinity_and_pass() {
        let a = image(&[[10, 20, 30, 255], [200, 100, 50, 255]]);
        let s = score(&a, &a).unwrap();
        assert_eq!(s.db(), f64::NEG_INFINITY);
        assert!(s.passes());
    }

    #[test]
    fn an_empty_candidate_is_an_error() {
        let a = image(&[[10, 20, 30, 0]]);
        assert!(matches!(score(&a, &a), Err(CompareError::EmptyCandidate)));
    }
}
