//! Behaviour of the font data, ramp, atlas and text rasteriser.

use super::*;

/// A glyph's pixels at `cell`, row-major.
fn pixels(index: usize, cell: Cell) -> Vec<bool> {
    let px = cell.px();
    (0..px * px).map(|i| ink(index, cell, i % px, i / px)).collect()
}

fn ink_count(index: usize, cell: Cell) -> usize {
    pixels(index, cell).iter().filter(|&&p| p).count()
}

fn name(index: usize) -> String {
    match index {
        0..ASCII_COUNT => format!("{:?}", char::from(b' ' + index as u8)),
        _ => EXTRA_NAMES[index - BLOCK].to_string(),
    }
}

/// Principal axis of a glyph's inked pixel centres, in degrees in [0, 180) with y up, and the
/// ratio of the long axis's variance to the short one's (large for a thin stroke).
fn principal_axis(index: usize, cell: Cell) -> (f64, f64) {
    let px = cell.px();
    let points: Vec<(f64, f64)> = (0..px * px)
        .filter(|i| ink(index, cell, i % px, i / px))
        .map(|i| ((i % px) as f64 + 0.5, -((i / px) as f64 + 0.5)))
        .collect();
    let n = points.len() as f64;
    let (mx, my) = points.iter().fold((0.0, 0.0), |(a, b), p| (a + p.0 / n, b + p.1 / n));
    let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
    for (x, y) in &points {
        sxx += (x - mx) * (x - mx);
        syy += (y - my) * (y - my);
        sxy += (x - mx) * (y - my);
    }
    let angle = (0.5 * (2.0 * sxy).atan2(sxx - syy)).to_degrees().rem_euclid(180.0);
    let spread = ((sxx - syy).powi(2) / 4.0 + sxy * sxy).sqrt();
    let (long, short) = ((sxx + syy) / 2.0 + spread, (sxx + syy) / 2.0 - spread);
    (angle, long / short.max(1e-9))
}

#[test]
fn every_glyph_bitmap_is_distinct() {
    for (a, glyph_a) in GLYPHS_8.iter().enumerate().take(GLYPH_COUNT) {
        for (b, glyph_b) in GLYPHS_8.iter().enumerate().take(GLYPH_COUNT).skip(a + 1) {
            assert_ne!(glyph_a, glyph_b, "{} and {} are drawn the same", name(a), name(b));
        }
    }
}

#[test]
fn only_space_is_empty() {
    for (index, glyph) in GLYPHS_8.iter().enumerate().take(GLYPH_COUNT) {
        let empty = *glyph == [0; 8];
        assert_eq!(empty, index == 0, "{} empty: {empty}", name(index));
    }
}

#[test]
fn header_names_match_glyph_order() {
    let names: Vec<&str> =
        table::SOURCE.lines().filter_map(|line| line.strip_prefix('>')).flat_map(str::split_whitespace).collect();
    assert_eq!(names.len(), GLYPH_COUNT);
    for (index, got) in names.iter().enumerate() {
        let want = match index {
            0 => "sp".to_string(),
            1..ASCII_COUNT => char::from(b' ' + index as u8).to_string(),
            _ => EXTRA_NAMES[index - BLOCK].to_string(),
        };
        assert_eq!(*got, want, "glyph {index} is labelled {got:?}");
    }
}

#[test]
fn ascii_glyphs_leave_column_7_empty_so_text_never_touches() {
    for (index, rows) in GLYPHS_8.iter().enumerate().take(ASCII_COUNT) {
        assert!(rows.iter().all(|r| r & 1 == 0), "{} inks column 7", name(index));
    }
}

#[test]
fn characters_map_to_their_glyphs() {
    assert_eq!(glyph_index(' '), Some(0));
    assert_eq!(glyph_index('~'), Some(ASCII_COUNT - 1));
    assert_eq!(glyph_index('█'), Some(BLOCK));
    assert_eq!(glyph_index('\n'), None);
    assert_eq!(glyph_index('é'), None);
    assert_eq!(GLYPHS_8[BLOCK], [0xFF; 8]);
}

