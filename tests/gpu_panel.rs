//! The workbench's passes, headless: the egui panel pass (colours in linear light with
//! premultiplied alpha, scissored, and no pass at all without a panel), the probe readback (one
//! texel of each target a frame later, as a full readback reads them) and the A/B split (side B's
//! columns right of the line, side A's left of it).

use piazza::render::demo::{demo_scene_at, upload_demo_meshes};
use piazza::render::panel::PanelFrame;
use piazza::render::readback::{linear_to_srgb, srgb_to_linear};
use piazza::render::{Pixels, Renderer, RendererDesc};
use piazza::testing::GpuTest;

const W: u32 = 160;
const H: u32 = 90;

fn px(p: &Pixels, x: u32, y: u32) -> [u8; 4] {
    let i = ((y * p.width + x) * 4) as usize;
    [p.bytes[i], p.bytes[i + 1], p.bytes[i + 2], p.bytes[i + 3]]
}

/// One egui frame: an opaque orange rect at (20..60, 20..50), a half-transparent blue one at
/// (80..120, 20..50) and a green rect at (20..60, 60..80) clipped to its left half.
fn panel_frame() -> PanelFrame {
    let ctx = egui::Context::default();
    let input = egui::RawInput {
        screen_rect: Some(egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(W as f32, H as f32))),
        ..Default::default()
    };
    let rect = |x0: f32, y0: f32, x1: f32, y1: f32| egui::Rect::from_min_max(egui::pos2(x0, y0), egui::pos2(x1, y1));
    let output = ctx.run(input, |ctx| {
        let painter = ctx.layer_painter(egui::LayerId::background());
        painter.rect_filled(rect(20.0, 20.0, 60.0, 50.0), 0.0, egui::Color32::from_rgb(200, 40, 10));
        painter.rect_filled(rect(80.0, 20.0, 120.0, 50.0), 0.0, egui::Color32::from_rgba_unmultiplied(0, 0, 255, 128));
        painter.with_clip_rect(rect(20.0, 60.0, 40.0, 80.0)).rect_filled(
            rect(20.0, 60.0, 60.0, 80.0),
            0.0,
            egui::Color32::from_rgb(0, 255, 0),
        );
    });
    PanelFrame {
        primitives: ctx.tessellate(output.shapes, output.pixels_per_point),
        textures: output.textures_delta,
        pixels_per_point: output.pixels_per_point,
    }
}

#[test]
fn the_panel_pass_blends_premultiplied_colours_in_linear_light_inside_its_clip_rects_only() {
    let gpu = GpuTest::new();
    let mut renderer = Renderer::new(&gpu.ctx.device, &RendererDesc::headless(W, H)).unwrap();
    let scene = demo_scene_at(&upload_demo_meshes(&mut renderer).unwrap(), 0.0);
    let plain_report = renderer.render_and_wait(&scene).unwrap();
    assert!(plain_report.gpu_ms("panel").is_none(), "no panel, no pass");
    let plain = renderer.read_target("output").unwrap();
    renderer.set_panel(Some(panel_frame()));
    let report = renderer.render_and_wait(&scene).unwrap();
    assert!(report.gpu_ms("panel").is_some(), "the panel pass is timed by name");
    let with = renderer.read_target("output").unwrap();
    gpu.assert_no_validation_errors();

    for (x, y) in [(20, 20), (40, 35), (59, 49)] {
        let p = px(&with, x, y);
        assert!(
            p[..3].iter().zip([200u8, 40, 10]).all(|(a, b)| a.abs_diff(b) <= 1),
            "opaque rect at ({x}, {y}): {p:?}"
        );
    }
    // Half-transparent blue: egui premultiplies in linear light, so the result is
    // plain * (1 - a) + blue * a in linear light, encoded again.
    let a = 128.0 / 255.0;
    for (x, y) in [(80, 20), (100, 35), (119, 49)] {
        let (p, q) = (px(&with, x, y), px(&plain, x, y));
        let expected = [0, 1, 2].map(|c| {
            let blue = if c == 2 { 1.0 } else { 0.0 };
            linear_to_srgb(srgb_to_linear(q[c]) * (1.0 - a) + blue * a)
        });
        for c in 0..3 {
            assert!(p[c].abs_diff(expected[c]) <= 2, "blended rect at ({x}, {y}): {p:?}, expected {expected:?}");
        }
    }
    // The clipped green rect: drawn left of x = 40, and the plain image right of it.
    assert_eq!(px(&with, 30, 70)[..3], [0, 255, 0]);
    assert_eq!(px(&with, 50, 70), px(&plain, 50, 70), "the scissor keeps the clipped half out");
    // Elsewhere the image is untouched.
    for (x, y) in [(5, 5), (70, 30), (150, 85), (130, 60)] {
        assert_eq!(px(&with, x, y), px(&plain, x, y), "the panel changed ({x}, {y})");
    }
    // Taken once: the next frame has no panel again.
    assert!(renderer.render_and_wait(&scene).unwrap().gpu_ms("panel").is_none());
}

