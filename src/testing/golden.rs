//! Golden images: a render compared with a reference PNG under `tests/golden/`, with a
//! tolerance. A missing golden fails; a mismatch writes `<name>.actual.png` and `<name>.diff.png`
//! next to the test output; `PIAZZA_BLESS=1` (re)writes the golden, only ever on purpose.

use crate::render::Pixels;
use std::path::{Path, PathBuf};

/// How different a render may be: a pixel differs when any channel is off by more than
/// `channel` (0..255, sRGB bytes); the test fails when more than `max_differing` of the pixels
/// (a fraction) differ.
#[derive(Clone, Copy, Debug)]
pub struct GoldenTolerance {
    pub channel: u8,
    pub max_differing: f64,
}

impl Default for GoldenTolerance {
    /// Lavapipe is deterministic for a pinned vector width; a little slack covers LLVM versions.
    fn default() -> Self {
        GoldenTolerance { channel: 3, max_differing: 0.002 }
    }
}

/// `tests/golden/`, where blessed images live.
pub fn golden_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden")
}

/// Where failing tests write their actual and diff images (`PIAZZA_TEST_OUTPUT`, default
/// `$TMPDIR/piazza-test-output`).
pub fn output_dir() -> PathBuf {
    std::env::var_os("PIAZZA_TEST_OUTPUT")
        .map(PathBuf::from)
        .unwrap_or_else(|| std::env::temp_dir().join("piazza-test-output"))
}

/// Writes `rgba` (8-bit sRGB, straight alpha) as a PNG, creating its folder.
pub fn save(path: &Path, width: u32, height: u32, rgba: &[u8]) -> Result<(), String> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    image::save_buffer_with_format(path, rgba, width, height, image::ExtendedColorType::Rgba8, image::ImageFormat::Png)
        .map_err(|e| format!("{}: {e}", path.display()))
}

/// The result of a comparison, for messages.
#[derive(Debug)]
pub struct Mismatch {
    pub differing: usize,
    pub total: usize,
    pub worst: u8,
}

/// Compares two same-sized RGBA8 images.
pub fn compare(actual: &[u8], expected: &[u8], tolerance: GoldenTolerance) -> (bool, Mismatch, Vec<u8>) {
    let mut diff = Vec::with_capacity(actual.len());
    let (mut differing, mut worst) = (0usize, 0u8);
    for (a, e) in actual.chunks_exact(4).zip(expected.chunks_exact(4)) {
        let d = (0..4).map(|i| a[i].abs_diff(e[i])).max().unwrap_or(0);
        worst = worst.max(d);
        if d > tolerance.channel {
            differing += 1;
            diff.extend([255, 0, 255, 255]);
        } else {
            // Matching pixels dimmed, so the differences stand out.
            diff.extend([a[0] / 4, a[1] / 4, a[2] / 4, 255]);
        }
    }
    let total = actual.len() / 4;
    let ok = (differing as f64) <= tolerance.max_differing * total as f64;
    (ok, Mismatch { differing, total, worst }, diff)
}

/// Panics (fails the test) unless `actual` matches `tests/golden/<name>.png` within `tolerance`.
pub fn assert_golden(name: &str, actual: &Pixels, tolerance: GoldenTolerance) {
    let rgba = actual.to_srgb8();
    let golden = golden_dir().join(format!("{name}.png"));
    if std::env::var("PIAZZA_BLESS").is_ok_and(|v| v == "1") {
        save(&golden, actual.width, actual.height, &rgba).unwrap_or_else(|e| panic!("blessing golden: {e}"));
        eprintln!("blessed {}", golden.display());
        return;
    }
    let out = output_dir();
    let actual_path = out.join(format!("{name}.actual.png"));
    let expected = match image::open(&golden) {
        Ok(img) => img.to_rgba8(),
        Err(e) => {
            let _ = save(&actual_path, actual.width, actual.height, &rgba);
            panic!(
                "golden image {} is missing or unreadable ({e}); the render is at {}.\n\
                 Look at it, and if it is right, bless it on purpose: PIAZZA_BLESS=1 cargo test ...",
                golden.display(),
                actual_path.display()
            );
        }
    };
    if expected.dimensions() != (actual.width, actual.height) {
        let _ = save(&actual_path, actual.width, actual.height, &rgba);
        panic!("{name}: golden is {:?}, render is {}x{}", expected.dimensions(), actual.width, actual.height);
    }
    let (ok, m, diff) = compare(&rgba, expected.as_raw(), tolerance);
    if !ok {
        let diff_path = out.join(format!("{name}.diff.png"));
        let _ = save(&actual_path, actual.width, actual.height, &rgba);
        let _ = save(&diff_path, actual.width, actual.height, &diff);
        panic!(
            "{name}: {} of {} pixels differ from {} by more than {} (worst {}); actual: {}, diff: {}",
            m.differing,
            m.total,
            golden.display(),
            tolerance.channel,
            m.worst,
            actual_path.display(),
            diff_path.display()
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_differences_pass_and_large_ones_fail() {
        let expected = vec![100u8; 4 * 100];
        let mut actual = expected.clone();
        actual[0] = 102; // within tolerance
        let t = GoldenTolerance { channel: 3, max_differing: 0.0 };
        assert!(compare(&actual, &expected, t).0);
        actual[4] = 120; // one pixel far off
        let (ok, m, diff) = compare(&actual, &expected, t);
        assert!(!ok);
        assert_eq!((m.differing, m.worst), (1, 20));
        assert_eq!(&diff[4..8], &[255, 0, 255, 255]);
        assert!(compare(&actual, &expected, GoldenTolerance { channel: 3, max_differing: 0.01 }).0);
    }
}
