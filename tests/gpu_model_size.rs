//! Bare models of any size (issue 37): the same model opened bare at sizes from a tenth of a
//! millimetre to a hundred kilometres renders the same picture. The framing camera, its planes,
//! the cascades' reach and SSAO's radius all follow the model's bounds, so the render is a
//! function of the model's shape alone; the unit-sized render is the reference the others are
//! compared with, and it is checked to have a shadow (the box's, on the slab it stands on), so
//! agreeing with it means each size is framed and shadowed. Renders are written to
//! `$PIAZZA_TEST_OUTPUT/model-size/` for looking.

use piazza::assets::Assets;
use piazza::render::scene_upload::SceneGpu;
use piazza::scene::model_scene::model_scene;
use piazza::scene::{Scene, ScriptRegistry};
use piazza::testing::data::gltf_data;
use piazza::testing::golden::{compare, output_dir, GoldenTolerance};
use piazza::testing::{GpuTest, LinearImage};
use std::path::{Path, PathBuf};

const W: u32 = 128;
const H: u32 = 96;

/// A slab `size` across with a box on it, as OBJ text: the box shadows the slab under the
/// default sun. Corners are written with `{:e}`, so every size keeps its digits.
fn slab_and_box(size: f32) -> String {
    let mut obj = String::new();
    let mut cuboid = |min: [f32; 3], max: [f32; 3], first: usize| {
        for i in 0..8 {
            let pick = |axis: usize, bit: usize| if i & bit == 0 { min[axis] } else { max[axis] } * size;
            obj += &format!("v {:e} {:e} {:e}\n", pick(0, 1), pick(1, 2), pick(2, 4));
        }
        for f in [[1, 3, 4, 2], [5, 6, 8, 7], [1, 2, 6, 5], [3, 7, 8, 4], [1, 5, 7, 3], [2, 4, 8, 6]] {
            obj += &format!("f {} {} {} {}\n", f[0] + first, f[1] + first, f[2] + first, f[3] + first);
        }
    };
    cuboid([-0.5, -0.04, -0.5], [0.5, 0.0, 0.5], 0);
    cuboid([0.15, 0.0, 0.15], [0.35, 0.6, 0.35], 8);
    obj
}

/// The Khronos Box (`tests/data/gltf`) as a glTF whose mesh node is scaled by `size`, written
/// into `dir` beside its buffer.
fn scaled_box(dir: &Path, size: f32) -> PathBuf {
    let source = gltf_data().join("models/Box/glTF");
    let mut gltf: serde_json::Value = serde_json::from_slice(&std::fs::read(source.join("Box.gltf")).unwrap()).unwrap();
    gltf["nodes"][1]["scale"] = serde_json::json!([size, size, size]);
    std::fs::copy(source.join("Box0.bin"), dir.join("Box0.bin")).unwrap();
    let path = dir.join(format!("box-{size:e}.gltf"));
    std::fs::write(&path, serde_json::to_vec(&gltf).unwrap()).unwrap();
    path
}

/// The slab and box of `size` as an OBJ file in `dir`.
fn slab_obj(dir: &Path, size: f32) -> PathBuf {
    let path = dir.join(format!("slab-{size:e}.obj"));
    std::fs::write(&path, slab_and_box(size)).unwrap();
    path
}

