//! The ASCII-art post effect, measured on the output's pixels: every cell is read back as a
//! glyph of piazza's font (by comparing its pixel pattern with each glyph) and every pixel as a
//! palette colour, never as a golden image.

use glam::{Mat4, Vec3};
use piazza::assets::builtin_mesh;
use piazza::assets::font::{self, Cell, FILL_RAMP, FILL_RAMP_INK, GLYPH_COUNT};
use piazza::render::scene_input::Shader;
use piazza::render::{CameraView, DrawObject, Light, Material, Pixels, RenderScene, Renderer};
use piazza::scene::camera::Projection;
use piazza::scene::environment::{AsciiMode, AsciiSettings, NamedPalette, Palette, PaletteList};
use piazza::scene::palette::{srgb_decode, srgb_encode};
use piazza::scene::{PostEffect, TonemapOperator};
use piazza::testing::GpuTest;
use piazza::vk::VkResult;

fn object(r: &mut Renderer, mesh: &str, world: Mat4, m: &Material) -> VkResult<DrawObject> {
    let mesh = r.add_mesh(&builtin_mesh(mesh).unwrap())?;
    let material = r.add_material("test", m)?;
    Ok(DrawObject { mesh, world, material, index_range: None, cast_shadows: true })
}

fn unlit(color: Vec3) -> Material {
    let mut m = Material::plain(color, 1.0, 0.0);
    m.shader = Shader::Unlit;
    m
}

/// White glyphs on black with a two-level palette: a pixel is ink exactly when it is white.
fn classic(cell: u32) -> AsciiSettings {
    AsciiSettings {
        cell,
        palette: Palette::Levels(2),
        mode: AsciiMode::Classic,
        foreground: Vec3::ONE,
        background: Vec3::ZERO,
        ..AsciiSettings::default()
    }
}

fn rgb(p: &Pixels, x: u32, y: u32) -> [u8; 3] {
    let i = ((y * p.width + x) * 4) as usize;
    [p.bytes[i], p.bytes[i + 1], p.bytes[i + 2]]
}

/// The glyphs whose pattern, scaled to `cell` with nearest sampling and clipped to the `w` x `h`
/// visible part of the cell at (`x0`, `y0`), matches `is_ink` there.
fn matching_glyphs(cell: u32, w: u32, h: u32, is_ink: impl Fn(u32, u32) -> bool) -> Vec<usize> {
    let (font_cell, atlas) = if cell >= 16 { (Cell::Px16, 16) } else { (Cell::Px8, 8) };
    (0..GLYPH_COUNT)
        .filter(|&g| {
            (0..h).all(|y| (0..w).all(|x| font::ink(g, font_cell, x * atlas / cell, y * atlas / cell) == is_ink(x, y)))
        })
        .collect()
}

/// The glyph of every cell of a classic white-on-black render (`None` where no glyph matches),
/// row by row; partial cells are matched on their visible part.
fn read_glyphs(p: &Pixels, cell: u32) -> Vec<Vec<Option<usize>>> {
    (0..p.height.div_ceil(cell))
        .map(|cy| {
            (0..p.width.div_ceil(cell))
                .map(|cx| {
                    let (x0, y0) = (cx * cell, cy * cell);
                    let (w, h) = (cell.min(p.width - x0), cell.min(p.height - y0));
                    let glyphs = matching_glyphs(cell, w, h, |x, y| rgb(p, x0 + x, y0 + y) == [255; 3]);
                    // Several glyphs can share a clipped pattern; prefer the fill ramp's, then the lowest.
                    glyphs.iter().copied().find(|g| FILL_RAMP.contains(g)).or(glyphs.first().copied())
                })
                .collect()
        })
        .collect()
}

fn ascii_scene(scene: RenderScene, settings: AsciiSettings) -> RenderScene {
    RenderScene { post: vec![PostEffect::Ascii(settings)], tonemap: TonemapOperator::None, ..scene }
}

