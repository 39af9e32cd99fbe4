//! The HUD draws piazza's bitmap font over the output, top-left, and touches nothing else.

use piazza::assets::font::{glyph_index, ink, Cell};
use piazza::render::demo::demo_scene;
use piazza::testing::GpuTest;

#[test]
fn hud_text_is_drawn_glyph_for_glyph_in_its_panel_and_nowhere_else() {
    let gpu = GpuTest::new();
    let mut plain = gpu.render(160, 90, |r| demo_scene(r, 0.0));
    let mut with_hud = gpu.render(160, 90, |r| {
        r.set_hud(Some("HUD 42".into()));
        demo_scene(r, 0.0)
    });
    let (a, b) = (plain.pixels("output"), with_hud.pixels("output"));
    let px = |p: &piazza::render::Pixels, x: u32, y: u32| -> [u8; 4] {
        let i = ((y * p.width + x) * 4) as usize;
        [p.bytes[i], p.bytes[i + 1], p.bytes[i + 2], p.bytes[i + 3]]
    };
    // The panel: 8 px margin, 4 px padding, six 8x8 cells of text.
    let (x0, y0) = (8 + 4, 8 + 4);
    for (i, ch) in "HUD 42".chars().enumerate() {
        let glyph = glyph_index(ch).unwrap();
        for gy in 0..8 {
            for gx in 0..8 {
                let p = px(&b, x0 + i as u32 * 8 + gx, y0 + gy);
                let bright = p[0] > 200 && p[1] > 200;
                assert_eq!(bright, ink(glyph, Cell::Px8, gx, gy), "{ch:?} at ({gx}, {gy}) is {p:?}");
            }
        }
    }
    // Outside the panel every pixel is the plain render's.
    for y in 0..90 {
        for x in 0..160 {
            if (8..8 + 6 * 8 + 8).contains(&x) && (8..8 + 10 + 8).contains(&y) {
                continue;
            }
            assert_eq!(px(&a, x, y), px(&b, x, y), "the HUD changed ({x}, {y}) outside its panel");
        }
    }
    assert!(with_hud.report.gpu_ms("hud").is_some(), "the HUD pass is timed");
}

/// Changing one line of a multi-line HUD uploads only that line's band, and the image is then
/// exactly what a renderer that only ever drew the new text shows.
#[test]
fn a_changed_line_uploads_only_its_band_and_draws_as_a_fresh_hud() {
    let gpu = GpuTest::new();
    let before = "frame 16.6 ms\nshadow 1.2 ms\ngbuffer 3.4 ms\nlighting 2.1 ms";
    let after = "frame 16.6 ms\nshadow 1.2 ms\ngbuffer 3.9 ms\nlighting 2.1 ms";
    let mut edited = gpu.render(320, 180, |r| {
        r.set_hud(Some(before.into()));
        demo_scene(r, 0.0)
    });
    // The first of the two frames uploaded the panel; the second, the same text, nothing.
    assert_eq!(edited.report.hud_upload_bytes, 0, "a steady HUD uploads nothing");
    edited.renderer.set_hud(Some(after.into()));
    let report = edited.renderer.render_and_wait(&edited.scene).expect("frame with the edited line");
    let panel_bytes = (4 + 8 * 15 + 4) * (4 + 8 * 4 + 4) * 4;
    println!("one changed glyph uploads {} bytes (the whole HUD image is {})", report.hud_upload_bytes, 640 * 400 * 4);
    assert!(report.hud_upload_bytes > 0, "the change is uploaded");
    assert!(
        report.hud_upload_bytes * 4 <= panel_bytes,
        "one changed line of four uploads at most its band: {} of a {panel_bytes}-byte panel",
        report.hud_upload_bytes
    );
    let mut fresh = gpu.render(320, 180, |r| {
        r.set_hud(Some(after.into()));
        demo_scene(r, 0.0)
    });
    assert!(
        edited.pixels("output").bytes == fresh.pixels("output").bytes,
        "the partly uploaded HUD differs from one drawn from scratch"
    );
    gpu.assert_no_validation_errors();
}
