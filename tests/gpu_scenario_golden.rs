//! A Render-Fidelity scenario in CI: khronos-BoxTextured (a textured glTF, lit only by the HDR
//! environment, transparent background) rendered as `piazza render --scenario` renders it, at
//! 256 x 256 through [`GpuTest::for_goldens`] (validation on, lavapipe at the pinned vector
//! width), scored against `tests/golden/scenario_BoxTextured.png` in the generator's own metric
//! (`piazza compare`'s), and its silhouette against the official gltf-sample-viewer golden.
//! Reads `tests/data/gltf` (the model, its scenario, the environment and the official golden).
//! Bless on purpose with `PIAZZA_BLESS=1`.
//!
//! Tolerance ([`MAX_DB`]): the stored render is piazza's own on the same driver, so a rerun
//! scores minus infinity (bit-identical); -35 dB leaves room for a Mesa update's rounding while
//! anything that changes the look fails: the environment turned the wrong way (the bug this
//! branch fixed) scores about -12 dB, and the whole scenario set's median against the Sample
//! Renderer is -31 dB.

use piazza::app::scenario;
use piazza::compare::{resize::resize_premultiplied, rf_metric, silhouette::silhouette, RgbaImage};
use piazza::render::scene_upload::SceneGpu;
use piazza::scene::scenario::Scenario;
use piazza::testing::data::gltf_data;
use piazza::testing::golden::{golden_dir, output_dir, save};
use piazza::testing::GpuTest;
use std::path::Path;

const SIZE: u32 = 256;
const MODEL: &str = "BoxTextured";
const GOLDEN: &str = "scenario_BoxTextured";
/// The most (least negative) score against the stored render that passes.
const MAX_DB: f64 = -35.0;
/// The least silhouette IoU against the official golden (the goal).
const MIN_IOU: f64 = 0.99;

fn render_scenario(data: &Path) -> RgbaImage {
    let model = data.join(format!("models/{MODEL}/glTF-Binary/{MODEL}.glb"));
    let mut scenario =
        Scenario::load(&data.join(format!("scenarios/khronos-{MODEL}.json"))).unwrap_or_else(|e| panic!("{e}"));
    scenario.lighting = Some(data.join("env/aircraft_workshop_01_1k.hdr"));
    let (scene, assets) = scenario::load_scene(&model, &scenario, 0.0).unwrap_or_else(|e| panic!("{e:#}"));
    let gpu = GpuTest::for_goldens();
    let mut frame = gpu.render(SIZE, SIZE, |renderer| {
        let uploaded = SceneGpu::upload(renderer, &assets, &scene)?;
        let mut frame = uploaded.frame(&scene, &assets);
        scenario::apply(&scenario, &scene, &assets, (SIZE, SIZE), &mut frame);
        frame.shadows.map_size = 512;
        Ok(frame)
    });
    let pixels = frame.pixels("output");
    RgbaImage::new(pixels.width, pixels.height, pixels.to_srgb8()).expect("a whole RGBA image")
}

#[test]
fn box_textured_scenario_matches_its_stored_render_in_the_generators_metric() {
    let data = gltf_data();
    let actual = render_scenario(&data);
    let golden_path = golden_dir().join(format!("{GOLDEN}.png"));
    if std::env::var("PIAZZA_BLESS").is_ok_and(|v| v == "1") {
        save(&golden_path, actual.width, actual.height, &actual.data).unwrap_or_else(|e| panic!("blessing: {e}"));
        eprintln!("blessed {}", golden_path.display());
        return;
    }
    let actual_path = output_dir().join(format!("{GOLDEN}.actual.png"));
    let golden = RgbaImage::load_png(&golden_path).unwrap_or_else(|e| {
        let _ = save(&actual_path, actual.width, actual.height, &actual.data);
        panic!("{e}; the render is at {} (look at it; bless on purpose with PIAZZA_BLESS=1)", actual_path.display())
    });

    // Where nothing is drawn the background is transparent, as the generator's goldens are.
    assert_eq!(actual.pixel(0, 0)[3], 0, "the corner is background: alpha 0 without renderSkybox");
    assert_eq!(actual.pixel(SIZE / 2, SIZE / 2)[3], 255, "the box covers the centre");

    let score = rf_metric::score(&actual, &golden).unwrap_or_else(|e| panic!("{e}"));
    if score.db() > MAX_DB {
        let _ = save(&actual_path, actual.width, actual.height, &actual.data);
        let heat = piazza::compare::flip::flip_map(&golden, &actual).heat_map_rgba8();
        let diff_path = output_dir().join(format!("{GOLDEN}.flip.png"));
        let _ = save(&diff_path, actual.width, actual.height, &heat);
        panic!(
            "{GOLDEN}: {:.2} dB against {} (at most {MAX_DB} dB passes); actual: {}, FLIP heat map: {}",
            score.db(),
            golden_path.display(),
            actual_path.display(),
            diff_path.display()
        );
    }

    // Framing against the official golden (another HDR, so only the silhouette compares),
    // shrunk to this size as the thumbnails were made.
    let official = RgbaImage::load_png(&data.join(format!("goldens/{MODEL}/gltf-sample-viewer.png")))
        .unwrap_or_else(|e| panic!("{e}"));
    let official = resize_premultiplied(&official, SIZE, SIZE);
    let iou = silhouette(&actual, &official).iou;
    assert!(iou >= MIN_IOU, "silhouette IoU {iou:.4} against the official golden (at least {MIN_IOU})");
}