/// A unit cube on a wide floor under a low sun, with sky behind: edges, shading and sky.
fn box_on_floor(r: &mut Renderer) -> VkResult<RenderScene> {
    let grey = Material::plain(Vec3::new(0.8, 0.6, 0.4), 0.9, 0.0);
    let floor = object(r, "plane", Mat4::from_scale(Vec3::splat(20.0)), &grey)?;
    let cube = object(r, "cube", Mat4::from_translation(Vec3::new(0.0, 0.5, 0.0)), &grey)?;
    Ok(RenderScene {
        camera: CameraView::look_at(Vec3::new(1.2, 1.6, 3.0), Vec3::new(0.0, 0.3, 0.0), 50.0),
        objects: vec![floor, cube],
        lights: vec![Light::directional(Vec3::new(-0.4, -1.0, -0.6), Vec3::ONE, 3.0)],
        ambient: Vec3::splat(0.2),
        sky_color: Vec3::new(0.3, 0.4, 0.7),
        ..RenderScene::default()
    })
}

/// The byte an sRGB target stores for a linear value.
fn srgb_byte(v: f32) -> u8 {
    (srgb_encode(v) * 255.0).round() as u8
}

fn palette_bytes(palette: &Palette) -> Vec<[u8; 3]> {
    palette.colors().iter().map(|c| [srgb_byte(c.x), srgb_byte(c.y), srgb_byte(c.z)]).collect()
}

/// The index of the palette entry `c` shows (to 1 in 255), if any.
fn entry_of(bytes: &[[u8; 3]], c: [u8; 3]) -> Option<usize> {
    bytes.iter().position(|e| e.iter().zip(c).all(|(&a, b)| (a as i32 - b as i32).abs() <= 1))
}

/// The distinct colours of the `cell` x `cell` block at cell (`cx`, `cy`).
fn cell_colours(p: &Pixels, cell: u32, cx: u32, cy: u32) -> Vec<[u8; 3]> {
    let mut colours = Vec::new();
    for y in cy * cell..(cy + 1) * cell {
        for x in cx * cell..(cx + 1) * cell {
            let c = rgb(p, x, y);
            if !colours.contains(&c) {
                colours.push(c);
            }
        }
    }
    colours
}

#[test]
fn colour_mode_draws_each_cell_as_a_glyph_in_two_palette_colours_and_edges_as_classic_does() {
    let gpu = GpuTest::new();
    let palette = Palette::Levels(4);
    let settings = AsciiSettings { palette, mode: AsciiMode::Color, ..AsciiSettings::default() };
    let mut frame = gpu.render(160, 120, |r| Ok(ascii_scene(box_on_floor(r)?, settings)));
    let colour = frame.pixels("output");
    // Edges come from the G-buffer and luma alone, so a classic render shows the same edge
    // glyphs; colour mode's fill glyphs follow its own pair (the ink that keeps the tone).
    let mut frame = gpu.render(160, 120, |r| Ok(ascii_scene(box_on_floor(r)?, classic(8))));
    let glyphs = read_glyphs(&frame.pixels("output"), 8);
    let entries = palette_bytes(&palette);
    let (mut two_colours, mut edges, mut glyphs_seen) = (0, 0, std::collections::BTreeSet::new());
    for cy in 0..120 / 8 {
        for cx in 0..160 / 8 {
            let colours = cell_colours(&colour, 8, cx, cy);
            for c in &colours {
                assert!(entry_of(&entries, *c).is_some(), "cell ({cx}, {cy}): {c:?} is not a palette colour");
            }
            assert!(colours.len() <= 2, "cell ({cx}, {cy}) is drawn in {} colours: {colours:?}", colours.len());
            let classic_glyph =
                glyphs[cy as usize][cx as usize].unwrap_or_else(|| panic!("cell ({cx}, {cy}): no glyph"));
            if colours.len() < 2 {
                continue;
            }
            two_colours += 1;
            // The paper is the darker colour, but an edge glyph may be drawn dark on light.
            let shows = |glyph: usize, inverted: bool| {
                (0..8).all(|y| {
                    (0..8).all(|x| {
                        let ink = rgb(&colour, cx * 8 + x, cy * 8 + y) == colours[0];
                        font::ink(glyph, Cell::Px8, x, y) == (ink != inverted)
                    })
                })
            };
            let glyph = (0..GLYPH_COUNT).find(|&g| shows(g, false) || shows(g, true));
            let glyph = glyph.unwrap_or_else(|| panic!("cell ({cx}, {cy}) in {colours:?} shows no glyph"));
            glyphs_seen.insert(glyph);
            if font::EDGE_GLYPHS.contains(&classic_glyph) {
                assert_eq!(glyph, classic_glyph, "cell ({cx}, {cy}): classic draws edge glyph {classic_glyph}");
                edges += 1;
            } else {
                assert!(FILL_RAMP.contains(&glyph), "cell ({cx}, {cy}): glyph {glyph} is not a fill glyph");
            }
        }
    }
    assert!(two_colours > 50, "only {two_colours} cells are drawn in two palette colours");
    assert!(edges > 10, "only {edges} edge cells were drawn in colour");
    assert!(glyphs_seen.len() >= 4, "a lit box on a floor uses several glyphs, found {glyphs_seen:?}");
}

