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