#[test]
fn the_probe_reads_each_target_at_its_pixel_as_a_full_readback_does() {
    let gpu = GpuTest::new();
    let mut renderer = Renderer::new(&gpu.ctx.device, &RendererDesc::headless(W, H)).unwrap();
    let scene = demo_scene_at(&upload_demo_meshes(&mut renderer).unwrap(), 0.0);
    assert!(renderer.render_and_wait(&scene).unwrap().gpu_ms("probe").is_none(), "no probe, no pass");
    let (x, y) = (80, 60);
    renderer.set_probe(Some((x, y)));
    let report = renderer.render_and_wait(&scene).unwrap();
    assert!(report.gpu_ms("probe").is_some());
    let s = renderer.probe_sample().expect("the frame's fence has signalled, so its sample is in");
    gpu.assert_no_validation_errors();
    assert_eq!(s.pixel, (x, y));
    let mut texel = |name: &str, size: usize| {
        let p = renderer.read_target(name).unwrap();
        let i = ((y * p.width + x) as usize) * size;
        p.bytes[i..i + size].to_vec()
    };
    let albedo = texel("albedo_metallic", 4);
    assert_eq!(s.albedo, [0, 1, 2].map(|c| srgb_to_linear(albedo[c])));
    assert_eq!(s.metallic, f32::from(albedo[3]) / 255.0);
    let half = |b: &[u8], i: usize| half::f16::from_le_bytes([b[2 * i], b[2 * i + 1]]).to_f32();
    let normal = texel("normal_roughness", 8);
    assert_eq!(s.normal, [0, 1, 2].map(|i| half(&normal, i)));
    assert_eq!(s.roughness, half(&normal, 3));
    let hdr = texel("hdr", 8);
    assert_eq!(s.hdr, [0, 1, 2].map(|i| half(&hdr, i)));
    let depth = texel("depth", 4);
    assert_eq!(s.depth, f32::from_le_bytes([depth[0], depth[1], depth[2], depth[3]]));
    assert!(s.depth > 0.0, "the probed pixel is on the demo's geometry");
    assert_eq!(s.output, <[u8; 4]>::try_from(texel("output", 4)).unwrap());
    assert!((s.normal.iter().map(|v| v * v).sum::<f32>().sqrt() - 1.0).abs() < 0.01, "a unit normal: {:?}", s.normal);
}

#[test]
fn the_split_shows_side_b_right_of_the_line_and_side_a_left_of_it() {
    let gpu = GpuTest::new();
    let mut renderer = Renderer::new(&gpu.ctx.device, &RendererDesc::headless(W, H)).unwrap();
    let meshes = upload_demo_meshes(&mut renderer).unwrap();
    let a = demo_scene_at(&meshes, 0.0);
    let mut b = a.clone();
    b.exposure *= 3.0;
    renderer.render_and_wait(&a).unwrap();
    let plain_a = renderer.read_target("output").unwrap();
    renderer.render_and_wait(&b).unwrap();
    let plain_b = renderer.read_target("output").unwrap();
    let x = 64;
    renderer.render_split_side(&b).unwrap();
    renderer.set_split(Some(x));
    let report = renderer.render_and_wait(&a).unwrap();
    assert!(report.gpu_ms("split").is_some());
    let split = renderer.read_target("output").unwrap();
    gpu.assert_no_validation_errors();
    let mut differing = 0;
    for yy in 0..H {
        for xx in 0..W {
            let expected = if xx < x { &plain_a } else { &plain_b };
            assert_eq!(px(&split, xx, yy), px(expected, xx, yy), "({xx}, {yy})");
            differing += usize::from(px(&plain_a, xx, yy) != px(&plain_b, xx, yy));
        }
    }
    assert!(differing > (W * H / 4) as usize, "the sides must differ for this to show anything");
}