#[test]
fn a_grey_ramp_is_drawn_in_grey_palette_entries_and_each_cell_is_brighter_than_the_last() {
    let gpu = GpuTest::new();
    // 80 unlit strips, 4 px each, perceptual luma rising 0.1 to 0.95 left to right: each 8 px
    // cell averages two of them.
    let (width, strips) = (320u32, 80);
    let palette = AsciiSettings::default().palette;
    let settings = AsciiSettings { palette, mode: AsciiMode::Color, ..AsciiSettings::default() };
    let mut frame = gpu.render(width, 32, |r| {
        let mut objects = Vec::new();
        let strip = 10.0 / strips as f32; // world units: an orthographic view 10 wide
        for i in 0..strips {
            let l = 0.1 + 0.85 * i as f32 / (strips - 1) as f32;
            let x = -5.0 + (i as f32 + 0.5) * strip;
            let world = Mat4::from_translation(Vec3::new(x, 0.0, 0.0))
                * Mat4::from_rotation_x(90f32.to_radians())
                * Mat4::from_scale(Vec3::new(strip, 1.0, 4.0));
            objects.push(object(r, "plane", world, &unlit(Vec3::splat(l * l)))?);
        }
        let mut camera = CameraView::look_at(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, 50.0);
        camera.projection = Projection::Orthographic { height: 1.0, near: 0.1, far: 20.0 };
        Ok(ascii_scene(RenderScene { camera, objects, ..RenderScene::default() }, settings))
    });
    let p = frame.pixels("output");
    let entries = palette_bytes(&palette);
    for y in 0..p.height {
        for x in 0..width {
            let c = rgb(&p, x, y);
            assert!(c[0] == c[1] && c[1] == c[2], "pixel ({x}, {y}) is {c:?}, not grey");
            assert!(entry_of(&entries, c).is_some(), "pixel ({x}, {y}) is {c:?}, not a palette entry");
        }
    }
    let cell_luminance = |cx: u32, cy: u32| {
        let sum: f32 = (0..64).map(|i| srgb_decode(rgb(&p, cx * 8 + i % 8, cy * 8 + i / 8)[0] as f32 / 255.0)).sum();
        sum / 64.0
    };
    for cy in 0..p.height / 8 {
        let means: Vec<f32> = (0..width / 8).map(|cx| cell_luminance(cx, cy)).collect();
        for (cx, w) in means.windows(2).enumerate() {
            assert!(
                w[1] >= w[0],
                "row {cy}: cell {} ({}) is darker than cell {cx} ({}): {means:?}",
                cx + 1,
                w[1],
                w[0]
            );
        }
        assert!(means[means.len() - 1] > 4.0 * means[0], "row {cy}: the ramp barely rises: {means:?}");
    }
}

