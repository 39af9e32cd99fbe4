//! Material maps as the G-buffer samples them: the scene's `max_anisotropy` reaches the
//! albedo and normal maps' samplers (issue 18 made the other maps trilinear and measured what
//! anisotropy costs on lavapipe; the setting is how a scene trades that detail for time).

use piazza::render::scene_upload::SceneGpu;
use piazza::testing::gpu::GpuTest;
use piazza::testing::pixels::luminance;
use piazza::{assets::Assets, scene::Scene};
use std::path::{Path, PathBuf};

/// A tiled floor seen at a grazing angle, with `max_anisotropy` set to `aniso`.
fn floor_scene(dir: &Path, aniso: u32) -> PathBuf {
    let root = env!("CARGO_MANIFEST_DIR");
    let scene = format!(
        r#"{{
  "settings": {{ "max_anisotropy": {aniso} }},
  "materials": {{ "tiles": {{ "albedo_map": "{root}/assets/textures/tiles_albedo.png",
                            "normal_map": "{root}/assets/textures/tiles_normal.png", "uv_scale": [40, 80] }} }},
  "objects": [
    {{ "name": "sun", "rotation": [-50, 30, 0], "light": {{ "type": "directional", "intensity": 3 }} }},
    {{ "name": "camera", "position": [0, 0.6, 0], "rotation": [-6, 0, 0], "camera": {{ "fov": 50 }} }},
    {{ "name": "floor", "mesh": "builtin:plane", "scale": [40, 1, 80], "position": [0, 0, -40], "material": "tiles" }}
  ]
}}"#
    );
    let path = dir.join(format!("floor-aniso-{aniso}.jsonc"));
    std::fs::write(&path, scene).unwrap();
    path
}

/// The mean luminance step between neighbouring albedo texels over a band of rows: the detail
/// (grout lines) left in the far floor.
fn band_detail(gpu: &GpuTest, scene: &Path, rows: std::ops::Range<u32>) -> f32 {
    let mut assets = Assets::new();
    let scene = Scene::load(scene, &mut assets).unwrap_or_else(|e| panic!("{e}"));
    let mut rendered = gpu.render(320, 180, |r| {
        let uploaded = SceneGpu::upload(r, &assets, &scene)?;
        Ok(uploaded.frame(&scene, &assets))
    });
    let image = rendered.linear("albedo_metallic");
    let l = |x: u32, y: u32| luminance(image.at(x, y));
    let steps: Vec<f32> = rows
        .flat_map(|y| (0..319).map(move |x| (x, y)))
        .map(|(x, y)| (l(x + 1, y) - l(x, y)).abs() + (l(x, y + 1) - l(x, y)).abs())
        .collect();
    steps.iter().sum::<f32>() / steps.len() as f32
}

#[test]
fn max_anisotropy_keeps_far_texture_detail_that_trilinear_filtering_blurs_away() {
    let gpu = GpuTest::new();
    let dir = std::env::temp_dir().join(format!("piazza-materials-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // Rows just below the horizon (row 72 at this camera): the far floor, where a pixel's
    // footprint on the texture is stretched many times along the view.
    let far = 76..96;
    let anisotropic = band_detail(&gpu, &floor_scene(&dir, 16), far.clone());
    let trilinear = band_detail(&gpu, &floor_scene(&dir, 1), far);
    println!("far-floor albedo detail (mean luminance step): anisotropic {anisotropic:.4}, trilinear {trilinear:.4}");
    assert!(anisotropic > 1.3 * trilinear, "anisotropic {anisotropic} against trilinear {trilinear}");
    gpu.assert_no_validation_errors();
    let _ = std::fs::remove_dir_all(&dir);
}
