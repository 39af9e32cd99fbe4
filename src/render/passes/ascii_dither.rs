//! The order in which a glyph's ink takes the high colour of its cell's palette pair. A Bayer
//! threshold read straight at each pixel correlates with the glyph's own structure (the
//! checkerboard shade takes every even or every odd Bayer level, so a share of one half would
//! turn all of it or none of it), so each glyph's ink pixels are ranked in 8x8 Bayer order
//! instead and the rank is the threshold: exactly `round(share x ink)` pixels take the high
//! colour, spread as Bayer spreads them. CPU only; uploaded beside the atlas.

use crate::assets::font::{FontAtlas, GLYPH_COUNT};

/// The 8x8 Bayer matrix (0..64), row by row.
const BAYER8: [u8; 64] = [
    0, 32, 8, 40, 2, 34, 10, 42, 48, 16, 56, 24, 50, 18, 58, 26, 12, 44, 4, 36, 14, 46, 6, 38, 60, 28, 52, 20, 62, 30,
    54, 22, 3, 35, 11, 43, 1, 33, 9, 41, 51, 19, 59, 27, 49, 17, 57, 25, 15, 47, 7, 39, 13, 45, 5, 37, 63, 31, 55, 23,
    61, 29, 53, 21,
];

/// What a paper texel holds: above every share, so it would never take the high colour.
pub const PAPER_THRESHOLD: f32 = 2.0;

/// Per atlas texel (row-major, as [`FontAtlas::pixels`]): for ink, `(rank + 0.5) / ink` with
/// `rank` its place among its glyph's ink texels in Bayer order (then row, then column); for
/// paper, [`PAPER_THRESHOLD`]. An ink texel takes the high colour where the share exceeds it.
pub fn ink_thresholds(atlas: &FontAtlas) -> Vec<f32> {
    let (width, px) = (atlas.width(), atlas.cell().px());
    let mut out = vec![PAPER_THRESHOLD; atlas.pixels().len()];
    for glyph in 0..GLYPH_COUNT {
        let (ox, oy) = atlas.glyph_origin(glyph);
        let mut ink: Vec<(u8, u32, u32)> = (0..px)
            .flat_map(|y| (0..px).map(move |x| (x, y)))
            .filter(|&(x, y)| atlas.texel(ox + x, oy + y) > 127)
            .map(|(x, y)| (BAYER8[((y % 8) * 8 + x % 8) as usize], y, x))
            .collect();
        ink.sort_unstable();
        let count = ink.len() as f32;
        for (rank, &(_, y, x)) in ink.iter().enumerate() {
            out[((oy + y) * width + ox + x) as usize] = (rank as f32 + 0.5) / count;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::assets::font::{FILL_RAMP, SHADES};

    #[test]
    fn a_share_turns_that_fraction_of_every_glyphs_ink_even_the_checkerboard_shade() {
        for px in [8, 16] {
            let atlas = FontAtlas::new(px).unwrap();
            let thresholds = ink_thresholds(&atlas);
            for glyph in FILL_RAMP.iter().copied().chain([SHADES[1]]) {
                let (ox, oy) = atlas.glyph_origin(glyph);
                let texels: Vec<f32> = (0..px)
                    .flat_map(|y| (0..px).map(move |x| (x, y)))
                    .map(|(x, y)| thresholds[((oy + y) * atlas.width() + ox + x) as usize])
                    .filter(|&t| t != PAPER_THRESHOLD)
                    .collect();
                for share in [0.25f32, 0.5, 0.75] {
                    let high = texels.iter().filter(|&&t| share > t).count();
                    let expected = (share * texels.len() as f32).round() as usize;
                    assert!(
                        high.abs_diff(expected) <= 1,
                        "{px} px glyph {glyph}: {high} of {} at {share}",
                        texels.len()
                    );
                }
            }
        }
    }
}