#[test]
fn a_flat_wall_is_drawn_with_the_same_palette_pair_in_every_cell() {
    let gpu = GpuTest::new();
    let palette = Palette::Levels(4);
    // Ochre, whose best pair costs half what the next does (so the GPU's float rounding
    // cannot make it a different pair from the CPU reference's).
    let wall_colour = Vec3::new(0.6, 0.35, 0.1);
    let settings = AsciiSettings { palette, mode: AsciiMode::Color, ..AsciiSettings::default() };
    let mut frame = gpu.render(160, 96, |r| {
        let world = Mat4::from_rotation_x(90f32.to_radians()) * Mat4::from_scale(Vec3::splat(40.0));
        let wall = object(r, "plane", world, &unlit(wall_colour))?;
        let camera = CameraView::look_at(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, 50.0);
        Ok(ascii_scene(RenderScene { camera, objects: vec![wall], ..RenderScene::default() }, settings))
    });
    let p = frame.pixels("output");
    // The reference: the CPU tone split of the colour the effect read (its 8-bit source, `ldr_a`).
    let source = frame.pixels("ldr_a");
    let stored = rgb(&source, 80, 48);
    assert!((0..160).all(|x| (0..96).all(|y| rgb(&source, x, y) == stored)), "the wall is one flat colour");
    let linear = Vec3::from(stored.map(|v| srgb_decode(v as f32 / 255.0)));
    let expected = palette.tone_split(linear);
    assert_ne!(expected.paper, expected.ink, "the wall colour lies between palette entries");
    let entries = palette_bytes(&palette);
    // Colour mode's paper is the pair's darker colour (no longer the background's black): a
    // cell is its two colours, so every cell's colours are the pair's, the paper in each.
    let mut ink = 0;
    for cy in 0..96 / 8 {
        for cx in 0..160 / 8 {
            let colours = cell_colours(&p, 8, cx, cy);
            let mut used: Vec<usize> = colours.iter().filter_map(|&c| entry_of(&entries, c)).collect();
            used.sort();
            assert_eq!(used.len(), colours.len(), "cell ({cx}, {cy}): {colours:?} are not all palette colours");
            assert!(used.contains(&expected.paper), "cell ({cx}, {cy}) has no paper: {colours:?}, {expected:?}");
            assert!(
                used.iter().all(|&e| e == expected.paper || e == expected.ink),
                "cell ({cx}, {cy}): {colours:?} are not the pair {expected:?}"
            );
            ink += (0..64)
                .filter(|i| entry_of(&entries, rgb(&p, cx * 8 + i % 8, cy * 8 + i / 8)) == Some(expected.ink))
                .count();
        }
    }
    // The ink covers what mixes the pair to the wall's luminance (the glyphs dithered in 4x4
    // cell tiles, so the wall's 240 cells hold it to a fraction of a ramp step).
    let share = ink as f32 / (160.0 * 96.0);
    assert!((share - expected.coverage).abs() < 0.02, "the ink covers {share}, the split says {expected:?}");
}

#[test]
fn a_palette_given_as_a_list_or_a_name_draws_only_its_colours() {
    let gpu = GpuTest::new();
    let list = [
        Vec3::new(0.02, 0.02, 0.05),
        Vec3::new(0.6, 0.1, 0.05),
        Vec3::new(0.1, 0.35, 0.1),
        Vec3::new(0.3, 0.4, 0.8),
        Vec3::new(0.9, 0.8, 0.5),
    ];
    let palettes = [Palette::List(PaletteList::new(&list).unwrap()), Palette::Named(NamedPalette::Pico8)];
    for palette in palettes {
        let settings = AsciiSettings { palette, ..AsciiSettings::default() };
        let mut frame = gpu.render(160, 120, |r| Ok(ascii_scene(box_on_floor(r)?, settings)));
        let p = frame.pixels("output");
        let entries = palette_bytes(&palette);
        let mut used = std::collections::BTreeSet::new();
        for y in 0..120 {
            for x in 0..160 {
                let c = rgb(&p, x, y);
                let e = entry_of(&entries, c);
                assert!(e.is_some(), "{palette:?}: pixel ({x}, {y}) is {c:?}, not one of {entries:?}");
                used.extend(e);
            }
        }
        assert!(used.len() >= 3, "{palette:?}: a lit box on a floor uses several colours, used {used:?}");
    }
}

