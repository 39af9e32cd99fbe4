//! NVIDIA's FLIP (Andersson et al. 2020, LDR-FLIP) through the `nv-flip` crate (the reference C++
//! built from source), on both images blended over white, as `peer_spread.json` was computed.

use super::RgbaImage;

/// FLIP's per-pixel error (0..1) and its mean.
pub struct FlipMap {
    pub width: u32,
    pub height: u32,
    /// Row-major from the top-left.
    pub error: Vec<f32>,
    pub mean: f32,
}

impl FlipMap {
    /// The error map through FLIP's magma colour map (black = no error, pale yellow = most),
    /// as RGBA8 for a PNG.
    pub fn heat_map_rgba8(&self) -> Vec<u8> {
        let lut = nv_flip::magma_lut().to_vec();
        let mut out = Vec::with_capacity(self.error.len() * 4);
        for &e in &self.error {
            let i = ((e.clamp(0.0, 1.0) * 255.0).round() as usize).min(255) * 3;
            out.extend([lut[i], lut[i + 1], lut[i + 2], 255]);
        }
        out
    }
}

/// FLIP of `test` against `reference` (same size, checked by the caller) at FLIP's default
/// 67 pixels per degree (a 0.7 m viewing distance from a 24" 4K screen).
pub fn flip_map(reference: &RgbaImage, test: &RgbaImage) -> FlipMap {
    let (w, h) = (reference.width, reference.height);
    let reference = nv_flip::FlipImageRgb8::with_data(w, h, &reference.over_white_rgb8());
    let test = nv_flip::FlipImageRgb8::with_data(w, h, &test.over_white_rgb8());
    let map = nv_flip::flip(reference, test, nv_flip::DEFAULT_PIXELS_PER_DEGREE);
    let mean = nv_flip::FlipPool::from_image(&map).mean();
    FlipMap { width: w, height: h, error: map.to_vec(), mean }
}