#[test]
fn fill_ramp_ink_strictly_increases_from_empty_to_full() {
    assert_eq!(FILL_RAMP_INK[0], 0);
    assert_eq!(FILL_RAMP_INK[FILL_RAMP.len() - 1], 64);
    for (i, pair) in FILL_RAMP_INK.windows(2).enumerate() {
        assert!(pair[0] < pair[1], "ramp step {i}: {} then {}", name(FILL_RAMP[i]), name(FILL_RAMP[i + 1]));
    }
    for (&glyph, &ink) in FILL_RAMP.iter().zip(&FILL_RAMP_INK) {
        assert_eq!(ink_count(glyph, Cell::Px8) as u32, ink, "{}", name(glyph));
    }
}

#[test]
fn fill_ramp_steps_are_even_within_a_factor_of_two() {
    let mean = 64.0 / (FILL_RAMP.len() - 1) as f64;
    for (i, pair) in FILL_RAMP_INK.windows(2).enumerate() {
        let step = f64::from(pair[1] - pair[0]);
        assert!(step >= mean / 2.0 && step <= mean * 1.5, "step {i} is {step} px, mean {mean:.1}");
    }
}

#[test]
fn fill_ramp_coverages_are_the_documented_ones() {
    // docs/font.md and glsl/common/font.glsl quote these; redraw a ramp glyph and this says so.
    assert_eq!(FILL_RAMP_INK, [0, 4, 8, 12, 16, 21, 29, 38, 46, 55, 64]);
}

#[test]
fn fill_ramp_still_increases_at_16x16() {
    let ink: Vec<usize> = FILL_RAMP.iter().map(|&g| ink_count(g, Cell::Px16)).collect();
    assert!(ink.windows(2).all(|p| p[0] < p[1]), "16x16 ramp ink {ink:?}");
    assert_eq!(ink[ink.len() - 1], 256);
}

#[test]
fn brighter_coverage_picks_glyphs_with_more_ink() {
    assert_eq!(ramp_glyph(0.0), 0);
    assert_eq!(ramp_glyph(1.0), BLOCK);
    assert_eq!(ramp_glyph(-3.0), 0);
    let mut last = 0;
    for step in 0..=100 {
        let ink = ink_count8(ramp_glyph(step as f32 / 100.0));
        assert!(ink >= last, "coverage {step}% picked less ink ({ink}) than before ({last})");
        last = ink;
    }
}

#[test]
fn edge_glyph_strokes_run_in_their_directions() {
    let edges = [(EDGE_VERTICAL, 90.0), (EDGE_HORIZONTAL, 0.0), (EDGE_RISING, 45.0), (EDGE_FALLING, 135.0)];
    for cell in [Cell::Px8, Cell::Px16] {
        for (glyph, want) in edges {
            let (angle, elongation) = principal_axis(glyph, cell);
            let off = (angle - want).abs().min(180.0 - (angle - want).abs());
            assert!(off < 3.0, "{} at {cell:?}: axis {angle:.1}°, want {want}°", name(glyph));
            assert!(elongation > 8.0, "{} at {cell:?} is a blob, not a stroke ({elongation:.1})", name(glyph));
        }
    }
}

#[test]
fn glyphs_16_downsample_to_their_8x8_source() {
    for index in 0..GLYPH_COUNT {
        for y in 0..8 {
            for x in 0..8 {
                let votes = (0..4).filter(|k| ink(index, Cell::Px16, 2 * x + k % 2, 2 * y + k / 2)).count();
                let source = ink(index, Cell::Px8, x, y);
                // Scale2x flips at most one sub-pixel, so the block is never split 2:2.
                let want = if source { 3..=4 } else { 0..=1 };
                assert!(want.contains(&votes), "{} ({x},{y}): {votes}/4 inked, source {source}", name(index));
            }
        }
    }
}

