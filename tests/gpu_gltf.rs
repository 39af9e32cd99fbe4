//! glTF drawn, measured on pixels: BLEND surfaces composited back to front over the lit image
//! (and over empty background with their coverage), MASK cut at its cutoff, texture transforms,
//! samplers and vertex colours reaching the shader, and the shared sample models rendering
//! cleanly under the validation layer. Unlit materials make the expected radiance exact.

mod gltf_builder;

use glam::{Vec3, Vec4};
use gltf_builder::*;
use piazza::assets::Assets;
use piazza::render::scene_upload::SceneGpu;
use piazza::scene::Scene;
use piazza::testing::data::gltf_data;
use piazza::testing::{GpuTest, LinearImage};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

const W: u32 = 96;
const H: u32 = 96;

/// A 2x2 quad in XY facing +Z, UV origin top-left; `color` as COLOR_0 when given.
fn quad(b: &mut Builder, color: Option<[f32; 4]>) -> Value {
    let pos = b.positions(&[[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [1.0, 1.0, 0.0], [-1.0, 1.0, 0.0]]);
    let uv = b.accessor(&f32s(&[0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0]), FLOAT, 4, "VEC2", false);
    let idx = b.accessor(&u16s(&[0, 1, 2, 0, 2, 3]), UNSIGNED_SHORT, 6, "SCALAR", false);
    let mut attributes = json!({ "POSITION": pos, "TEXCOORD_0": uv });
    if let Some(c) = color {
        let flat: Vec<f32> = (0..4).flat_map(|_| c).collect();
        attributes["COLOR_0"] = json!(b.accessor(&f32s(&flat), FLOAT, 4, "VEC4", false));
    }
    json!({ "attributes": attributes, "indices": idx })
}

fn unlit(rgba: [f32; 4], mode: &str) -> Value {
    json!({ "alphaMode": mode, "pbrMetallicRoughness": { "baseColorFactor": rgba },
            "extensions": { "KHR_materials_unlit": {} } })
}

/// Writes `gltf` and a scene with a camera at +5 Z looking down -Z (40 degrees) that places it,
/// and renders it; returns the HDR target (premultiplied over empty depth) and the frame.
fn render(gpu: &GpuTest, name: &str, gltf: &Value) -> (LinearImage, piazza::testing::Rendered) {
    let dir = std::env::temp_dir().join(format!("piazza-gpu-gltf-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("model.gltf"), serde_json::to_vec(gltf).unwrap()).unwrap();
    let scene_json = r#"{ "objects": [
        { "name": "camera", "position": [0, 0, 5], "camera": { "fov": 40 } },
        { "name": "model", "gltf": "model.gltf" } ] }"#;
    std::fs::write(dir.join("scene.json"), scene_json).unwrap();
    let rendered = render_scene(gpu, &dir.join("scene.json"), W, H);
    std::fs::remove_dir_all(&dir).ok();
    let mut rendered = rendered;
    let hdr = rendered.linear("hdr");
    (hdr, rendered)
}

fn render_scene(gpu: &GpuTest, scene: &Path, w: u32, h: u32) -> piazza::testing::Rendered {
    let mut assets = Assets::new();
    let scene = Scene::load(scene, &mut assets).unwrap_or_else(|e| panic!("{e}"));
    gpu.render(w, h, |r| {
        let uploaded = SceneGpu::upload(r, &assets, &scene)?;
        let mut frame = uploaded.frame(&scene, &assets);
        frame.shadows.map_size = 512;
        Ok(frame)
    })
}

fn close(a: Vec4, b: Vec4) -> bool {
    (a - b).abs().max_element() < 0.01
}

/// Where world point `p` lands in the 96x96 image of [`render`]'s camera.
fn pixel(r: &piazza::testing::Rendered, p: Vec3) -> (u32, u32) {
    let (x, y) = r.project(p);
    (x as u32, y as u32)
}

#[test]
fn blended_surfaces_composite_back_to_front_over_opaque_and_over_nothing() {
    let gpu = GpuTest::new();
    let mut b = Builder::default();
    let prim = quad(&mut b, None);
    // Listed near first, so only sorting puts them back to front.
    let file = b.gltf(json!({
        "extensionsUsed": ["KHR_materials_unlit"],
        "materials": [unlit([1.0, 0.0, 0.0, 1.0], "OPAQUE"), unlit([0.0, 0.0, 1.0, 0.5], "BLEND"),
                      unlit([0.0, 1.0, 0.0, 0.5], "BLEND")],
        "meshes": [
            { "primitives": [{ "attributes": prim["attributes"], "indices": prim["indices"], "material": 0 }] },
            { "primitives": [{ "attributes": prim["attributes"], "indices": prim["indices"], "material": 1 }] },
            { "primitives": [{ "attributes": prim["attributes"], "indices": prim["indices"], "material": 2 }] },
        ],
        "nodes": [
            { "mesh": 2, "translation": [0, 0, 0.5], "scale": [0.5, 0.5, 1] },
            { "mesh": 1, "translation": [0, 0, 0], "scale": [1, 0.5, 1] },
            { "mesh": 0, "translation": [-1, 0, -1], "scale": [1, 1.5, 1] },
        ],
        "scenes": [{ "nodes": [0, 1, 2] }],
    }));
    let (hdr, frame) = render(&gpu, "blend", &file);
    assert!(frame.report.gpu_ms("forward").is_some(), "the forward pass is timed as its own pass");
    let at = |p: Vec3| {
        let (x, y) = pixel(&frame, p);
        hdr.patch_mean_around(x, y, 1)
    };
    // Green over blue over red: ((red + blue) / 2 + green) / 2.
    let three = at(Vec3::new(-0.1, 0.0, 0.5));
    assert!(close(three, Vec4::new(0.25, 0.5, 0.25, 1.0)), "green over blue over red: {three}");
    // Blue over red only.
    let two = at(Vec3::new(-0.8, 0.0, 0.0));
    assert!(close(two, Vec4::new(0.5, 0.0, 0.5, 1.0)), "blue over red: {two}");
    // Blue over nothing: premultiplied, with its coverage for the sky behind it.
    let alone = at(Vec3::new(0.8, 0.0, 0.0));
    assert!(close(alone, Vec4::new(0.0, 0.0, 0.5, 0.5)), "blue over empty depth: {alone}");
    let empty = at(Vec3::new(0.0, 1.5, 0.0));
    assert!(close(empty, Vec4::ZERO), "nothing drawn: {empty}");
}

#[test]
fn masked_surfaces_are_cut_at_their_cutoff() {
    let gpu = GpuTest::new();
    let mut b = Builder::default();
    let prim = quad(&mut b, None);
    let mut below = unlit([1.0, 0.0, 0.0, 0.4], "MASK");
    below["alphaCutoff"] = json!(0.5);
    let mut above = unlit([1.0, 0.0, 0.0, 0.6], "MASK");
    above["alphaCutoff"] = json!(0.5);
    let file = b.gltf(json!({
        "extensionsUsed": ["KHR_materials_unlit"],
        "materials": [below, above],
        "meshes": [
            { "primitives": [{ "attributes": prim["attributes"], "indices": prim["indices"], "material": 0 }] },
            { "primitives": [{ "attributes": prim["attributes"], "indices": prim["indices"], "material": 1 }] },
        ],
        "nodes": [
            { "mesh": 0, "translation": [-0.6, 0, 0], "scale": [0.5, 0.5, 1] },
            { "mesh": 1, "translation": [0.6, 0, 0], "scale": [0.5, 0.5, 1] },
        ],
        "scenes": [{ "nodes": [0, 1] }],
    }));
    let (hdr, frame) = render(&gpu, "mask", &file);
    let (lx, ly) = pixel(&frame, Vec3::new(-0.6, 0.0, 0.0));
    let (rx, ry) = pixel(&frame, Vec3::new(0.6, 0.0, 0.0));
    assert!(close(hdr.patch_mean_around(lx, ly, 2), Vec4::ZERO), "alpha 0.4 < 0.5 is discarded");
    // MASK draws opaque: full red, alpha ignored.
    assert!(close(hdr.patch_mean_around(rx, ry, 2), Vec4::new(1.0, 0.0, 0.0, 1.0)), "alpha 0.6 is kept");
}

/// A 2x1 PNG, red then blue, as a data URI.
fn red_blue_png() -> String {
    let mut png = Vec::new();
    let img = image::RgbaImage::from_raw(2, 1, vec![255, 0, 0, 255, 0, 0, 255, 255]).unwrap();
    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png).unwrap();
    use base64::Engine;
    format!("data:image/png;base64,{}", base64::engine::general_purpose::STANDARD.encode(png))
}

