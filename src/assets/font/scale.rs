//! The 16x16 glyphs: each 8x8 glyph scaled by Scale2x (Andrea Mazzoleni's EPX variant), a
//! nearest-neighbour 2x that rounds staircases into smooth diagonals without adding grey.
//!
//! On a two-colour image Scale2x changes at most one of the four sub-pixels of a source pixel
//! (a corner flips only when its two neighbours agree against the pixel and the opposite two
//! agree with it), so a 2x2 majority vote recovers the 8x8 glyph exactly; a test checks this.

use super::table::{ink8, GLYPHS_8, GLYPH_COUNT};

/// Every glyph at 16x16: 16 rows top to bottom, bit 15 (`0x8000`) is column 0.
pub const GLYPHS_16: [[u16; 16]; GLYPH_COUNT] = scale_all();

/// Whether pixel (`x`, `y`) of a 16x16 bitmap is inked; `x` and `y` must be below 16.
pub const fn ink16(rows: &[u16; 16], x: usize, y: usize) -> bool {
    rows[y] & (0x8000 >> x) != 0
}

const fn scale_all() -> [[u16; 16]; GLYPH_COUNT] {
    let mut out = [[0u16; 16]; GLYPH_COUNT];
    let mut i = 0;
    while i < GLYPH_COUNT {
        out[i] = scale2x(&GLYPHS_8[i]);
        i += 1;
    }
    out
}

/// Scale2x of one 8x8 bitmap. Neighbours past the edge repeat the edge pixel (the algorithm's
/// usual clamp), so a glyph touching the border, like the full block, keeps square corners.
pub const fn scale2x(src: &[u8; 8]) -> [u16; 16] {
    let mut out = [0u16; 16];
    let mut y = 0;
    while y < 8 {
        let mut x = 0;
        while x < 8 {
            let p = ink8(src, x, y);
            let above = ink8(src, x, y.saturating_sub(1));
            let below = ink8(src, x, if y < 7 { y + 1 } else { 7 });
            let left = ink8(src, x.saturating_sub(1), y);
            let right = ink8(src, if x < 7 { x + 1 } else { 7 }, y);
            let top_left = if left == above && left != below && above != right { above } else { p };
            let top_right = if above == right && above != left && right != below { right } else { p };
            let bottom_left = if below == left && below != right && left != above { left } else { p };
            let bottom_right = if right == below && right != above && below != left { below } else { p };
            out[2 * y] |= bits(x, top_left, top_right);
            out[2 * y + 1] |= bits(x, bottom_left, bottom_right);
            x += 1;
        }
        y += 1;
    }
    out
}

/// The two output bits of source column `x` in a 16-pixel row.
const fn bits(x: usize, left: bool, right: bool) -> u16 {
    let l = if left { 0x8000 >> (2 * x) } else { 0 };
    let r = if right { 0x8000 >> (2 * x + 1) } else { 0 };
    l | r
}