#[test]
fn silhouettes_give_oriented_edge_glyphs_and_a_flat_wall_only_fill_glyphs() {
    let gpu = GpuTest::new();
    // A tall box in front of a far, flat wall, seen straight on: its sides are vertical lines.
    let mut frame = gpu.render(192, 128, |r| {
        let wall = object(
            r,
            "plane",
            Mat4::from_translation(Vec3::new(0.0, 0.0, -4.0))
                * Mat4::from_rotation_x(90f32.to_radians())
                * Mat4::from_scale(Vec3::splat(40.0)),
            &unlit(Vec3::splat(0.1)),
        )?;
        let pillar = object(r, "cube", Mat4::from_scale(Vec3::new(1.0, 8.0, 1.0)), &unlit(Vec3::splat(0.5)))?;
        let scene = RenderScene {
            camera: CameraView::look_at(Vec3::new(0.0, 0.0, 6.0), Vec3::ZERO, 50.0),
            objects: vec![wall, pillar],
            ..RenderScene::default()
        };
        Ok(ascii_scene(scene, classic(8)))
    });
    let p = frame.pixels("output");
    let glyphs = read_glyphs(&p, 8);
    let (left, _) = frame.project(Vec3::new(-0.5, 0.0, 0.5));
    let (right, _) = frame.project(Vec3::new(0.5, 0.0, 0.5));
    let edge_cells = |x: f32| -> (usize, usize) {
        let cx = (x / 8.0) as usize;
        let rows = 2..glyphs.len() - 2;
        let n = rows.clone().count();
        let vertical = rows
            .filter(|&cy| (cx.saturating_sub(1)..=cx + 1).any(|c| glyphs[cy][c] == Some(font::EDGE_VERTICAL)))
            .count();
        (vertical, n)
    };
    for (side, x) in [("left", left), ("right", right)] {
        let (vertical, rows) = edge_cells(x);
        assert!(vertical == rows, "the pillar's {side} side (x {x}) shows | in {vertical} of {rows} rows: {glyphs:?}");
    }
    // The wall well away from the pillar: fill glyphs only (a wall of luma ~0.35 is not empty).
    for row in &glyphs {
        for (cx, g) in row.iter().enumerate() {
            let centre = cx as f32 * 8.0 + 4.0;
            if centre < left - 24.0 || centre > right + 24.0 {
                let g = g.expect("every cell is a glyph");
                assert!(FILL_RAMP.contains(&g) && g != 0, "wall cell {cx} holds glyph {g}, not a fill glyph");
            }
        }
    }

    // A level camera over an endless floor: the horizon is a row of `-`.
    let mut frame = gpu.render(192, 128, |r| {
        let floor = object(r, "plane", Mat4::from_scale(Vec3::splat(400.0)), &unlit(Vec3::splat(0.3)))?;
        let scene = RenderScene {
            camera: CameraView::look_at(Vec3::new(0.0, 1.0, 0.0), Vec3::new(0.0, 1.0, -10.0), 50.0),
            objects: vec![floor],
            sky_color: Vec3::new(0.05, 0.05, 0.08),
            ..RenderScene::default()
        };
        Ok(ascii_scene(scene, classic(8)))
    });
    let p = frame.pixels("output");
    let glyphs = read_glyphs(&p, 8);
    let (_, horizon) = frame.project(Vec3::new(0.0, 0.0, -390.0));
    let cy = (horizon / 8.0) as usize;
    let dashes = (0..glyphs[0].len())
        .filter(|&cx| (cy - 1..=cy + 1).any(|r| glyphs[r][cx] == Some(font::EDGE_HORIZONTAL)))
        .count();
    assert!(dashes == glyphs[0].len(), "the horizon (y {horizon}) shows - in {dashes} of {} columns", glyphs[0].len());
    let verticals = glyphs.iter().flatten().filter(|g| **g == Some(font::EDGE_VERTICAL)).count();
    assert_eq!(verticals, 0, "a horizon has no vertical edges");
}