#[test]
fn glyphs_16_round_diagonals_but_keep_the_block_square() {
    assert_eq!(GLYPHS_16[BLOCK], [0xFFFF; 16]);
    // Nearest 2x of `/` would be 28 px in 2x2 steps; Scale2x fills the inner corners of the
    // staircase, which is what makes the 16x16 diagonal a smooth stroke.
    assert!(ink_count(EDGE_RISING, Cell::Px16) > 4 * ink_count(EDGE_RISING, Cell::Px8));
}

#[test]
fn atlas_round_trips_every_glyph_at_both_sizes() {
    for px in [8, 16] {
        let atlas = FontAtlas::new(px).expect("8 and 16 are supported");
        assert_eq!(atlas.pixels().len() as u32, atlas.width() * atlas.height());
        assert_eq!((atlas.width(), atlas.height()), (16 * px, 8 * px));
        for index in 0..GLYPH_COUNT {
            let (ox, oy) = atlas.glyph_origin(index);
            let read: Vec<bool> = (0..px * px).map(|i| atlas.texel(ox + i % px, oy + i / px) == 255).collect();
            assert_eq!(read, pixels(index, atlas.cell()), "{} at {px}", name(index));
        }
    }
}

#[test]
fn atlas_is_a_two_colour_mask() {
    for px in [8, 16] {
        let atlas = FontAtlas::new(px).expect("supported size");
        assert!(atlas.pixels().iter().all(|&t| t == 0 || t == 255), "grey texel at {px}");
    }
}

#[test]
fn atlas_rejects_cell_sizes_it_has_no_glyphs_for() {
    assert!(matches!(FontAtlas::new(12), Err(FontError::UnsupportedCell(12))));
}

#[test]
fn glyph_uv_points_at_the_glyph_origin() {
    let atlas = FontAtlas::new(16).expect("supported size");
    for index in [0, 33, BLOCK, GLYPH_COUNT - 1] {
        let [u0, v0, u1, v1] = glyph_uv(index);
        let (ox, oy) = atlas.glyph_origin(index);
        assert_eq!((u0 * atlas.width() as f32, v0 * atlas.height() as f32), (ox as f32, oy as f32));
        assert_eq!(((u1 - u0) * atlas.width() as f32, (v1 - v0) * atlas.height() as f32), (16.0, 16.0));
    }
}

#[test]
fn text_places_each_character_one_advance_apart() {
    let (fg, bg) = ([255, 0, 0, 255], [0, 0, 0, 255]);
    for cell in [Cell::Px8, Cell::Px16] {
        let image = render_text("Ag\n|", cell, fg, bg);
        let px = cell.px();
        assert_eq!(image.dimensions(), text_size("Ag\n|", cell));
        assert_eq!(image.dimensions(), (2 * px, line_height(cell) + px));
        let placed = [('A', 0, 0), ('g', px, 0), ('|', 0, line_height(cell))];
        for (ch, left, top) in placed {
            let glyph = glyph_index(ch).expect("ASCII");
            for i in 0..px * px {
                let (x, y) = (i % px, i / px);
                let want = if ink(glyph, cell, x, y) { fg } else { bg };
                assert_eq!(image.get_pixel(left + x, top + y).0, want, "{ch} ({x},{y}) at {cell:?}");
            }
        }
    }
}

#[test]
fn characters_without_a_glyph_draw_as_question_marks() {
    let white = [255; 4];
    let black = [0, 0, 0, 255];
    let unknown = render_text("é", Cell::Px8, white, black);
    assert_eq!(unknown, render_text("?", Cell::Px8, white, black));
}

#[test]
fn text_past_the_image_edge_is_clipped() {
    let mut image = image::RgbaImage::new(10, 10);
    draw_text(&mut image, -5, 6, "@@", Cell::Px16, [255; 4]);
    let inked = image.pixels().filter(|p| p.0 == [255; 4]).count();
    assert!(inked > 0 && inked < ink_count(32, Cell::Px16) * 2);
}