#[test]
fn texture_transform_sampler_and_vertex_colour_reach_the_shader() {
    let gpu = GpuTest::new();
    let mut b = Builder::default();
    let prim = quad(&mut b, Some([0.5, 0.5, 0.5, 1.0]));
    let material = |offset: f32, rotation: f32| {
        json!({ "pbrMetallicRoughness": { "baseColorTexture": { "index": 0,
            "extensions": { "KHR_texture_transform": { "offset": [offset, 0], "rotation": rotation } } } },
            "extensions": { "KHR_materials_unlit": {} } })
    };
    let file = b.gltf(json!({
        "extensionsUsed": ["KHR_materials_unlit", "KHR_texture_transform"],
        "materials": [material(0.0, 0.0), material(0.5, 0.0), material(0.0, std::f32::consts::FRAC_PI_2)],
        "samplers": [{ "magFilter": 9728, "minFilter": 9728, "wrapS": 10497, "wrapT": 33071 }],
        "images": [{ "uri": red_blue_png() }],
        "textures": [{ "source": 0, "sampler": 0 }],
        "meshes": [
            { "primitives": [{ "attributes": prim["attributes"], "indices": prim["indices"], "material": 0 }] },
            { "primitives": [{ "attributes": prim["attributes"], "indices": prim["indices"], "material": 1 }] },
            { "primitives": [{ "attributes": prim["attributes"], "indices": prim["indices"], "material": 2 }] },
        ],
        "nodes": [
            { "mesh": 0, "translation": [0, 1.0, 0], "scale": [1, 0.4, 1] },
            { "mesh": 1, "translation": [0, 0, 0], "scale": [1, 0.4, 1] },
            { "mesh": 2, "translation": [0, -1.0, 0], "scale": [1, 0.4, 1] },
        ],
        "scenes": [{ "nodes": [0, 1, 2] }],
    }));
    let (hdr, frame) = render(&gpu, "transform", &file);
    // The texel seen at texture coordinate (u, v) of the quad centred at height `row`.
    let at = |u: f32, v: f32, row: f32| {
        let (px, py) = pixel(&frame, Vec3::new(2.0 * u - 1.0, row + (1.0 - 2.0 * v) * 0.4, 0.0));
        hdr.patch_mean_around(px, py, 1)
    };
    let (red, blue) = (Vec4::new(0.5, 0.0, 0.0, 1.0), Vec4::new(0.0, 0.0, 0.5, 1.0));
    // Untransformed: red on the left, blue on the right, halved by the vertex colour.
    let (l, r) = (at(0.25, 0.5, 1.0), at(0.75, 0.5, 1.0));
    assert!(close(l, red) && close(r, blue), "untransformed: {l} {r}");
    // Offset by half: the repeat wrap swaps them (nearest filtering keeps them exact).
    let (l, r) = (at(0.25, 0.5, 0.0), at(0.75, 0.5, 0.0));
    assert!(close(l, blue) && close(r, red), "offset: {l} {r}");
    // A quarter turn counter-clockwise in the image: u' = v, v' = -u, so the colour follows v
    // (the other direction, u' = -v, would show the opposite colours).
    let (bottom_left, top_right) = (at(0.25, 0.75, -1.0), at(0.75, 0.25, -1.0));
    assert!(close(bottom_left, blue) && close(top_right, red), "rotated: {bottom_left} {top_right}");
}

