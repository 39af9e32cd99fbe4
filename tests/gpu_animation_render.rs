//! A skinned and a morphed model rendered mid-animation on the GPU (the deform pass feeding the
//! shadow, G-buffer and culling passes) and compared with the Khronos Sample Renderer's render
//! of the same pose, stored in `tests/data/gltf-ext/poses/` (its README says how each was made).
//! The scenario, HDR and tonemap are the fidelity table's (docs/fidelity.md, "Animation"); the
//! thresholds are the goals for it: <= -25 dB in the Render-Fidelity metric and a
//! silhouette IoU >= 0.99. The rest pose is checked to miss the same reference, so a deform
//! pass that did nothing could not pass.
//!
//! MorphStressTest at 7 s also checks looping: its "Pulse" clip (6.37 s, the last of three
//! writing the same weights) has ended and the Sample Renderer starts it again (`--loop`).

use piazza::app::scenario;
use piazza::compare::{rf_metric, silhouette::silhouette, RgbaImage};
use piazza::scene::scenario::Scenario;
use piazza::testing::data::data_file;
use piazza::testing::golden::{output_dir, save};
use piazza::testing::{render_scenario, GpuTest};

/// The most (least negative) score against the reference that passes.
const MAX_DB: f64 = -25.0;
const MIN_IOU: f64 = 0.99;
/// Rendered this many times larger and shrunk as the reference was (Lanczos3 on premultiplied
/// alpha), as `scripts/fidelity.py` renders (`--supersample 3`): the reference is a 1536-px
/// render shrunk to 512, so a render at 512 px differs from it mostly in its aliased edges
/// (about 4 dB on MorphStressTest's thin outlines).
const SUPERSAMPLE: u32 = 3;

/// `model` at `time` (`None`: the rest pose, no clip playing) framed by its scenario, lit by the
/// fidelity table's HDR, at `width` x `height` (rendered [`SUPERSAMPLE`] times larger).
fn render_pose(model: &str, time: Option<f64>, width: u32, height: u32) -> RgbaImage {
    let mut scenario = Scenario::load(&data_file(format!("gltf-ext/scenarios/khronos-{model}.json")))
        .unwrap_or_else(|e| panic!("{e}"));
    scenario.lighting = Some(data_file("gltf/env/aircraft_workshop_01_1k.hdr"));
    let path = data_file(format!("gltf-ext/models/{model}/glTF/{model}.gltf"));
    let (mut scene, assets) =
        scenario::load_scene(&path, &scenario, time.unwrap_or(0.0)).unwrap_or_else(|e| panic!("{e:#}"));
    match time {
        Some(_) => scene.set_animation_looping(true),
        None => scene.choose_clips("none").unwrap_or_else(|e| panic!("{e}")),
    }
    render_scenario(&GpuTest::for_goldens(), &scenario, &scene, &assets, (width, height), SUPERSAMPLE)
}

fn pose_matches_the_sample_renderer(model: &str, time: f64) {
    let name = format!("{model}.t{time}");
    let reference =
        RgbaImage::load_png(&data_file(format!("gltf-ext/poses/{name}.png"))).unwrap_or_else(|e| panic!("{e}"));
    let (w, h) = (reference.width, reference.height);
    let actual = render_pose(model, Some(time), w, h);
    let actual_path = output_dir().join(format!("pose_{name}.actual.png"));
    let _ = save(&actual_path, w, h, &actual.data);
    let score = rf_metric::score(&actual, &reference).unwrap_or_else(|e| panic!("{e}")).db();
    let iou = silhouette(&actual, &reference).iou;
    piazza::testing::report(&format!("pose {name}: {score:.2} dB, IoU {iou:.4} against the Sample Renderer"));
    assert!(
        score <= MAX_DB,
        "{name}: {score:.2} dB against the Sample Renderer (at most {MAX_DB}); actual: {}",
        actual_path.display()
    );
    assert!(iou >= MIN_IOU, "{name}: silhouette IoU {iou:.4} (at least {MIN_IOU}); actual: {}", actual_path.display());

    let rest = render_pose(model, None, w, h);
    let rest_iou = silhouette(&rest, &reference).iou;
    assert!(rest_iou < MIN_IOU, "{name}: the rest pose passes too (IoU {rest_iou:.4}): the test cannot tell the pose");
}

#[test]
fn skinned_simple_skin_matches_the_sample_renderer_mid_bend() {
    pose_matches_the_sample_renderer("SimpleSkin", 1.25);
}

#[test]
fn morphed_morph_stress_test_matches_the_sample_renderer_with_its_clips_looping() {
    pose_matches_the_sample_renderer("MorphStressTest", 7.0);
}
