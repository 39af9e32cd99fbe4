//! Render-Fidelity scenario mode on the GPU (validation on): the scenario's camera frames the
//! model where the maths says, and the background is transparent (alpha 0) where nothing is
//! drawn unless `renderSkybox`.

use piazza::app::headless::load_scene;
use piazza::app::scenario;
use piazza::compare::RgbaImage;
use piazza::render::scene_upload::SceneGpu;
use piazza::scene::scenario::Scenario;
use piazza::testing::GpuTest;
use std::path::{Path, PathBuf};

const SIZE: u32 = 96;

/// A unit cube at the origin, lit, in a scene file of its own.
fn cube_scene(dir: &Path) -> PathBuf {
    let file = dir.join("cube.jsonc");
    std::fs::write(
        &file,
        r#"{ "name": "cube",
             "environment": { "ambient": { "color": [1, 1, 1], "intensity": 0.3 } },
             "objects": [
               { "name": "sun", "rotation": [-30, 20, 0], "light": { "type": "directional", "intensity": 2 } },
               { "name": "cube", "mesh": "builtin:cube" } ] }"#,
    )
    .unwrap();
    file
}

fn scenario_file(dir: &Path, skybox: bool) -> PathBuf {
    let file = dir.join(format!("scenario-{skybox}.json"));
    std::fs::write(
        &file,
        format!(
            r#"{{ "dimensions": {{ "width": {SIZE}, "height": {SIZE} }}, "target": {{ "x": 0, "y": 0, "z": 0 }},
                 "orbit": {{ "theta": 0, "phi": 90, "radius": 3 }}, "verticalFoV": 45, "renderSkybox": {skybox} }}"#
        ),
    )
    .unwrap();
    file
}

fn render(gpu: &GpuTest, scene_file: &Path, scenario_path: &Path) -> RgbaImage {
    let scenario = Scenario::load(scenario_path).unwrap_or_else(|e| panic!("{e}"));
    let (scene, assets) = load_scene(scene_file, None, 0.0).unwrap_or_else(|e| panic!("{e}"));
    let mut frame = gpu.render(SIZE, SIZE, |renderer| {
        let uploaded = SceneGpu::upload(renderer, &assets, &scene)?;
        let mut frame = uploaded.frame(&scene, &assets);
        scenario::apply(&scenario, &scene, &assets, (SIZE, SIZE), &mut frame);
        frame.shadows.map_size = 512;
        Ok(frame)
    });
    let pixels = frame.pixels("output");
    RgbaImage::new(pixels.width, pixels.height, pixels.to_srgb8()).unwrap()
}

#[test]
fn scenario_camera_frames_the_cube_and_leaves_the_background_transparent() {
    let dir = std::env::temp_dir().join(format!("piazza-gpu-scenario-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let gpu = GpuTest::new();
    let img = render(&gpu, &cube_scene(&dir), &scenario_file(&dir, false));
    // Level at radius 3, the cube's front face (z = 0.5) is 2.5 away: its half-size 0.5 covers
    // 0.5 / (2.5 tan 22.5deg) = 0.4828 of the half-height, so it spans 46.3 of 96 pixels,
    // centred; the sides hide behind it.
    let span = SIZE as f64 * 0.5 / (2.5 * 22.5f64.to_radians().tan());
    let (mut min, mut max, mut covered) = ((u32::MAX, u32::MAX), (0, 0), 0usize);
    for y in 0..SIZE {
        for x in 0..SIZE {
            let a = img.pixel(x, y)[3];
            assert!(a == 0 || a == 255, "({x}, {y}): alpha {a} (only 0 or 1 without supersampling)");
            if a == 255 {
                covered += 1;
                min = (min.0.min(x), min.1.min(y));
                max = (max.0.max(x), max.1.max(y));
            }
        }
    }
    let (w, h) = ((max.0 - min.0 + 1) as f64, (max.1 - min.1 + 1) as f64);
    assert!((w - span).abs() <= 1.5 && (h - span).abs() <= 1.5, "cube spans {w} x {h} px, expected {span:.1}");
    let centre = ((min.0 + max.0) as f64 / 2.0, (min.1 + max.1) as f64 / 2.0);
    let mid = (SIZE as f64 - 1.0) / 2.0;
    assert!((centre.0 - mid).abs() <= 1.0 && (centre.1 - mid).abs() <= 1.0, "cube centred at {centre:?}");
    assert!(
        (covered as f64 - span * span).abs() < 2.0 * 2.0 * span,
        "{covered} px covered, about {:.0} expected",
        span * span
    );
    assert!(img.pixel(SIZE / 2, SIZE / 2)[..3].iter().any(|&c| c > 20), "the lit cube is not black");

    // With renderSkybox the background is drawn and opaque.
    let sky = render(&gpu, &cube_scene(&dir), &scenario_file(&dir, true));
    assert_eq!(sky.pixel(0, 0)[3], 255, "renderSkybox: the background is opaque");
    std::fs::remove_dir_all(&dir).unwrap();
}
