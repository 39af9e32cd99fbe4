//! Temporal anti-aliasing and upscaling (`render::passes::taa`), measured against the frame it
//! approximates: the same frame rendered at 4x4 the pixels without anti-aliasing and box-filtered
//! down (`render --supersample 4 --post none`), by FLIP, as the issue's goals are stated:
//! - a still view of thin geometry converges to at most half the FLIP of no anti-aliasing;
//! - under a moving camera and moving objects it stays under 0.8x (ghosting or smearing fails);
//! - upscaled from half the resolution per axis it is no further than native without AA.
//!
//! And, on a renderer driven frame by frame: a moving object's edge lands where the reference
//! puts it, the background it uncovers shows no trace of it, and a camera cut or a resize
//! starts the history again. Every render runs with the validation layer.

use piazza::app::headless::{load_scene, render_headless, HeadlessDesc};
use piazza::app::overrides::Overrides;
use piazza::compare::{compare, resize::box_resolve_linear, RgbaImage};
use piazza::render::scene_upload::SceneGpu;
use piazza::render::{RenderScene, Renderer, RendererDesc};
use piazza::scene::AntiAliasing;
use piazza::testing::data::data_file;
use piazza::testing::GpuTest;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The FLIP renders take every core lavapipe has; one at a time.
static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

const SIZE: (u32, u32) = (320, 180);
const SUPERSAMPLE: u32 = 4;

fn scene(name: &str) -> PathBuf {
    let path = data_file(format!("scenes/{name}"));
    assert!(path.exists(), "test scene {} is missing", path.display());
    path
}

/// `piazza render SCENE --post none --aa AA --time T [--render-scale S]`, at `size`.
fn render(path: &Path, size: (u32, u32), aa: AntiAliasing, time: f64, render_scale: f32) -> RgbaImage {
    let desc = HeadlessDesc {
        time,
        render_scale,
        overrides: Overrides { post: Some(Vec::new()), anti_aliasing: Some(aa), ..Overrides::default() },
        ..HeadlessDesc::new(path, size)
    };
    let result = render_headless(&desc).unwrap_or_else(|e| panic!("rendering {}: {e:#}", path.display()));
    let counts = result.validation.as_ref().expect("validation was asked for");
    assert_eq!(counts.errors(), 0, "validation errors:\n{}", counts.error_report());
    RgbaImage::new(result.image.width, result.image.height, result.image.to_srgb8()).unwrap()
}

/// The reference: 4x4 samples a pixel, no anti-aliasing, each pixel the mean of its samples.
fn reference(path: &Path, time: f64) -> RgbaImage {
    let big = render(path, (SIZE.0 * SUPERSAMPLE, SIZE.1 * SUPERSAMPLE), AntiAliasing::None, time, 1.0);
    box_resolve_linear(&big, SUPERSAMPLE)
}

fn flip(candidate: &RgbaImage, reference: &RgbaImage) -> f32 {
    compare(candidate, reference).unwrap().0.flip_mean
}

#[test]
fn a_still_view_of_thin_bars_converges_to_at_most_half_the_error_of_no_anti_aliasing() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let path = scene("thin_bars.jsonc");
    let reference = reference(&path, 0.0);
    let none = flip(&render(&path, SIZE, AntiAliasing::None, 0.0, 1.0), &reference);
    let fxaa = flip(&render(&path, SIZE, AntiAliasing::Fxaa, 0.0, 1.0), &reference);
    let taa = flip(&render(&path, SIZE, AntiAliasing::Taa, 0.0, 1.0), &reference);
    piazza::testing::report(&format!("thin bars, still: FLIP none {none:.4}, fxaa {fxaa:.4}, taa {taa:.4}"));
    assert!(taa <= 0.5 * none, "TAA {taa:.4} is not under half of no anti-aliasing's {none:.4}");
    assert!(taa < fxaa, "TAA {taa:.4} is not under FXAA's {fxaa:.4}");
}