/// The bare model `write` puts in a folder for `size`, rendered at W x H: its output image,
/// and its HDR image (with shadows or without).
fn render(gpu: &GpuTest, size: f32, shadows: bool, write: fn(&Path, f32) -> PathBuf) -> (Vec<u8>, LinearImage) {
    let dir = std::env::temp_dir().join(format!("piazza-model-size-{}-{size:e}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = write(&dir, size);
    let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
    let mut assets = Assets::new();
    let scene = model_scene(&path, &mut assets, &ScriptRegistry::builtin()).unwrap_or_else(|e| panic!("{e}"));
    std::fs::remove_dir_all(&dir).ok();
    draw(gpu, &scene, &assets, shadows, Some(1024), &stem)
}

/// `scene` rendered at W x H (its lights' shadows on or off; `map_size` overriding the scene's),
/// written to `$PIAZZA_TEST_OUTPUT/model-size/<stem>[-unshadowed].png`: its output image and
/// its HDR image.
fn draw(
    gpu: &GpuTest,
    scene: &Scene,
    assets: &Assets,
    shadows: bool,
    map_size: Option<u32>,
    stem: &str,
) -> (Vec<u8>, LinearImage) {
    let mut frame = gpu.render(W, H, |r| {
        let uploaded = SceneGpu::upload(r, assets, scene)?;
        let mut frame = uploaded.frame(scene, assets);
        if let Some(size) = map_size {
            frame.shadows.map_size = size;
        }
        for light in &mut frame.lights {
            light.shadows = shadows;
        }
        Ok(frame)
    });
    let shots = output_dir().join("model-size");
    std::fs::create_dir_all(&shots).unwrap();
    frame.save_png("output", &shots.join(format!("{stem}{}.png", if shadows { "" } else { "-unshadowed" })));
    (frame.pixels("output").to_srgb8(), frame.linear("hdr"))
}

/// Pixels whose radiance with shadows is under `ratio` of what it is without.
fn shadowed_pixels(with: &LinearImage, without: &LinearImage, ratio: f32) -> usize {
    (0..H)
        .flat_map(|y| (0..W).map(move |x| (x, y)))
        .filter(|&(x, y)| with.at(x, y).truncate().length() < ratio * without.at(x, y).truncate().length())
        .count()
}

#[test]
fn a_model_renders_alike_from_a_tenth_of_a_millimetre_to_a_hundred_kilometres() {
    let gpu = GpuTest::new();
    let (unit, unit_hdr) = render(&gpu, 1.0, true, slab_obj);
    // The reference has a shadow: pixels the shadow darkens by more than a fifth.
    let (_, lit_hdr) = render(&gpu, 1.0, false, slab_obj);
    let shadowed = shadowed_pixels(&unit_hdr, &lit_hdr, 0.8);
    let pixels = (W * H) as usize;
    assert!(shadowed > pixels / 100, "the unit model shows no shadow: {shadowed} of {pixels} pixels darkened");
    // And it is framed: the model covers a good part of the view, not a speck or all of it.
    let sky = unit_hdr.at(0, 0);
    let covered: Vec<(u32, u32)> = (0..H)
        .flat_map(|y| (0..W).map(move |x| (x, y)))
        .filter(|&(x, y)| (unit_hdr.at(x, y) - sky).abs().max_element() > 0.01)
        .collect();
    let n = covered.len();
    assert!(n > pixels / 10 && n < pixels * 9 / 10, "the model covers {n} of {pixels} pixels");
    let centroid = covered.iter().fold((0.0, 0.0), |(sx, sy), &(x, y)| (sx + x as f32, sy + y as f32));
    let (cx, cy) = (centroid.0 / n as f32 / W as f32, centroid.1 / n as f32 / H as f32);
    assert!((cx - 0.5).abs() < 0.2 && (cy - 0.5).abs() < 0.2, "the model is off centre: ({cx:.2}, {cy:.2})");
    piazza::testing::report(&format!(
        "model size 1: {shadowed} pixels in shadow, {n} of {pixels} covered, centred at ({cx:.2}, {cy:.2})"
    ));

    for size in [1e-4f32, 1e-2, 1e2, 1e5] {
        let (image, _) = render(&gpu, size, true, slab_obj);
        let differing = differing(&unit, &image);
        piazza::testing::report(&format!(
            "model size {size:e}: {differing} of {pixels} pixels differ from the unit model's by more than 12/255"
        ));
        assert!(
            differing <= pixels / 100,
            "size {size:e}: {differing} of {pixels} pixels differ from the unit-sized render (see {})",
            output_dir().join("model-size").display()
        );
    }
}

/// How many pixels of `a` and `b` (RGBA8, opaque) have a channel more than 12/255 apart:
/// `golden::compare`'s count at that tolerance.
fn differing(a: &[u8], b: &[u8]) -> usize {
    compare(a, b, GoldenTolerance { channel: 12, max_differing: 0.0 }).1.differing
}

#[test]
fn a_gltf_box_scaled_from_a_tenth_of_a_millimetre_to_a_hundred_kilometres_renders_alike() {
    let gpu = GpuTest::new();
    let (unit, unit_hdr) = render(&gpu, 1.0, true, scaled_box);
    let pixels = (W * H) as usize;
    // Box is red (baseColorFactor 0.8, 0, 0): its centre is lit red, framed in the middle.
    let c = unit_hdr.patch_mean_around(W / 2, H / 2, 4);
    assert!(c.x > 4.0 * c.y && c.x > 0.05, "the unit box's centre is not lit red: {c}");
    for size in [1e-4f32, 1e5] {
        let (image, _) = render(&gpu, size, true, scaled_box);
        let n = differing(&unit, &image);
        piazza::testing::report(&format!(
            "glTF Box scaled {size:e}: {n} of {pixels} pixels differ from the unit box's"
        ));
        assert!(n <= pixels / 100, "Box scaled {size:e}: {n} of {pixels} pixels differ from the unit box's render");
    }
}

/// A floor, a box and a pillar lit only by a shadowed point light and a shadowed spot light,
/// everything measured in world units multiplied by `s`: positions, sizes, ranges, the camera's
/// planes and SSAO's radius; intensities by `s`^2, so the inverse-square falloff reaches each
/// surface with the same radiance.
fn punctual_scene(s: f32) -> String {
    let p = |v: [f32; 3]| format!("[{:e}, {:e}, {:e}]", v[0] * s, v[1] * s, v[2] * s);
    format!(
        r#"{{ "environment": {{ "ambient": {{ "intensity": 0.02 }} }},
  "settings": {{ "shadow_map_size": 512, "ssao": {{ "radius": {ssao:e} }} }},
  "objects": [
    {{ "name": "camera", "position": {eye}, "look_at": {target}, "camera": {{ "fov": 50, "near": {near:e}, "far": {far:e} }} }},
    {{ "name": "point", "position": {point}, "light": {{ "type": "point", "intensity": {pi:e}, "range": {range:e}, "shadows": true }} }},
    {{ "name": "spot", "position": {spot}, "look_at": {spot_at}, "light": {{ "type": "spot", "intensity": {si:e}, "range": {range:e}, "inner_angle": 20, "outer_angle": 35, "shadows": true }} }},
    {{ "name": "floor", "scale": {floor}, "mesh": "builtin:plane" }},
    {{ "name": "box", "position": {box_at}, "scale": {box_size:e}, "mesh": "builtin:cube" }},
    {{ "name": "pillar", "position": {pillar_at}, "scale": {pillar}, "mesh": "builtin:cube" }} ] }}"#,
        ssao = 0.5 * s,
        eye = p([0.0, 4.0, 7.0]),
        target = p([0.0, 0.5, 0.0]),
        near = 0.1 * s,
        far = 100.0 * s,
        point = p([-1.5, 2.0, 1.0]),
        pi = 5.0 * s * s,
        range = 12.0 * s,
        spot = p([2.5, 4.0, 1.5]),
        spot_at = p([0.5, 0.0, 0.0]),
        si = 12.0 * s * s,
        floor = p([12.0, 1.0, 12.0]),
        box_at = p([0.0, 0.5, 0.0]),
        box_size = s,
        pillar_at = p([1.2, 1.0, -0.8]),
        pillar = p([0.4, 2.0, 0.4]),
    )
}

