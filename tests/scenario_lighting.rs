//! How `render --scenario` lights a model (CPU only, no GPU): the scenario's HDR becomes the
//! environment map at the Sample Viewer's settings, a bare model gets no default sun or post
//! effects, the tonemap is ACES Hill with the exposure boost, and a missing HDR is an error
//! naming the scenario and the file.

use piazza::app::scenario::{load_scene, SAMPLE_VIEWER_ENVIRONMENT_ROTATION};
use piazza::scene::environment::{Background, TonemapOperator};
use piazza::scene::scenario::Scenario;
use std::path::{Path, PathBuf};

/// A triangle model, a 4 x 2 flat Radiance HDR (widths under 8 are stored unencoded) and a
/// scenario naming `lighting`, in a folder of their own.
fn setup(name: &str, lighting: &str) -> (PathBuf, PathBuf, PathBuf) {
    let dir = std::env::temp_dir().join(format!("piazza-scenario-lighting-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let model = dir.join("tri.obj");
    std::fs::write(&model, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let mut hdr = b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 2 +X 4\n".to_vec();
    // RGBE (64, 96, 128, 129): (0.5, 0.75, 1.0) for every texel.
    hdr.extend([64u8, 96, 128, 129].repeat(8));
    std::fs::write(dir.join("sky.hdr"), hdr).unwrap();
    let scenario = dir.join("scenario.json");
    std::fs::write(
        &scenario,
        format!(
            r#"{{ "lighting": "{lighting}", "dimensions": {{ "width": 64, "height": 64 }}, "renderSkybox": false }}"#
        ),
    )
    .unwrap();
    (dir, model, scenario)
}

#[test]
fn a_scenario_lights_a_bare_model_with_its_hdr_alone() {
    let (dir, model, scenario_path) = setup("ok", "sky.hdr");
    let scenario = Scenario::load(&scenario_path).unwrap_or_else(|e| panic!("{e}"));
    let (scene, _assets) = load_scene(&model, &scenario, 0.0).unwrap_or_else(|e| panic!("{e:#}"));
    let env = &scene.environment;
    assert_eq!(env.map.as_deref(), Some(dir.join("sky.hdr").as_path()));
    assert_eq!(
        (env.intensity, env.rotation, env.background),
        (1.0, SAMPLE_VIEWER_ENVIRONMENT_ROTATION, Background::Map)
    );
    let map = scene.environment_map.as_ref().expect("the HDR is decoded at load");
    assert_eq!((map.width, map.height), (4, 2));
    let texel = map.texels[0];
    assert!((texel[0] - 0.5).abs() < 1e-6 && (texel[2] - 1.0).abs() < 1e-6, "decoded radiance {texel:?}");
    assert_eq!(scene.lights().count(), 0, "no default sun: the Sample Viewer adds none with an environment");
    assert!(scene.post.is_empty(), "no post effects");
    assert_eq!((scene.tonemap.operator, scene.tonemap.exposure), (TonemapOperator::AcesHillExposureBoost, 1.0));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_missing_hdr_is_an_error_naming_the_scenario_and_the_file() {
    let (dir, model, scenario_path) = setup("missing", "nowhere.hdr");
    let scenario = Scenario::load(&scenario_path).unwrap_or_else(|e| panic!("{e}"));
    let error = match load_scene(&model, &scenario, 0.0) {
        Ok(_) => panic!("a scenario whose HDR is missing loaded"),
        Err(e) => format!("{e:#}"),
    };
    let names = |p: &Path| error.contains(&p.display().to_string());
    assert!(names(&scenario_path) && names(&dir.join("nowhere.hdr")), "{error}");
    std::fs::remove_dir_all(&dir).ok();
}
