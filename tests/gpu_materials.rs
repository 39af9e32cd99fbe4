//! Material maps as the G-buffer samples them: the scene's `max_anisotropy` reaches the
//! albedo and normal maps' samplers (issue 18 made the other maps trilinear and measured what
//! anisotropy costs on lavapipe; the setting is how a scene trades that detail for time).

use piazza::render::anisotropy::AnisotropicFilter;
use piazza::render::scene_upload::SceneGpu;
use piazza::render::RendererDesc;
use piazza::testing::gpu::GpuTest;
use piazza::testing::pixels::{luminance, LinearImage};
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
    detail(&albedo(gpu, scene, AnisotropicFilter::Auto), rows)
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

/// The albedo target of `scene` at 320x180, its anisotropic maps filtered by `filter`.
fn albedo(gpu: &GpuTest, scene: &Path, filter: AnisotropicFilter) -> LinearImage {
    let mut assets = Assets::new();
    let scene = Scene::load(scene, &mut assets).unwrap_or_else(|e| panic!("{e}"));
    let desc = RendererDesc { anisotropic_filter: filter, ..RendererDesc::headless(320, 180) };
    let mut rendered = gpu.render_with(&desc, |r| {
        let uploaded = SceneGpu::upload(r, &assets, &scene)?;
        Ok(uploaded.frame(&scene, &assets))
    });
    rendered.linear("albedo_metallic")
}

/// The mean luminance step between neighbouring pixels of `image` over a band of rows.
fn detail(image: &LinearImage, rows: std::ops::Range<u32>) -> f32 {
    let l = |x: u32, y: u32| luminance(image.at(x, y));
    let steps: Vec<f32> = rows
        .flat_map(|y| (0..image.width - 1).map(move |x| (x, y)))
        .map(|(x, y)| (l(x + 1, y) - l(x, y)).abs() + (l(x, y + 1) - l(x, y)).abs())
        .collect();
    steps.iter().sum::<f32>() / steps.len() as f32
}

/// The mean absolute luminance difference of two images over a band of rows.
fn mean_difference(a: &LinearImage, b: &LinearImage, rows: std::ops::Range<u32>) -> f32 {
    let diffs: Vec<f32> = rows
        .flat_map(|y| (0..a.width).map(move |x| (x, y)))
        .map(|(x, y)| (luminance(a.at(x, y)) - luminance(b.at(x, y))).abs())
        .collect();
    diffs.iter().sum::<f32>() / diffs.len() as f32
}

// The shader's filter (AnisotropicFilter::Shader, lavapipe's default) against an independent
// implementation of anisotropic filtering, the device's sampler (llvmpipe's elliptical filter):
// on the grazing floor both keep the grout that trilinear filtering blurs away (the shader's box
// of probes somewhat more than the sampler's Gaussian ellipse), and the images agree closely.
#[test]
fn the_shaders_anisotropic_filter_keeps_what_the_samplers_keeps() {
    let gpu = GpuTest::new();
    let dir = std::env::temp_dir().join(format!("piazza-aniso-filter-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let floor = floor_scene(&dir, 16);
    let shader = albedo(&gpu, &floor, AnisotropicFilter::Shader);
    let sampler = albedo(&gpu, &floor, AnisotropicFilter::Sampler);
    let trilinear = albedo(&gpu, &floor_scene(&dir, 1), AnisotropicFilter::Sampler);
    let far = 76..96;
    let (d_shader, d_sampler, d_trilinear) =
        (detail(&shader, far.clone()), detail(&sampler, far.clone()), detail(&trilinear, far.clone()));
    let floor_rows = 74..180;
    let (m_sampler, m_trilinear) =
        (mean_difference(&shader, &sampler, floor_rows.clone()), mean_difference(&shader, &trilinear, floor_rows));
    println!(
        "far-floor detail: shader {d_shader:.4}, sampler {d_sampler:.4}, trilinear {d_trilinear:.4}; \
         mean |difference| of the floor: to the sampler {m_sampler:.4}, to trilinear {m_trilinear:.4}"
    );
    assert!(d_shader > 1.3 * d_trilinear, "shader {d_shader} against trilinear {d_trilinear}");
    let ratio = d_shader / d_sampler;
    assert!((0.8..1.6).contains(&ratio), "shader {d_shader} against sampler {d_sampler}");
    assert!(m_sampler < 0.5 * m_trilinear, "nearer to trilinear ({m_trilinear}) than to the sampler ({m_sampler})");
    assert!(m_sampler < 0.01, "{m_sampler}");
    gpu.assert_no_validation_errors();
    let _ = std::fs::remove_dir_all(&dir);
}

// Where the footprint is round (an orthographic camera square on the plane: eta = 1) the
// shader's filter takes one probe at the LOD an isotropic sampler picks: the trilinear sample
// a sampler without anisotropy takes (`max_anisotropy: 1`).
#[test]
fn a_round_footprint_takes_the_one_trilinear_sample() {
    let gpu = GpuTest::new();
    let dir = std::env::temp_dir().join(format!("piazza-aniso-round-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let round = |aniso: u32| round_scene(&dir, aniso);
    let shader = albedo(&gpu, &round(16), AnisotropicFilter::Shader);
    let trilinear = albedo(&gpu, &round(1), AnisotropicFilter::Sampler);
    let all = 0..180;
    let m = mean_difference(&shader, &trilinear, all.clone());
    let worst = all
        .flat_map(|y| (0..320).map(move |x| (x, y)))
        .map(|(x, y)| (luminance(shader.at(x, y)) - luminance(trilinear.at(x, y))).abs())
        .fold(0.0f32, f32::max);
    let tiles = detail(&shader, 0..179);
    println!("face-on: mean |difference| {m:.5}, worst {worst:.5}, detail {tiles:.4}");
    assert!(tiles > 0.01, "the tiles should show");
    assert!(m < 0.25 / 255.0 && worst < 2.0 / 255.0, "mean {m}, worst {worst}");
    gpu.assert_no_validation_errors();
    let _ = std::fs::remove_dir_all(&dir);
}

/// A tiled plane seen square-on by an orthographic camera, with `max_anisotropy` set to `aniso`.
fn round_scene(dir: &Path, aniso: u32) -> PathBuf {
    let root = env!("CARGO_MANIFEST_DIR");
    // The plane faces +Y; the camera looks straight down at it, 2 units of it across 180 rows:
    // a tile repeat every ~10 pixels, minified to a non-integer LOD, so both levels of the
    // trilinear blend count.
    let scene = format!(
        r#"{{
  "settings": {{ "max_anisotropy": {aniso} }},
  "materials": {{ "tiles": {{ "albedo_map": "{root}/assets/textures/tiles_albedo.png", "uv_scale": [37, 37] }} }},
  "objects": [
    {{ "name": "camera", "position": [0, 5, 0], "rotation": [-90, 0, 0],
       "camera": {{ "projection": "orthographic", "height": 2 }} }},
    {{ "name": "floor", "mesh": "builtin:plane", "scale": [4, 1, 4], "material": "tiles" }}
  ]
}}"#
    );
    let path = dir.join(format!("round-{aniso}.jsonc"));
    std::fs::write(&path, scene).unwrap();
    path
}
