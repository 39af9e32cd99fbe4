//! Image comparison, CPU only: the Khronos Render-Fidelity metric (`rf_metric`), NVIDIA's FLIP
//! (`flip`), and the alpha-mask silhouette (`silhouette`), over 8-bit RGBA images loaded from
//! PNG files. `piazza compare` and `scripts/fidelity.py` are built on it.

pub mod flip;
pub mod resize;
pub mod rf_metric;
pub mod silhouette;

use std::path::Path;

/// An 8-bit sRGB RGBA image, row-major from the top-left, straight (not premultiplied) alpha.
#[derive(Clone, Debug, PartialEq)]
pub struct RgbaImage {
    pub width: u32,
    pub height: u32,
    /// `width * height * 4` bytes.
    pub data: Vec<u8>,
}

impl RgbaImage {
    /// Wraps `data`; `None` when its length is not `width * height * 4`.
    pub fn new(width: u32, height: u32, data: Vec<u8>) -> Option<RgbaImage> {
        (data.len() == width as usize * height as usize * 4).then_some(RgbaImage { width, height, data })
    }

    /// Loads any PNG (greyscale, RGB, palette, 16-bit...) as 8-bit RGBA; opaque where the file
    /// has no alpha.
    pub fn load_png(path: &Path) -> Result<RgbaImage, CompareError> {
        let bytes = std::fs::read(path).map_err(|e| CompareError::Read(path.display().to_string(), e.to_string()))?;
        let decoded = image::load_from_memory_with_format(&bytes, image::ImageFormat::Png)
            .map_err(|e| CompareError::Read(path.display().to_string(), e.to_string()))?
            .into_rgba8();
        let (width, height) = decoded.dimensions();
        Ok(RgbaImage { width, height, data: decoded.into_raw() })
    }

    /// The pixel at (x, y) as `[r, g, b, a]`.
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 4] {
        let i = (y as usize * self.width as usize + x as usize) * 4;
        [self.data[i], self.data[i + 1], self.data[i + 2], self.data[i + 3]]
    }

    /// Each colour blended over white by its own alpha (`255 + (c - 255) * a`), the
    /// background both the Render-Fidelity metric and FLIP see, rounded to bytes.
    pub fn over_white_rgb8(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(self.data.len() / 4 * 3);
        for p in self.data.chunks_exact(4) {
            let a = p[3] as f64 / 255.0;
            out.extend(p[..3].iter().map(|&c| (255.0 + (c as f64 - 255.0) * a).round() as u8));
        }
        out
    }
}

/// Why two images could not be compared.
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    #[error("{0}: cannot read the PNG: {1}")]
    Read(String, String),
    #[error("sizes differ: candidate {0}x{1}, golden {2}x{3} (render the candidate at the golden's size)")]
    SizeMismatch(u32, u32, u32, u32),
    #[error("the candidate has no pixel with alpha > 0, so the Render-Fidelity metric counts nothing")]
    EmptyCandidate,
}

/// Both measures for one candidate against one golden.
#[derive(Clone, Debug)]
pub struct Comparison {
    pub rf: rf_metric::RfScore,
    /// Mean of FLIP's per-pixel error (0 = identical, 1 = most different), LDR, over the whole
    /// image with both blended over white.
    pub flip_mean: f32,
}

/// Scores `candidate` against `golden` (same size); also returns FLIP's error map.
pub fn compare(candidate: &RgbaImage, golden: &RgbaImage) -> Result<(Comparison, flip::FlipMap), CompareError> {
    if (candidate.width, candidate.height) != (golden.width, golden.height) {
        return Err(CompareError::SizeMismatch(candidate.width, candidate.height, golden.width, golden.height));
    }
    let rf = rf_metric::score(candidate, golden)?;
    let map = flip::flip_map(golden, candidate);
    Ok((Comparison { rf, flip_mean: map.mean }, map))
}
