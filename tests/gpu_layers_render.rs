//! The glTF PBR-extension models rendered on the GPU and compared with the Khronos Sample
//! Renderer's render of the same scenario under the same HDR, stored at 256 px in
//! `tests/data/gltf-ext/layers/` (its README says how each was made). Each model is also
//! rendered with its extensions stripped (plain metallic-roughness, what piazza drew before
//! issue 33), which must score clearly worse: a layered pass that did nothing could not pass.
//! The full-size scores are docs/fidelity.md's ("PBR extensions").

use piazza::app::scenario;
use piazza::assets::material_layers::MaterialLayers;
use piazza::compare::{rf_metric, silhouette::silhouette, RgbaImage};
use piazza::scene::scenario::Scenario;
use piazza::testing::data::data_file;
use piazza::testing::golden::{output_dir, save};
use piazza::testing::{render_scenario, GpuTest};

/// Rendered this many times larger and shrunk as the reference was (Lanczos3, premultiplied).
const SUPERSAMPLE: u32 = 2;
/// At 256 px the thin label boxes of the test models are a few pixels tall, so their edges
/// weigh more than at the table's 512 px (where every IoU is >= 0.9955).
const MIN_IOU: f64 = 0.95;

/// `model` framed by its scenario at the reference's size; `strip` drops every material's layers.
fn render(model: &str, width: u32, height: u32, strip: bool) -> RgbaImage {
    let scenario_path = data_file(format!("gltf-ext/scenarios/khronos-{model}.json"));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&scenario_path).expect("the scenario")).expect("scenario JSON");
    let model_path = data_file(format!("gltf-ext/{}", json["pack_model"].as_str().expect("pack_model")));
    let mut scenario = Scenario::load(&scenario_path).unwrap_or_else(|e| panic!("{e}"));
    scenario.lighting = Some(data_file("gltf/env/aircraft_workshop_01_1k.hdr"));
    let (scene, mut assets) = scenario::load_scene(&model_path, &scenario, 0.0).unwrap_or_else(|e| panic!("{e:#}"));
    if strip {
        let handles: Vec<_> = assets.materials().map(|(h, _)| h).collect();
        for h in handles {
            assets.material_mut(h).layers = MaterialLayers::default();
        }
    }
    render_scenario(&GpuTest::new(), &scenario, &scene, &assets, (width, height), SUPERSAMPLE)
}

/// Renders `model`, scores it against the reference (at most `max_db`) and checks the stripped
/// render scores at least `min_gain` dB worse.
fn matches_the_sample_renderer(model: &str, (max_db, min_gain): (f64, f64)) {
    let reference =
        RgbaImage::load_png(&data_file(format!("gltf-ext/layers/{model}.png"))).unwrap_or_else(|e| panic!("{e}"));
    let (w, h) = (reference.width, reference.height);
    let actual = render(model, w, h, false);
    let actual_path = output_dir().join(format!("layers_{model}.actual.png"));
    let _ = save(&actual_path, w, h, &actual.data);
    let score = rf_metric::score(&actual, &reference).unwrap_or_else(|e| panic!("{e}")).db();
    let iou = silhouette(&actual, &reference).iou;
    let plain = render(model, w, h, true);
    let plain_score = rf_metric::score(&plain, &reference).unwrap_or_else(|e| panic!("{e}")).db();
    piazza::testing::report(&format!(
        "layers {model}: {score:.2} dB (without its extensions {plain_score:.2} dB), IoU {iou:.4} against the Sample Renderer"
    ));
    assert!(
        score <= max_db,
        "{model}: {score:.2} dB against the Sample Renderer (at most {max_db}); actual: {}",
        actual_path.display()
    );
    assert!(iou >= MIN_IOU, "{model}: silhouette IoU {iou:.4} (at least {MIN_IOU}); actual: {}", actual_path.display());
    assert!(
        score <= plain_score - min_gain,
        "{model}: {score:.2} dB is not {min_gain} dB better than the same model without its extensions ({plain_score:.2} dB)"
    );
}

#[test]
fn clearcoat_matches_the_sample_renderer() {
    matches_the_sample_renderer("ClearCoatTest", BOUNDS[0]);
}

#[test]
fn sheen_matches_the_sample_renderer() {
    matches_the_sample_renderer("SheenCloth", BOUNDS[1]);
}

#[test]
fn specular_matches_the_sample_renderer() {
    matches_the_sample_renderer("SpecularTest", BOUNDS[2]);
}

#[test]
fn transmission_matches_the_sample_renderer() {
    matches_the_sample_renderer("TransmissionTest", BOUNDS[3]);
}

#[test]
fn transmission_roughness_and_ior_match_the_sample_renderer() {
    matches_the_sample_renderer("TransmissionRoughnessTest", BOUNDS[4]);
}

#[test]
fn volume_attenuation_matches_the_sample_renderer() {
    matches_the_sample_renderer("AttenuationTest", BOUNDS[5]);
}

#[test]
fn iridescence_matches_the_sample_renderer() {
    matches_the_sample_renderer("IridescenceSuzanne", BOUNDS[6]);
}

#[test]
fn anisotropy_matches_the_sample_renderer() {
    matches_the_sample_renderer("AnisotropyStrengthTest", BOUNDS[7]);
}

/// Per test above: the most (least negative) score that passes, the score measured at 256 px on
/// lavapipe when the test was written plus 1 dB of headroom (for other drivers and small shader
/// changes); and the least gain over the stripped render, half the measured one (clearcoat is
/// a thin highlight over the base, so it moves the score least: 0.75 dB measured).
const BOUNDS: [(f64, f64); 8] = [
    (-19.5, 0.35), // ClearCoatTest: -20.56 dB, stripped -19.81
    (-21.4, 1.0),  // SheenCloth: -22.45 (with the Charlie cube; -21.83 with GGX's), stripped -19.70
    (-22.3, 3.4),  // SpecularTest: -23.31, stripped -16.53
    (-25.8, 4.7),  // TransmissionTest: -26.88, stripped -16.68
    (-24.7, 3.6),  // TransmissionRoughnessTest: -25.77, stripped -17.01
    (-23.5, 6.0),  // AttenuationTest: -24.50, stripped -11.43
    (-25.3, 2.9),  // IridescenceSuzanne: -26.31, stripped -13.05
    (-22.1, 3.5),  // AnisotropyStrengthTest: -23.14, stripped -15.97
];