/// The sample model `name` under `tests/data/gltf/models` (its GLB where it has one).
fn sample_model(name: &str) -> PathBuf {
    let dir = gltf_data().join("models").join(name);
    ["glTF-Binary", "glTF"]
        .iter()
        .map(|f| dir.join(f).join(format!("{name}.{}", if *f == "glTF" { "gltf" } else { "glb" })))
        .find(|p| p.is_file())
        .unwrap_or_else(|| panic!("{}: no glTF-Binary/{name}.glb or glTF/{name}.gltf in the checkout", dir.display()))
}

/// Renders a sample model framed by `camera` (position, target) with a key light, at
/// 160x160; also writes it to `$PIAZZA_GLTF_SHOTS/<name>.png` when that is set (for looking).
fn render_model(gpu: &GpuTest, name: &str, eye: [f32; 3], target: [f32; 3]) -> LinearImage {
    let model = sample_model(name);
    let dir = std::env::temp_dir().join(format!("piazza-gpu-model-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scene = json!({
        "environment": { "ambient": { "intensity": 0.25 } },
        "objects": [
            { "name": "camera", "position": eye, "look_at": target, "camera": { "fov": 45, "near": 0.01 } },
            { "name": "sun", "rotation": [-50, 30, 0], "light": { "type": "directional", "intensity": 2.5 } },
            { "name": "model", "gltf": model.to_string_lossy() },
        ]
    });
    std::fs::write(dir.join("scene.json"), serde_json::to_vec(&scene).unwrap()).unwrap();
    let mut frame = render_scene(gpu, &dir.join("scene.json"), 160, 160);
    std::fs::remove_dir_all(&dir).ok();
    if let Some(shots) = std::env::var_os("PIAZZA_GLTF_SHOTS") {
        frame.save_png("output", &Path::new(&shots).join(format!("{name}.png")));
    }
    frame.linear("hdr")
}