#[test]
fn a_luminance_ramp_maps_to_glyphs_of_increasing_ink() {
    let gpu = GpuTest::new();
    // Seven unlit strips, each four cells wide, filling an orthographic view; perceptual luma
    // rises 0 to 0.9 (linear value = luma^2 for a grey).
    let lumas = [0.0f32, 0.15, 0.3, 0.45, 0.6, 0.75, 0.9];
    let width = 7 * 32;
    let mut frame = gpu.render(width, 64, |r| {
        let mut objects = Vec::new();
        for (i, l) in lumas.iter().enumerate() {
            let x = -3.0 + i as f32;
            let world = Mat4::from_translation(Vec3::new(x, 0.0, 0.0))
                * Mat4::from_rotation_x(90f32.to_radians())
                * Mat4::from_scale(Vec3::new(1.0, 1.0, 4.0));
            objects.push(object(r, "plane", world, &unlit(Vec3::splat(l * l)))?);
        }
        let mut camera = CameraView::look_at(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, 50.0);
        camera.projection = Projection::Orthographic { height: 2.0, near: 0.1, far: 20.0 };
        Ok(ascii_scene(RenderScene { camera, objects, ..RenderScene::default() }, classic(8)))
    });
    let p = frame.pixels("output");
    let glyphs = read_glyphs(&p, 8);
    // A strip's level is drawn as a mix of the two ramp glyphs around it, dithered over 4x4
    // cells (font::dithered_ramp_glyph), so one cell's glyph says only on which side of its
    // threshold the level falls; the strip's mean ink is what follows the level. Its two
    // middle columns (away from the edges between strips) hold 8 of the 16 thresholds, each
    // twice, which resolves a level to a tenth of a ramp step.
    let mut inks = Vec::new();
    for (i, l) in lumas.iter().enumerate() {
        let cells: Vec<usize> = (0..glyphs.len())
            .flat_map(|cy| [4 * i + 1, 4 * i + 2].map(|cx| (cx, cy)))
            .map(|(cx, cy)| glyphs[cy][cx].unwrap_or_else(|| panic!("strip {i}: cell ({cx}, {cy}) has no glyph")))
            .collect();
        let mut steps: Vec<usize> = cells
            .iter()
            .map(|&g| {
                FILL_RAMP.iter().position(|&r| r == g).unwrap_or_else(|| panic!("strip {i} (luma {l}): glyph {g}"))
            })
            .collect();
        let ink = steps.iter().map(|&s| FILL_RAMP_INK[s] as f32 / 64.0).sum::<f32>() / steps.len() as f32;
        steps.sort();
        steps.dedup();
        assert!(
            steps.len() <= 2 && steps.windows(2).all(|w| w[1] == w[0] + 1),
            "strip {i} (luma {l}) mixes ramp steps {steps:?}, not two neighbours"
        );
        // A ramp step is at most 9/64 of the cell; the 8-bit source moves the level by ~0.003.
        assert!((ink - l).abs() <= 0.02, "strip {i} (luma {l}): its glyphs' mean ink is {ink}");
        inks.push(ink);
    }
    for w in inks.windows(2) {
        assert!(w[1] > w[0], "ink rises strictly with luminance: {inks:?} for {lumas:?}");
    }
}

#[test]
fn cells_of_16_work_and_partial_cells_are_clipped_without_artefacts() {
    let gpu = GpuTest::new();
    let (w, h) = (321, 181);
    let mut frame = gpu.render(w, h, |r| Ok(ascii_scene(box_on_floor(r)?, classic(16))));
    let p = frame.pixels("output");
    for y in 0..h {
        for x in 0..w {
            let c = rgb(&p, x, y);
            assert!(c == [0; 3] || c == [255; 3], "pixel ({x}, {y}) is {c:?}, neither ink nor paper");
        }
    }
    let glyphs = read_glyphs(&p, 16);
    assert_eq!(
        (glyphs[0].len(), glyphs.len()),
        (21, 12),
        "20 full columns and a 1 px one, 11 full rows and a 5 px one"
    );
    let mut inked_partials = 0;
    for (cy, row) in glyphs.iter().enumerate() {
        for (cx, g) in row.iter().enumerate() {
            let g = g.unwrap_or_else(|| panic!("cell ({cx}, {cy}) is not a (clipped) 16 px glyph"));
            if cy == 11 && g != 0 {
                inked_partials += 1;
            }
        }
    }
    // The bottom row shows the top 5 rows of its glyphs, so some must carry ink (the floor is lit).
    assert!(inked_partials > 5, "only {inked_partials} partial bottom cells show ink");
    let distinct: std::collections::BTreeSet<_> = glyphs.iter().flatten().flatten().collect();
    assert!(distinct.len() >= 4, "16 px cells use several glyphs: {distinct:?}");
}
