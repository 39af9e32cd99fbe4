//! Preview images for people: the atlas and a text sample, written as PNGs so glyph shapes
//! can be judged by eye (`docs/font.md` says how to regenerate them).

use super::{
    draw_glyph, draw_text, glyph_cell, Cell, FontAtlas, FontError, ATLAS_COLUMNS, ATLAS_ROWS, FILL_RAMP, GLYPH_COUNT,
};
use image::{imageops, Rgba, RgbaImage};
use std::path::Path;

const INK: [u8; 4] = [235, 235, 225, 255];
const CELL_DARK: [u8; 4] = [24, 24, 30, 255];
const CELL_LIGHT: [u8; 4] = [40, 40, 50, 255];
const LABEL: [u8; 4] = [120, 200, 255, 255];
/// Integer zoom of the finished pictures; fonts this small are unreadable at 1:1 on a screen.
const ZOOM: u32 = 2;

/// Writes `font-atlas.png` (the 16x16 atlas on a checker of cells, so each glyph's box shows)
/// and `font-sample.png` (every character, sentences and the ramp at 8x8 scaled 2x above the
/// same at 16x16) into `dir`.
pub fn write_previews(dir: &Path) -> Result<(), FontError> {
    save(&atlas_preview(), &dir.join("font-atlas.png"))?;
    save(&sample_preview(), &dir.join("font-sample.png"))
}

fn save(image: &RgbaImage, path: &Path) -> Result<(), FontError> {
    let zoomed = imageops::resize(image, image.width() * ZOOM, image.height() * ZOOM, imageops::Nearest);
    zoomed.save(path).map_err(|source| FontError::Save { path: path.to_path_buf(), source })
}

fn atlas_preview() -> RgbaImage {
    let cell = Cell::Px16;
    let px = cell.px();
    let mut image = RgbaImage::new(ATLAS_COLUMNS * px, ATLAS_ROWS * px);
    for (x, y, pixel) in image.enumerate_pixels_mut() {
        let checker = (x / px + y / px) % 2 == 0;
        *pixel = Rgba(if checker { CELL_DARK } else { CELL_LIGHT });
    }
    // Drawn from the atlas texels, not the bitmaps, so the picture shows what a shader reads.
    if let Ok(atlas) = FontAtlas::new(px) {
        for index in 0..GLYPH_COUNT {
            let (col, row) = glyph_cell(index);
            for y in 0..px {
                for x in 0..px {
                    let (ax, ay) = (col * px + x, row * px + y);
                    if atlas.texel(ax, ay) != 0 {
                        image.put_pixel(ax, ay, Rgba(INK));
                    }
                }
            }
        }
    }
    image
}

fn sample_preview() -> RgbaImage {
    let printable: String = (' '..='~').collect();
    let lines = [
        &printable[..48],
        &printable[48..],
        "The quick brown fox jumps over the lazy dog.",
        "SPHINX OF BLACK QUARTZ, JUDGE MY VOW! 0123456789",
        "fps 59.94  frame 16.68 ms  draws 1024  cull 87%",
        "pos (-3.25, 1.50, 12.0)  [F5] reload  {a|b} ~_^",
    ];
    // Both halves are 16 px per character on screen: 8x8 zoomed 2x, 16x16 as drawn.
    let block_height = (lines.len() as u32 + 2) * 20;
    let mut image = RgbaImage::from_pixel(48 * 16 + 32, 2 * block_height + 40, Rgba(CELL_DARK));
    let mut y = 4;
    for (cell, scale) in [(Cell::Px8, 2), (Cell::Px16, 1)] {
        let rows = lines.len() as u32 + 2;
        let mut block = RgbaImage::from_pixel(48 * cell.px(), rows * super::line_height(cell), Rgba(CELL_DARK));
        let step = super::line_height(cell) as i32;
        let label = if cell == Cell::Px8 { "8x8, zoom 2" } else { "16x16 (Scale2x)" };
        draw_text(&mut block, 0, 0, label, cell, LABEL);
        for (i, line) in lines.iter().enumerate() {
            draw_text(&mut block, 0, (i as i32 + 1) * step, line, cell, INK);
        }
        // The ramp as the effect tiles it: each glyph four cells wide, cells touching.
        let ramp_top = (lines.len() as i32 + 1) * step;
        for (i, &glyph) in FILL_RAMP.iter().enumerate() {
            for k in 0..4 {
                let x = ((i * 4 + k) as u32 * cell.px()) as i32;
                draw_glyph(&mut block, x, ramp_top, glyph, cell, INK);
            }
        }
        let block = imageops::resize(&block, block.width() * scale, block.height() * scale, imageops::Nearest);
        imageops::overlay(&mut image, &block, 16, y);
        y += i64::from(block.height()) + 16;
    }
    image
}