#[test]
fn sample_models_box_textured_and_alpha_blend_render_cleanly() {
    let gpu = GpuTest::new();
    // Box is red (baseColorFactor 0.8, 0, 0): its middle is lit red, not the fallback grey.
    let img = render_model(&gpu, "Box", [1.5, 1.2, 2.0], [0.0, 0.0, 0.0]);
    let c = img.patch_mean_around(80, 80, 4);
    assert!(c.x > 4.0 * c.y && c.x > 4.0 * c.z && c.x > 0.05, "Box's centre is red: {c}");
    // The Cesium logo texture: many distinct colours on the box, not one flat factor.
    let img = render_model(&gpu, "BoxTextured", [1.5, 1.2, 2.0], [0.0, 0.0, 0.0]);
    assert!(img.distinct_colors(0.02) > 20, "BoxTextured shows its texture");
    render_model(&gpu, "AlphaBlendModeTest", [0.0, 1.0, 6.0], [0.0, 1.0, 0.0]);
}

#[test]
fn blended_surfaces_are_lit_by_the_environment_like_opaque_ones() {
    let gpu = GpuTest::new();
    let mut b = Builder::default();
    let prim = quad(&mut b, None);
    let lit = |mode: &str| {
        json!({ "alphaMode": mode, "pbrMetallicRoughness": { "baseColorFactor": [0.8, 0.8, 0.8, 1.0],
                "metallicFactor": 0.0, "roughnessFactor": 0.5 } })
    };
    let file = b.gltf(json!({
        "materials": [lit("OPAQUE"), lit("BLEND")],
        "meshes": [
            { "primitives": [{ "attributes": prim["attributes"], "indices": prim["indices"], "material": 0 }] },
            { "primitives": [{ "attributes": prim["attributes"], "indices": prim["indices"], "material": 1 }] },
        ],
        "nodes": [
            { "mesh": 0, "translation": [-0.6, 0, 0], "scale": [0.5, 0.5, 1] },
            { "mesh": 1, "translation": [0.6, 0, 0], "scale": [0.5, 0.5, 1] },
        ],
        "scenes": [{ "nodes": [0, 1] }],
    }));
    let dir = std::env::temp_dir().join(format!("piazza-gpu-gltf-blend-ibl-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("model.gltf"), serde_json::to_vec(&file).unwrap()).unwrap();
    // No light: everything the quads return comes from the environment (or, without one reaching
    // the forward pass, from the 0.1 ambient, about 0.08 here).
    let scene_json = r#"{ "objects": [
        { "name": "camera", "position": [0, 0, 5], "camera": { "fov": 40 } },
        { "name": "model", "gltf": "model.gltf" } ] }"#;
    std::fs::write(dir.join("scene.json"), scene_json).unwrap();
    let mut assets = Assets::new();
    let mut scene = Scene::load(&dir.join("scene.json"), &mut assets).unwrap_or_else(|e| panic!("{e}"));
    std::fs::remove_dir_all(&dir).ok();
    // A sky brighter above and bluer towards +Z, so the answer depends on the direction looked up.
    let sky =
        |d: Vec3| Vec3::new(0.6, 0.7, 0.8) + Vec3::new(0.2, 0.2, 0.6) * d.y.max(0.0) + Vec3::Z * 0.4 * d.z.max(0.0);
    scene.environment_map =
        Some(std::sync::Arc::new(piazza::assets::environment::EnvironmentImage::from_fn("test sky", 64, 32, sky)));
    let mut frame = gpu.render(W, H, |r| {
        let uploaded = SceneGpu::upload(r, &assets, &scene)?;
        let mut frame = uploaded.frame(&scene, &assets);
        frame.shadows.map_size = 512;
        Ok(frame)
    });
    let hdr = frame.linear("hdr");
    let at = |p: Vec3| {
        let (x, y) = pixel(&frame, p);
        hdr.patch_mean_around(x, y, 2)
    };
    let opaque = at(Vec3::new(-0.6, 0.0, 0.0));
    let blended = at(Vec3::new(0.6, 0.0, 0.0));
    assert!(opaque.x > 0.4, "the opaque quad is lit by the environment: {opaque}");
    assert!(
        (blended.truncate() - opaque.truncate()).abs().max_element() < 0.02 * opaque.truncate().max_element(),
        "a BLEND surface at alpha 1 returns what the same OPAQUE one does under the environment: \
         blended {blended}, opaque {opaque}"
    );
    assert!(close(Vec4::new(0.0, 0.0, 0.0, blended.w), Vec4::new(0.0, 0.0, 0.0, 1.0)), "full coverage: {blended}");
}
