//! Text rasterisation for the HUD and for tests: glyphs stamped into an RGBA8 image.
//!
//! Every character advances one cell (the glyphs keep column 7 empty, so neighbours never
//! touch); lines are `cell + cell / 4` apart so descenders (rows 6-7) clear the capitals of
//! the next line. Characters without a glyph draw as `?`; `\n` starts a new line.

use super::{glyph_index, ink, Cell, ASCII_FIRST};
use image::{Rgba, RgbaImage};

/// What characters without a glyph draw as: `?`.
const UNKNOWN: usize = '?' as usize - ASCII_FIRST as usize;

/// Horizontal distance between characters, in pixels: one cell.
pub const fn advance(cell: Cell) -> u32 {
    cell.px()
}

/// Vertical distance between lines, in pixels: 10 at 8x8, 20 at 16x16.
pub const fn line_height(cell: Cell) -> u32 {
    cell.px() + cell.px() / 4
}

/// Size in pixels of `text` drawn by [`draw_text`]: the longest line's advance by the line
/// count's height, less the last line's leading (the last line needs only one cell).
pub fn text_size(text: &str, cell: Cell) -> (u32, u32) {
    let lines = text.split('\n');
    let (mut count, mut widest) = (0u32, 0u32);
    for line in lines {
        count += 1;
        widest = widest.max(line.chars().count() as u32);
    }
    let height = (count - 1) * line_height(cell) + cell.px();
    (widest * advance(cell), height)
}

/// Draws `text` with its first cell's top-left at (`x`, `y`), ink pixels only (the
/// background is left as is); pixels outside `image` are clipped.
pub fn draw_text(image: &mut RgbaImage, x: i32, y: i32, text: &str, cell: Cell, colour: [u8; 4]) {
    for (line_no, line) in text.split('\n').enumerate() {
        let top = y + line_no as i32 * line_height(cell) as i32;
        for (col, ch) in line.chars().enumerate() {
            let left = x + col as i32 * advance(cell) as i32;
            draw_glyph(image, left, top, glyph_index(ch).unwrap_or(UNKNOWN), cell, colour);
        }
    }
}

/// Draws glyph `index` (any glyph, including those without a character, such as the shades)
/// with its top-left at (`x`, `y`), ink pixels only, clipped to `image`.
pub fn draw_glyph(image: &mut RgbaImage, x: i32, y: i32, index: usize, cell: Cell, colour: [u8; 4]) {
    let px = cell.px() as i32;
    for gy in 0..px {
        for gx in 0..px {
            let (ix, iy) = (x + gx, y + gy);
            let inside = ix >= 0 && iy >= 0 && ix < image.width() as i32 && iy < image.height() as i32;
            if inside && ink(index, cell, gx as u32, gy as u32) {
                image.put_pixel(ix as u32, iy as u32, Rgba(colour));
            }
        }
    }
}

/// `text` in `foreground` on a `background` image just large enough to hold it.
pub fn render_text(text: &str, cell: Cell, foreground: [u8; 4], background: [u8; 4]) -> RgbaImage {
    let (w, h) = text_size(text, cell);
    let mut image = RgbaImage::from_pixel(w.max(1), h, Rgba(background));
    draw_text(&mut image, 0, 0, text, cell, foreground);
    image
}
