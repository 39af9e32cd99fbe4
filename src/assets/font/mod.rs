//! piazza's own bitmap font: every printable ASCII character plus a full block and four
//! density glyphs, drawn by hand at 8x8 (`glyphs.txt`) and scaled to 16x16 with Scale2x.
//!
//! It serves two users: the ASCII-art post effect, which uses glyphs as two-colour dither masks
//! (the [`FILL_RAMP`] by measured ink, and the edge glyphs `| - / \`), and the viewer's HUD,
//! which draws text with [`draw_text`]. Plain CPU data; [`FontAtlas`] is what gets uploaded.
//! `docs/font.md` describes the design, the measured ramp and the atlas layout.

mod atlas;
mod preview;
mod ramp;
mod scale;
mod table;
mod text;

#[cfg(test)]
mod tests;

pub use atlas::{glyph_cell, glyph_uv, FontAtlas, ATLAS_COLUMNS, ATLAS_ROWS};
pub use preview::write_previews;
pub use ramp::{dithered_ramp_glyph, ramp_glyph, BAYER4, FILL_RAMP, FILL_RAMP_INK};
pub use scale::{ink16, scale2x, GLYPHS_16};
pub use table::{
    glyph_index, ink8, ink_count8, ASCII_COUNT, ASCII_FIRST, ASCII_LAST, BLOCK, EXTRA_NAMES, GLYPHS_8, GLYPH_COUNT,
    SHADES,
};
pub use text::{advance, draw_glyph, draw_text, line_height, render_text, text_size};

/// `|`: a vertical edge. The four `EDGE_*` indices are the effect's direction glyphs.
pub const EDGE_VERTICAL: usize = '|' as usize - ASCII_FIRST as usize;
/// `-`: a horizontal edge.
pub const EDGE_HORIZONTAL: usize = '-' as usize - ASCII_FIRST as usize;
/// `/`: an edge rising to the right (45° with y up).
pub const EDGE_RISING: usize = '/' as usize - ASCII_FIRST as usize;
/// `\`: an edge falling to the right (135° with y up).
pub const EDGE_FALLING: usize = '\\' as usize - ASCII_FIRST as usize;
/// The four edge glyphs in the effect's direction-code order (`|`, `-`, `/`, `\`).
pub const EDGE_GLYPHS: [usize; 4] = [EDGE_VERTICAL, EDGE_HORIZONTAL, EDGE_RISING, EDGE_FALLING];
/// Their ink at 8x8, in pixels out of 64: what an edge cell's two colours mix by.
pub const EDGE_INK: [u32; 4] =
    [ink_count8(EDGE_VERTICAL), ink_count8(EDGE_HORIZONTAL), ink_count8(EDGE_RISING), ink_count8(EDGE_FALLING)];

/// The two cell sizes the font is drawn at.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Cell {
    /// The hand-drawn 8x8 glyphs.
    Px8,
    /// The Scale2x 16x16 glyphs.
    Px16,
}

impl Cell {
    /// Cell width and height in pixels.
    pub const fn px(self) -> u32 {
        match self {
            Cell::Px8 => 8,
            Cell::Px16 => 16,
        }
    }

    /// The cell of `px` pixels, if the font has one.
    pub const fn from_px(px: u32) -> Result<Cell, FontError> {
        match px {
            8 => Ok(Cell::Px8),
            16 => Ok(Cell::Px16),
            _ => Err(FontError::UnsupportedCell(px)),
        }
    }
}

/// Whether pixel (`x`, `y`) of glyph `index` at `cell` is inked; `false` outside the cell or
/// for an index past [`GLYPH_COUNT`].
pub fn ink(index: usize, cell: Cell, x: u32, y: u32) -> bool {
    let (x, y) = (x as usize, y as usize);
    match cell {
        Cell::Px8 => GLYPHS_8.get(index).is_some_and(|g| x < 8 && y < 8 && ink8(g, x, y)),
        Cell::Px16 => GLYPHS_16.get(index).is_some_and(|g| x < 16 && y < 16 && ink16(g, x, y)),
    }
}

/// Errors from building or saving font images.
#[derive(Debug, thiserror::Error)]
pub enum FontError {
    /// The font exists at 8x8 and 16x16 only.
    #[error("font cell size {0} px is not supported (8 or 16)")]
    UnsupportedCell(u32),
    /// A preview image could not be written.
    #[error("writing font preview {path}: {source}")]
    Save {
        /// The file being written.
        path: std::path::PathBuf,
        /// What the image crate reported.
        source: image::ImageError,
    },
}