#[test]
fn a_moving_camera_and_a_moving_block_stay_under_four_fifths_of_the_error_of_no_anti_aliasing() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let path = scene("thin_bars_moving.jsonc");
    let time = 2.0;
    let reference = reference(&path, time);
    let none = flip(&render(&path, SIZE, AntiAliasing::None, time, 1.0), &reference);
    let taa = flip(&render(&path, SIZE, AntiAliasing::Taa, time, 1.0), &reference);
    piazza::testing::report(&format!("thin bars, moving: FLIP none {none:.4}, taa {taa:.4}"));
    assert!(taa <= 0.8 * none, "TAA {taa:.4} is over 0.8x no anti-aliasing's {none:.4}: ghosting or smearing");
}

#[test]
fn upscaled_from_half_the_resolution_it_is_no_further_from_the_reference_than_native_without_anti_aliasing() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let path = scene("thin_bars.jsonc");
    let reference = reference(&path, 0.0);
    let native = flip(&render(&path, SIZE, AntiAliasing::None, 0.0, 1.0), &reference);
    let half = render(&path, SIZE, AntiAliasing::Taa, 0.0, 0.5);
    assert_eq!((half.width, half.height), SIZE, "TAA upscales to the output size");
    let upscaled = flip(&half, &reference);
    piazza::testing::report(&format!("thin bars, TAAU at 0.5: FLIP {upscaled:.4}, native without AA {native:.4}"));
    assert!(upscaled <= native, "TAAU at 0.5 {upscaled:.4} is further than native without AA {native:.4}");
}

// ---- Frame by frame: reprojection, disocclusion, cut and resize ----

const W: u32 = 160;
const H: u32 = 90;

/// A dark, warm wall facing the camera, a bright block in front of it, and behind the camera a blue
/// wall with slanted white stripes (seen after the camera turns round). Lit by ambient light alone, so each surface is flat.
const MOVING_BLOCK: &str = r#"{"name": "taa-moving-block",
  "environment": {"sky_color": [0, 0, 0], "ambient": {"color": [1, 1, 1], "intensity": 1.0}},
  "tonemap": {"operator": "aces", "exposure": 1.0},
  "settings": {"ssao": {"enabled": false}},
  "materials": {"dark": {"albedo": [0.1, 0.07, 0.05], "roughness": 1}, "bright": {"albedo": [0.9, 0.8, 0.6], "roughness": 1},
                "blue": {"albedo": [0.05, 0.1, 0.8], "roughness": 1}, "white": {"albedo": [0.8, 0.8, 0.8], "roughness": 1}},
  "objects": [
    {"name": "camera", "position": [0, 0, 5], "look_at": [0, 0, 0], "camera": {"fov": 50}},
    {"name": "wall", "position": [0, 0, -1], "scale": [20, 20, 0.1], "mesh": "builtin:cube", "material": "dark"},
    {"name": "behind", "position": [0, 0, 12], "scale": [20, 20, 0.1], "mesh": "builtin:cube", "material": "blue"},
    {"name": "stripe_0", "position": [-3.6, 0, 11.9], "rotation": [0, 0, 4], "scale": [0.25, 20, 0.1], "mesh": "builtin:cube", "material": "white"},
    {"name": "stripe_1", "position": [-2.4, 0, 11.9], "rotation": [0, 0, 4], "scale": [0.25, 20, 0.1], "mesh": "builtin:cube", "material": "white"},
    {"name": "stripe_2", "position": [-1.2, 0, 11.9], "rotation": [0, 0, 4], "scale": [0.25, 20, 0.1], "mesh": "builtin:cube", "material": "white"},
    {"name": "stripe_3", "position": [0.0, 0, 11.9], "rotation": [0, 0, 4], "scale": [0.25, 20, 0.1], "mesh": "builtin:cube", "material": "white"},
    {"name": "stripe_4", "position": [1.2, 0, 11.9], "rotation": [0, 0, 4], "scale": [0.25, 20, 0.1], "mesh": "builtin:cube", "material": "white"},
    {"name": "stripe_5", "position": [2.4, 0, 11.9], "rotation": [0, 0, 4], "scale": [0.25, 20, 0.1], "mesh": "builtin:cube", "material": "white"},
    {"name": "stripe_6", "position": [3.6, 0, 11.9], "rotation": [0, 0, 4], "scale": [0.25, 20, 0.1], "mesh": "builtin:cube", "material": "white"},
    {"name": "block", "position": [0, 0, 0], "scale": [1, 1.5, 1], "mesh": "builtin:cube", "material": "bright"}
  ]}"#;