#[test]
fn point_and_spot_shadows_of_a_scene_a_thousandth_the_size_match_the_unit_scenes() {
    let gpu = GpuTest::new();
    let dir = std::env::temp_dir().join(format!("piazza-punctual-size-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let render = |s: f32, shadows: bool| {
        let path = dir.join(format!("punctual-{s:e}.jsonc"));
        std::fs::write(&path, punctual_scene(s)).unwrap();
        let mut assets = Assets::new();
        let scene = Scene::load(&path, &mut assets).unwrap_or_else(|e| panic!("{e}"));
        draw(&gpu, &scene, &assets, shadows, None, &format!("punctual-{s:e}"))
    };
    let (unit, unit_hdr) = render(1.0, true);
    let (_, lit_hdr) = render(1.0, false);
    let pixels = (W * H) as usize;
    let shadowed = shadowed_pixels(&unit_hdr, &lit_hdr, 0.7);
    assert!(shadowed > pixels / 100, "the unit scene shows little shadow: {shadowed} of {pixels} pixels");
    for s in [1e-3f32, 1e-2] {
        let (image, _) = render(s, true);
        let n = differing(&unit, &image);
        piazza::testing::report(&format!(
            "point and spot shadows at scale {s:e}: {n} of {pixels} pixels differ from the unit scene's ({shadowed} in shadow there)"
        ));
        assert!(n <= pixels / 100, "scale {s:e}: {n} of {pixels} pixels differ from the unit scene's render");
    }
    std::fs::remove_dir_all(&dir).ok();
}
