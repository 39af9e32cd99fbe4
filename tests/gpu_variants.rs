//! The KHR_materials_variants shoe rendered under each of its variants on the GPU and compared
//! with the Khronos Sample Renderer's render of that variant, stored in
//! `tests/data/gltf-ext/variants/` (its README says how each was made). The scenario, HDR and
//! supersampling are the fidelity table's (`scripts/fidelity.py`). Each render must score
//! within [`MAX_DB`] of its own variant's reference and far from the others' (so a loader that
//! ignored the variant, drawing the default everywhere, fails on beach and street), and the
//! variants must differ from each other where their materials do.

use piazza::app::scenario;
use piazza::compare::{rf_metric, RgbaImage};
use piazza::scene::scenario::Scenario;
use piazza::testing::data::data_file;
use piazza::testing::golden::{output_dir, save};
use piazza::testing::{render_scenario, GpuTest};

const VARIANTS: [&str; 3] = ["midnight", "beach", "street"];
/// The most (least negative) score against the variant's own reference that passes. Measured
/// on lavapipe: midnight -23.2, beach -21.7, street -26.2 dB; the line leaves 1.7 dB of margin.
const MAX_DB: f64 = -20.0;
/// The least (most negative) score against another variant's reference a render may reach:
/// measured -8.0 to -11.5 dB, so a render this close to another variant drew the wrong one.
const OTHER_VARIANT_MIN_DB: f64 = -15.0;
/// As `scripts/fidelity.py` renders: 3x the reference's size, shrunk as it was (Lanczos3 on
/// premultiplied alpha).
const SUPERSAMPLE: u32 = 3;

/// The shoe under `variant` (`default`: its own materials) framed by its scenario, lit by the
/// fidelity table's HDR, at `width` x `height`.
fn render_variant(variant: &str, width: u32, height: u32) -> RgbaImage {
    let mut scenario = Scenario::load(&data_file("gltf-ext/scenarios/khronos-MaterialsVariantsShoe.json"))
        .unwrap_or_else(|e| panic!("{e}"));
    scenario.lighting = Some(data_file("gltf/env/aircraft_workshop_01_1k.hdr"));
    let path = data_file("gltf-ext/models/MaterialsVariantsShoe/glTF/MaterialsVariantsShoe.gltf");
    let (mut scene, assets) = scenario::load_scene(&path, &scenario, 0.0).unwrap_or_else(|e| panic!("{e:#}"));
    scene.choose_variant(variant).unwrap_or_else(|e| panic!("{e}"));
    render_scenario(&GpuTest::for_goldens(), &scenario, &scene, &assets, (width, height), SUPERSAMPLE)
}

fn reference(variant: &str) -> RgbaImage {
    let path = data_file(format!("gltf-ext/variants/MaterialsVariantsShoe.{variant}.png"));
    RgbaImage::load_png(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn db(a: &RgbaImage, b: &RgbaImage) -> f64 {
    rf_metric::score(a, b).unwrap_or_else(|e| panic!("{e}")).db()
}

#[test]
fn each_shoe_variant_matches_the_sample_renderers_render_of_it() {
    let references: Vec<RgbaImage> = VARIANTS.iter().map(|v| reference(v)).collect();
    let (w, h) = (references[0].width, references[0].height);
    let renders: Vec<RgbaImage> = VARIANTS.iter().map(|v| render_variant(v, w, h)).collect();
    for (i, (variant, actual)) in VARIANTS.iter().zip(&renders).enumerate() {
        let actual_path = output_dir().join(format!("variant_{variant}.actual.png"));
        let _ = save(&actual_path, w, h, &actual.data);
        let own = db(actual, &references[i]);
        let others: Vec<(&str, f64)> =
            VARIANTS.iter().zip(&references).filter(|(v, _)| *v != variant).map(|(v, r)| (*v, db(actual, r))).collect();
        piazza::testing::report(&format!(
            "variant {variant}: {own:.2} dB against the Sample Renderer's {variant}; against the others {}",
            others.iter().map(|(v, d)| format!("{v} {d:.2}")).collect::<Vec<_>>().join(", ")
        ));
        assert!(
            own <= MAX_DB,
            "{variant}: {own:.2} dB against the Sample Renderer (at most {MAX_DB}); actual: {}",
            actual_path.display()
        );
        for (other, d) in others {
            assert!(
                d > OTHER_VARIANT_MIN_DB,
                "{variant} scores {d:.2} dB against {other}'s reference: it looks like the wrong variant; actual: {}",
                actual_path.display()
            );
        }
    }
    // The variants differ from each other (each pair far apart), and midnight maps the shoe to
    // its own material, so it is the default's image exactly.
    for i in 0..VARIANTS.len() {
        for j in i + 1..VARIANTS.len() {
            let d = db(&renders[i], &renders[j]);
            assert!(d > OTHER_VARIANT_MIN_DB, "{} and {} render alike ({d:.2} dB)", VARIANTS[i], VARIANTS[j]);
        }
    }
    let default = render_variant("default", w, h);
    assert!(
        default.data == renders[0].data,
        "the default must be midnight's image: midnight maps the shoe's own material"
    );
}