#[test]
fn glsl_font_constants_match_rust_and_compile() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/glsl/common/font.glsl");
    let glsl = std::fs::read_to_string(path).expect("glsl/common/font.glsl");
    let ramp: Vec<String> = FILL_RAMP.iter().map(|g| format!("{g}u")).collect();
    let ink: Vec<String> = FILL_RAMP_INK.iter().map(|i| format!("{i}.0 / 64.0")).collect();
    let edge_ink: Vec<String> = EDGE_INK.iter().map(|i| format!("{i}.0 / 64.0")).collect();
    let expected = [
        format!("FONT_ATLAS_COLUMNS = {ATLAS_COLUMNS}u;"),
        format!("FONT_ATLAS_ROWS = {ATLAS_ROWS}u;"),
        format!("FONT_GLYPH_BLOCK = {BLOCK}u;"),
        format!("FONT_EDGE_VERTICAL = {EDGE_VERTICAL}u;"),
        format!("FONT_EDGE_HORIZONTAL = {EDGE_HORIZONTAL}u;"),
        format!("FONT_EDGE_RISING = {EDGE_RISING}u;"),
        format!("FONT_EDGE_FALLING = {EDGE_FALLING}u;"),
        format!("FONT_FILL_RAMP_LEN = {}u;", FILL_RAMP.len()),
        format!("uint[]({})", ramp.join(", ")),
        format!("FONT_EDGE_INK[4] = float[]({});", edge_ink.join(", ")),
    ];
    let flat = glsl.split_whitespace().collect::<Vec<_>>().join(" ");
    for line in expected.iter().chain(std::iter::once(&ink.join(", "))) {
        assert!(flat.contains(line.as_str()), "font.glsl lacks `{line}`");
    }
    let shader = format!(
        "#version 450\n{glsl}\nlayout(local_size_x = 1) in;\n\
         layout(set = 0, binding = 0) buffer Out {{ vec4 v; }};\n\
         void main() {{ v = glyph_uv(FONT_FILL_RAMP[3]) + vec4(glyph_origin(1u, 8u), FONT_FILL_RAMP_INK[2], 0.0); }}\n"
    );
    let compiler = shaderc::Compiler::new().expect("shaderc");
    let result = compiler.compile_into_spirv(&shader, shaderc::ShaderKind::Compute, "font.glsl", "main", None);
    assert!(result.is_ok(), "font.glsl does not compile: {:?}", result.err());
}

/// Not a check: regenerates `docs/images/font-atlas.png` and `font-sample.png` for people.
/// `cargo test --release --lib assets::font -- --ignored write_preview_images`
#[test]
#[ignore]
fn write_preview_images() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/images");
    write_previews(&dir).expect("preview images written");
}

#[test]
fn a_dithered_coverage_averages_to_itself_over_a_4x4_tile_of_cells() {
    let ink_of = |glyph: usize| ink_count8(glyph) as f32 / 64.0;
    for step in 0..=200 {
        let coverage = step as f32 / 200.0;
        let glyphs: Vec<usize> = (0..16).map(|i| dithered_ramp_glyph(coverage, i % 4, i / 4)).collect();
        let mean = glyphs.iter().map(|&g| ink_of(g)).sum::<f32>() / 16.0;
        // A ramp step is at most 9/64; the tile resolves a sixteenth of it.
        assert!((mean - coverage).abs() <= 9.0 / 64.0 / 32.0 + 1e-6, "coverage {coverage}: tile mean {mean}");
        let distinct: std::collections::BTreeSet<_> = glyphs.iter().collect();
        assert!(distinct.len() <= 2, "coverage {coverage}: one tile mixes {distinct:?}");
    }
    assert_eq!(dithered_ramp_glyph(0.0, 3, 1), 0);
    assert_eq!(dithered_ramp_glyph(2.0, 0, 0), BLOCK);
    assert_eq!(dithered_ramp_glyph(f32::NAN, 0, 0), 0, "no panic and no ink for a NaN coverage");
}
