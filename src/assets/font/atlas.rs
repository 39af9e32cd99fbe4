//! The glyph atlas: every glyph in one R8 image, laid out so a shader finds glyph `i` at
//! column `i % 16`, row `i / 16`.

use super::{ink, Cell, FontError, GLYPH_COUNT};

/// Glyphs per atlas row.
pub const ATLAS_COLUMNS: u32 = 16;
/// Atlas rows: room for 128 glyphs, a power of two so UV steps are exact in floating point.
pub const ATLAS_ROWS: u32 = 8;

const _: () = assert!(GLYPH_COUNT as u32 <= ATLAS_COLUMNS * ATLAS_ROWS);

/// Atlas (column, row) of glyph `index`.
pub const fn glyph_cell(index: usize) -> (u32, u32) {
    let i = index as u32;
    (i % ATLAS_COLUMNS, i / ATLAS_COLUMNS)
}

/// Normalised atlas rectangle `[u0, v0, u1, v1]` of glyph `index` (v down, row 0 at the top),
/// the same arithmetic as `glyph_uv` in `glsl/common/font.glsl`.
pub fn glyph_uv(index: usize) -> [f32; 4] {
    let (col, row) = glyph_cell(index);
    let (w, h) = (1.0 / ATLAS_COLUMNS as f32, 1.0 / ATLAS_ROWS as f32);
    [col as f32 * w, row as f32 * h, (col + 1) as f32 * w, (row + 1) as f32 * h]
}

/// All glyphs at one cell size as an R8 image: 255 ink, 0 empty, nothing in between, so a
/// `texelFetch` (or a nearest sampler) reads a clean mask. Unused cells are empty.
#[derive(Clone, Debug)]
pub struct FontAtlas {
    cell: Cell,
    pixels: Vec<u8>,
}

impl FontAtlas {
    /// Builds the atlas for `cell` = 8 or 16 pixels.
    pub fn new(cell: u32) -> Result<FontAtlas, FontError> {
        let cell = Cell::from_px(cell)?;
        let px = cell.px();
        let width = ATLAS_COLUMNS * px;
        let mut pixels = vec![0u8; (width * ATLAS_ROWS * px) as usize];
        for index in 0..GLYPH_COUNT {
            let (ox, oy) = glyph_cell(index);
            for y in 0..px {
                for x in 0..px {
                    if ink(index, cell, x, y) {
                        pixels[((oy * px + y) * width + ox * px + x) as usize] = 255;
                    }
                }
            }
        }
        Ok(FontAtlas { cell, pixels })
    }

    /// The cell size the atlas holds.
    pub fn cell(&self) -> Cell {
        self.cell
    }

    /// Width in pixels: `ATLAS_COLUMNS * cell`.
    pub fn width(&self) -> u32 {
        ATLAS_COLUMNS * self.cell.px()
    }

    /// Height in pixels: `ATLAS_ROWS * cell`.
    pub fn height(&self) -> u32 {
        ATLAS_ROWS * self.cell.px()
    }

    /// R8 texels, row-major from the top-left, `width()` bytes per row (no padding).
    pub fn pixels(&self) -> &[u8] {
        &self.pixels
    }

    /// Top-left pixel of glyph `index` in the atlas.
    pub fn glyph_origin(&self, index: usize) -> (u32, u32) {
        let (col, row) = glyph_cell(index);
        (col * self.cell.px(), row * self.cell.px())
    }

    /// The atlas texel at (`x`, `y`); 0 outside the image.
    pub fn texel(&self, x: u32, y: u32) -> u8 {
        if x >= self.width() || y >= self.height() {
            return 0;
        }
        self.pixels[(y * self.width() + x) as usize]
    }

    /// The atlas as a greyscale image (white ink on black), for previews.
    pub fn to_image(&self) -> image::GrayImage {
        image::GrayImage::from_fn(self.width(), self.height(), |x, y| image::Luma([self.texel(x, y)]))
    }
}
