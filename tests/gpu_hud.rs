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
            if x >= 8 && x < 8 + 6 * 8 + 8 && y >= 8 && y < 8 + 10 + 8 {
                continue;
            }
            assert_eq!(px(&a, x, y), px(&b, x, y), "the HUD changed ({x}, {y}) outside its panel");
        }
    }
    assert!(with_hud.report.gpu_ms("hud").is_some(), "the HUD pass is timed");
}