struct Frames {
    frame: RenderScene,
    block: usize,
    block_rest: glam::Mat4,
}

fn moving_block(renderer: &mut Renderer) -> (Frames, SceneGpu) {
    let dir = std::env::temp_dir().join(format!("piazza-taa-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("moving-block.jsonc");
    std::fs::write(&path, MOVING_BLOCK).unwrap();
    let (scene, assets) = load_scene(&path, None, 0.0).unwrap();
    let gpu = SceneGpu::upload(renderer, &assets, &scene).unwrap();
    let mut frame = gpu.frame(&scene, &assets);
    frame.post.clear();
    // The block is the scene's last object (the camera is not drawn).
    let block = frame.objects.len() - 1;
    let block_rest = frame.objects[block].world;
    frame.object_changes = None; // the tests move objects themselves
    (Frames { frame, block, block_rest }, gpu)
}

impl Frames {
    /// The frame with the block `x` units right of its rest position.
    fn at(&self, x: f32, taa: bool) -> RenderScene {
        let mut frame = self.frame.clone();
        frame.objects[self.block].world = glam::Mat4::from_translation(glam::Vec3::new(x, 0.0, 0.0)) * self.block_rest;
        frame.taa = taa;
        frame
    }
}

fn renderer(gpu: &GpuTest, w: u32, h: u32) -> Renderer {
    Renderer::new(&gpu.ctx.device, &RendererDesc { frames_in_flight: 1, ..RendererDesc::headless(w, h) }).unwrap()
}

fn output(renderer: &mut Renderer) -> RgbaImage {
    let pixels = renderer.read_target("output").unwrap();
    RgbaImage::new(pixels.width, pixels.height, pixels.to_srgb8()).unwrap()
}

fn luma(p: [u8; 4]) -> f32 {
    (0.2126 * f32::from(p[0]) + 0.7152 * f32::from(p[1]) + 0.0722 * f32::from(p[2])) / 255.0
}

/// Where along row `y` luminance first rises through halfway between `dark` and `bright`, from
/// the left, to a fraction of a pixel (linear between the two pixels either side).
fn rising_edge(img: &RgbaImage, y: u32, dark: f32, bright: f32) -> Option<f32> {
    let half = 0.5 * (dark + bright);
    (1..img.width).find_map(|x| {
        let (a, b) = (luma(img.pixel(x - 1, y)), luma(img.pixel(x, y)));
        (a < half && b >= half).then(|| x as f32 - 1.0 + (half - a) / (b - a) + 0.5)
    })
}

/// The block moving right by `speed` units a frame; the TAA frame after `frames` of them
/// (rendered at `render_scale` of the output per axis) and the supersampled reference of the same
/// last frame.
fn moving_block_frames(gpu: &GpuTest, speed: f32, frames: usize, render_scale: f32) -> (RgbaImage, RgbaImage) {
    let mut taa = renderer(gpu, W, H);
    taa.set_render_scale(render_scale);
    let (scene, _gpu_scene) = moving_block(&mut taa);
    let start = -1.5;
    for k in 0..frames {
        let report = taa.render_and_wait(&scene.at(start + speed * k as f32, true)).unwrap();
        // Upscaling sums each input texel's neighbourhood up first; at the native size TAA
        // fetches it itself.
        let summarised = report.passes.iter().any(|p| p.name == "post/taa_neighbourhood");
        assert_eq!(summarised, render_scale < 1.0, "post/taa_neighbourhood at render scale {render_scale}");
    }
    let last_x = start + speed * (frames - 1) as f32;
    let candidate = output(&mut taa);
    let mut big = renderer(gpu, W * SUPERSAMPLE, H * SUPERSAMPLE);
    let (big_scene, _big_gpu) = moving_block(&mut big);
    big.render_and_wait(&big_scene.at(last_x, false)).unwrap();
    let reference = box_resolve_linear(&output(&mut big), SUPERSAMPLE);
    gpu.assert_no_validation_errors();
    (candidate, reference)
}

#[test]
fn a_moving_objects_edges_land_where_the_reference_puts_them_and_what_it_uncovers_shows_no_trace_of_it() {
    moving_edges_and_uncovered_wall(1.0, 0.5, 0.05);
}

/// The same, upscaled from half the resolution per axis: the neighbourhood and the velocity that
/// reprojects the history are then the input texel's (summed up by `post/taa_neighbourhood`),
/// shared by the 2x2 output pixels that take their sample from it, so the edge may stand up to
/// half an input texel (an output pixel) off. Measured: 0.95 px, FLIP 0.0076, the same as when
/// the output pass fetched the neighbourhood itself.
#[test]
fn upscaled_from_half_the_resolution_a_moving_objects_edges_still_land_where_the_reference_puts_them() {
    moving_edges_and_uncovered_wall(0.5, 1.0, 0.02);
}

/// The moving block's trailing edge within `max_edge_px` of the reference's, the wall it uncovered
/// free of it, and the frame within `max_flip` of the reference.
fn moving_edges_and_uncovered_wall(render_scale: f32, max_edge_px: f32, max_flip: f32) {
    let gpu = GpuTest::new();
    // 0.06 units a frame is about 1.3 pixels at this distance: the history must move with it.
    let (candidate, reference) = moving_block_frames(&gpu, 0.06, 40, render_scale);
    let y = H / 2;
    let row: Vec<f32> = (0..W).map(|x| luma(reference.pixel(x, y))).collect();
    let dark = row.iter().copied().fold(f32::MAX, f32::min);
    let bright = row.iter().copied().fold(f32::MIN, f32::max);
    assert!(bright - dark > 0.3, "the block does not stand out from the wall: {dark} vs {bright}");
    let want = rising_edge(&reference, y, dark, bright).expect("the reference has the block's left edge");
    let got = rising_edge(&candidate, y, dark, bright).expect("TAA's frame has the block's left edge");
    piazza::testing::report(&format!(
        "moving block at render scale {render_scale}: left edge at {got:.2} px, reference {want:.2} px"
    ));
    assert!((got - want).abs() <= max_edge_px, "the trailing edge is at {got:.2} px, the reference's at {want:.2}");
    // The wall the block uncovered in its last ten frames (left of its edge): the wall's
    // luminance, as the reference has it there, not a smear of the block.
    let (from, to) = ((want - 14.0).max(0.0) as u32, (want - 1.5) as u32);
    for x in from..to {
        for y in [H / 2 - 10, H / 2, H / 2 + 10] {
            let (c, r) = (luma(candidate.pixel(x, y)), luma(reference.pixel(x, y)));
            assert!(
                (c - r).abs() <= 0.04,
                "uncovered wall at ({x}, {y}): luminance {c:.3}, the reference's {r:.3} (a ghost of the block)"
            );
        }
    }
    // And the whole frame is near the reference (the block's leading edge included).
    let error = flip(&candidate, &reference);
    piazza::testing::report(&format!("moving block at render scale {render_scale}: FLIP {error:.4}"));
    assert!(error < max_flip, "FLIP {error:.4} against the reference");
}

/// The fraction of the output's pixels redder than they are blue: the dark wall and the
/// block are warm, the wall behind the camera is blue.
fn warm_fraction(img: &RgbaImage) -> f32 {
    let warm = (0..img.height)
        .flat_map(|y| (0..img.width).map(move |x| (x, y)))
        .filter(|&(x, y)| {
            let p = img.pixel(x, y);
            p[0] > p[2]
        })
        .count();
    warm as f32 / (img.width * img.height) as f32
}

fn turned_round(frame: &RenderScene) -> RenderScene {
    let mut f = frame.clone();
    f.camera.world *= glam::Mat4::from_rotation_y(std::f32::consts::PI); // about its own up axis
    f
}

/// Renders 20 frames of `before`, then `start_again` (a cut or a resize), then `after`; returns
/// that last frame.
fn after_history_of(
    gpu: &GpuTest,
    before: impl Fn(&Frames) -> RenderScene,
    start_again: impl Fn(&mut Renderer),
    after: impl Fn(&Frames) -> RenderScene,
) -> RgbaImage {
    let mut r = renderer(gpu, W, H);
    let (scene, _gpu_scene) = moving_block(&mut r);
    for _ in 0..20 {
        r.render_and_wait(&before(&scene)).unwrap();
    }
    start_again(&mut r);
    r.render_and_wait(&after(&scene)).unwrap();
    let image = output(&mut r);
    gpu.assert_no_validation_errors();
    image
}

fn front(scene: &Frames) -> RenderScene {
    scene.at(0.0, true)
}

fn back(scene: &Frames) -> RenderScene {
    turned_round(&scene.at(0.0, true))
}

#[test]
fn a_camera_cut_and_a_resize_start_the_history_again() {
    let gpu = GpuTest::new();
    // The first frame after a cut is that frame alone: the same, byte for byte, whatever the
    // history held, here 20 frames of the other view (the dark wall and the block) or 20 of the
    // same striped wall behind the camera. Kept, the first would show through at the stripes'
    // edges (where the neighbourhood spans both colours, so clipping keeps it) and the second
    // would be the converged history, not one jittered frame.
    let cut = |r: &mut Renderer| r.cut();
    let from_front = after_history_of(&gpu, front, cut, back);
    let from_back = after_history_of(&gpu, back, cut, back);
    assert_eq!(warm_fraction(&from_front), 0.0, "the view before the cut shows through");
    let differing = from_front.data.chunks(4).zip(from_back.data.chunks(4)).filter(|(a, b)| a != b).count();
    assert_eq!(differing, 0, "after a cut, {differing} pixels depend on the history before it");

    // The same through a resize (the history is at the output size, so it starts again).
    let size = ash::vk::Extent2D { width: W + 32, height: H + 18 };
    let resize = |r: &mut Renderer| r.resize(size).unwrap();
    let from_front = after_history_of(&gpu, front, resize, back);
    let from_back = after_history_of(&gpu, back, resize, back);
    assert_eq!((from_front.width, from_front.height), (size.width, size.height));
    assert_eq!(warm_fraction(&from_front), 0.0, "the view before the resize shows through");
    let differing = from_front.data.chunks(4).zip(from_back.data.chunks(4)).filter(|(a, b)| a != b).count();
    assert_eq!(differing, 0, "after a resize, {differing} pixels depend on the history before it");
}

#[test]
fn without_a_cut_the_history_of_the_same_view_is_kept() {
    // The control for the test above: the same two renderers, told nothing between the frames,
    // do differ (the one that saw the striped wall 20 times has converged), so the comparison
    // there can fail.
    let gpu = GpuTest::new();
    let nothing = |_: &mut Renderer| {};
    let from_front = after_history_of(&gpu, front, nothing, back);
    let from_back = after_history_of(&gpu, back, nothing, back);
    let differing = from_front.data.chunks(4).zip(from_back.data.chunks(4)).filter(|(a, b)| a != b).count();
    assert!(differing > 100, "only {differing} pixels differ: the comparison cannot see a kept history");
}
