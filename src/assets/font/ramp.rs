//! The fill ramp: glyphs from empty to full, ordered by ink counted from the bitmaps.

use super::table::{ink_count8, ASCII_FIRST, BLOCK, SHADES};

/// Glyph index of a printable ASCII character, for building constants.
const fn ascii(ch: char) -> usize {
    ch as usize - ASCII_FIRST as usize
}

/// Fill glyphs by increasing ink: ` . : o O @`, the four [`SHADES`], then [`BLOCK`].
/// Coverages are in [`FILL_RAMP_INK`]; a test keeps them strictly increasing and evenly spaced.
pub const FILL_RAMP: [usize; 11] = [
    ascii(' '),
    ascii('.'),
    ascii(':'),
    ascii('o'),
    ascii('O'),
    ascii('@'),
    SHADES[0],
    SHADES[1],
    SHADES[2],
    SHADES[3],
    BLOCK,
];

/// Measured ink of each [`FILL_RAMP`] glyph at 8x8, in pixels out of 64 (the same fraction
/// holds at 16x16 up to Scale2x's corner rounding).
pub const FILL_RAMP_INK: [u32; FILL_RAMP.len()] = ramp_ink();

const fn ramp_ink() -> [u32; FILL_RAMP.len()] {
    let mut out = [0; FILL_RAMP.len()];
    let mut i = 0;
    while i < FILL_RAMP.len() {
        out[i] = ink_count8(FILL_RAMP[i]);
        i += 1;
    }
    out
}

/// The ramp glyph whose measured ink fraction is nearest `coverage` (0 = empty, 1 = full;
/// clamped), so a cell's luminance, after exposure and curve, picks matching ink.
pub fn ramp_glyph(coverage: f32) -> usize {
    let target = coverage.clamp(0.0, 1.0) * 64.0;
    let mut best = FILL_RAMP[0];
    let mut best_err = f32::INFINITY;
    for (&glyph, &ink) in FILL_RAMP.iter().zip(FILL_RAMP_INK.iter()) {
        let err = (ink as f32 - target).abs();
        if err < best_err {
            best = glyph;
            best_err = err;
        }
    }
    best
}

/// The 4x4 Bayer matrix (0..16), row by row: the threshold order over a 4x4 tile of cells.
pub const BAYER4: [u8; 16] = [0, 8, 2, 10, 12, 4, 14, 6, 3, 11, 1, 9, 15, 7, 13, 5];

/// The ramp glyph for cell (`cx`, `cy`) that draws `coverage` (clamped to 0..=1): of the two
/// ramp glyphs whose ink brackets it, the denser where the coverage's place between them
/// exceeds the cell's 4x4 Bayer threshold. Over a 4x4 tile of cells of one coverage the ink
/// averages to it (to 1/16 of a ramp step), and a coverage that drifts slowly across a region
/// shifts the share of the denser glyph with it: the nearest glyph alone would hold one
/// pattern across the region and change it along a contour. `fill_glyph` in
/// `glsl/post/ascii_cells.frag` is the same.
pub fn dithered_ramp_glyph(coverage: f32, cx: u32, cy: u32) -> usize {
    let target = coverage.clamp(0.0, 1.0) * 64.0;
    let mut k = 0;
    while k + 2 < FILL_RAMP.len() && FILL_RAMP_INK[k + 1] as f32 <= target {
        k += 1;
    }
    let (lo, hi) = (FILL_RAMP_INK[k] as f32, FILL_RAMP_INK[k + 1] as f32);
    let threshold = (BAYER4[((cy % 4) * 4 + cx % 4) as usize] as f32 + 0.5) / 16.0;
    if (target - lo) / (hi - lo) > threshold {
        FILL_RAMP[k + 1]
    } else {
        FILL_RAMP[k]
    }
}
