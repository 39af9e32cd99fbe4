//! KHR_materials_variants without a GPU (#33): which material each primitive draws with under
//! each variant (the Khronos MaterialsVariantsShoe, and small files built here), a scene file's
//! `variant`, and the command line: `--variant` with a name the model lacks, `check`'s listing.
//! The rendered variants are compared with the Sample Renderer in `gpu_variants.rs`.

mod gltf_builder;

use gltf_builder::*;
use piazza::assets::Assets;
use piazza::scene::{check_scene, Scene};
use piazza::testing::data::data_file;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::process::Command;

const SHOE: &str = "gltf-ext/models/MaterialsVariantsShoe/glTF/MaterialsVariantsShoe.gltf";

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("piazza-variants-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The base colour texture's file name of every draw, in draw order.
fn base_colour_maps(scene: &Scene, assets: &Assets) -> Vec<String> {
    scene
        .draws(assets)
        .iter()
        .map(|d| {
            let map = assets.material(d.material).albedo_map.expect("the shoe's materials are textured");
            let name = &assets.texture(map).name;
            Path::new(name).file_name().map_or_else(|| name.clone(), |f| f.to_string_lossy().into_owned())
        })
        .collect()
}

#[test]
fn the_shoe_draws_each_variants_base_colour_and_back() {
    let mut assets = Assets::new();
    let mut scene = Scene::load(&data_file(SHOE), &mut assets).unwrap_or_else(|e| panic!("{e}"));
    assert!(
        !scene.warnings.iter().any(|w| w.contains("KHR_materials_variants")),
        "the extension is supported: {:?}",
        scene.warnings
    );
    let models = scene.variant_models();
    assert_eq!(models.len(), 1);
    assert_eq!(models[0].names(), ["midnight", "beach", "street"]);
    assert_eq!(models[0].active, None);
    assert_eq!(base_colour_maps(&scene, &assets), ["diffuseMidnight.jpg"], "the primitive's own material");
    for (variant, map) in
        [("beach", "diffuseBeach.jpg"), ("street", "diffuseStreet.jpg"), ("midnight", "diffuseMidnight.jpg")]
    {
        let before = scene.variant_revision();
        scene.choose_variant(variant).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(base_colour_maps(&scene, &assets), [map], "under {variant}");
        assert_eq!(scene.variant_models()[0].active_name(), variant);
        assert!(scene.variant_revision() > before, "{variant}: a switch must be seen by the viewer");
    }
    scene.choose_variant("default").unwrap();
    assert_eq!(scene.variant_models()[0].active, None);
    assert_eq!(base_colour_maps(&scene, &assets), ["diffuseMidnight.jpg"]);
    let err = scene.choose_variant("Beach").unwrap_err();
    assert!(err.contains("no variant \"Beach\"") && err.contains("midnight, beach, street"), "{err}");
}

/// One mesh: a point primitive (skipped: piazza draws triangles), then two triangles, the
/// first mapped by the variants, on three materials told apart by their base colour.
fn mapped_file(b: &mut Builder, mappings: Value) -> Value {
    let pos = b.positions(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    let colour = |r: f32| json!({ "pbrMetallicRoughness": { "baseColorFactor": [r, 0.0, 0.0, 1.0] } });
    b.gltf(json!({
        "extensionsUsed": ["KHR_materials_variants"],
        "extensions": { "KHR_materials_variants": { "variants": [{ "name": "one" }, { "name": "two" }] } },
        "materials": [colour(0.1), colour(0.2), colour(0.3)],
        "meshes": [{ "primitives": [
            { "attributes": { "POSITION": pos }, "mode": 0, "material": 0,
              "extensions": { "KHR_materials_variants": { "mappings": [{ "material": 2, "variants": [0, 1] }] } } },
            { "attributes": { "POSITION": pos }, "material": 0,
              "extensions": { "KHR_materials_variants": { "mappings": mappings } } },
            { "attributes": { "POSITION": pos }, "material": 1 },
        ] }],
        "nodes": [{ "mesh": 0, "name": "m" }],
        "scenes": [{ "nodes": [0] }],
        "scene": 0,
    }))
}

/// Each draw's base colour red, under `variant` (`None`: the default).
fn reds(path: &Path, variant: Option<&str>) -> (Vec<f32>, Vec<String>) {
    let mut assets = Assets::new();
    let mut scene = Scene::load(path, &mut assets).unwrap_or_else(|e| panic!("{e}"));
    if let Some(v) = variant {
        scene.choose_variant(v).unwrap_or_else(|e| panic!("{e}"));
    }
    let reds = scene.draws(&assets).into_iter().map(|d| (assets.material(d.material).albedo.x * 10.0).round() / 10.0);
    (reds.collect(), scene.warnings.clone())
}

#[test]
fn each_submesh_takes_its_own_primitives_mapping_past_a_skipped_primitive() {
    let dir = scratch("submeshes");
    let path = dir.join("mapped.gltf");
    let mut b = Builder::default();
    let mappings = json!([{ "material": 1, "variants": [0] }, { "material": 2, "variants": [1] }]);
    std::fs::write(&path, serde_json::to_vec(&mapped_file(&mut b, mappings)).unwrap()).unwrap();
    assert_eq!(reds(&path, None).0, [0.1, 0.2], "the primitives' own materials");
    assert_eq!(reds(&path, Some("one")).0, [0.2, 0.2], "the first triangle takes materials[1]");
    assert_eq!(reds(&path, Some("two")).0, [0.3, 0.2], "the second is never mapped");
    let (_, warnings) = reds(&path, None);
    assert!(warnings.iter().all(|w| !w.contains("KHR_materials_variants")), "{warnings:?}");
}

#[test]
fn a_bad_mapping_is_a_warning_and_the_primitive_keeps_its_material() {
    let dir = scratch("bad");
    let path = dir.join("bad.gltf");
    let mut b = Builder::default();
    let mappings = json!([{ "material": 9, "variants": [0] }, { "material": 1, "variants": [1, 5] }]);
    std::fs::write(&path, serde_json::to_vec(&mapped_file(&mut b, mappings)).unwrap()).unwrap();
    let (under_one, warnings) = reds(&path, Some("one"));
    assert_eq!(under_one, [0.1, 0.2]);
    assert_eq!(reds(&path, Some("two")).0, [0.1, 0.2]);
    let path_of = |m: &str| format!("meshes[0].primitives[1].extensions.KHR_materials_variants.mappings[{m}");
    for expected in [path_of("0].material: names materials[9]"), path_of("1].variants[1]: names variants[5]")] {
        assert!(
            warnings.iter().any(|w| w.contains(&expected) && w.ends_with("(UNRESOLVED_REFERENCE)")),
            "no warning with {expected:?} in {warnings:?}"
        );
    }
}

#[test]
fn a_variants_normal_map_gets_the_primitive_tangents() {
    let dir = scratch("tangents");
    let path = dir.join("normal.gltf");
    let mut b = Builder::default();
    let pos = b.positions(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    let uv = b.accessor(&f32s(&[0.0, 0.0, 1.0, 0.0, 0.0, 1.0]), FLOAT, 3, "VEC2", false);
    let file = b.gltf(json!({
        "extensions": { "KHR_materials_variants": { "variants": [{ "name": "bumpy" }] } },
        "images": [{ "uri": "missing.png" }],
        "textures": [{ "source": 0 }],
        "materials": [{}, { "normalTexture": { "index": 0 } }],
        "meshes": [{ "primitives": [{ "attributes": { "POSITION": pos, "TEXCOORD_0": uv }, "material": 0,
            "extensions": { "KHR_materials_variants": { "mappings": [{ "material": 1, "variants": [0] }] } } }] }],
        "nodes": [{ "mesh": 0 }],
        "scenes": [{ "nodes": [0] }],
    }));
    std::fs::write(&path, serde_json::to_vec(&file).unwrap()).unwrap();
    let model = piazza::assets::gltf::load_gltf(&path).unwrap_or_else(|e| panic!("{e}"));
    let tangents: Vec<[f32; 4]> = model.meshes[0].data.vertices.iter().map(|v| v.tangent).collect();
    assert!(
        tangents.iter().all(|t| (t[0] - 1.0).abs() < 1e-4 && t[1].abs() < 1e-4),
        "MikkTSpace tangents along +U for the variant's normal map: {tangents:?}"
    );
}

/// A scene file beside the shoe's folder holding `objects`.
fn scene_with(dir: &Path, objects: Value) -> PathBuf {
    let path = dir.join("scene.jsonc");
    std::fs::write(&path, serde_json::to_string_pretty(&json!({ "objects": objects })).unwrap()).unwrap();
    path
}

#[test]
fn a_scene_files_gltf_object_names_its_variant() {
    let dir = scratch("scene");
    let shoe = data_file(SHOE).display().to_string();
    let mut assets = Assets::new();
    let path = scene_with(
        &dir,
        json!([{ "name": "left", "gltf": shoe, "variant": "street" }, { "name": "right", "gltf": shoe, "position": [1, 0, 0] }]),
    );
    let scene = Scene::load(&path, &mut assets).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        base_colour_maps(&scene, &assets),
        ["diffuseStreet.jpg", "diffuseMidnight.jpg"],
        "one file, two objects, each its own variant"
    );
    let active: Vec<&str> = scene.variant_models().iter().map(|m| m.active_name()).collect();
    assert_eq!(active, ["street", "default"]);

    let cases = [
        (
            json!([{ "gltf": shoe, "variant": "sunset" }]),
            "objects[0].variant: expected one of midnight, beach, street (or default), found \"sunset\"",
        ),
        (
            json!([{ "mesh": "builtin:cube", "variant": "beach" }]),
            "objects[0].variant: variant needs a gltf on the same object",
        ),
        (
            json!([{ "gltf": data_file("gltf-ext/models/BoxAnimated/glTF/BoxAnimated.gltf").display().to_string(), "variant": "beach" }]),
            "objects[0].variant: expected a glTF with KHR_materials_variants variants",
        ),
    ];
    for (objects, expected) in cases {
        let path = scene_with(&dir, objects);
        let err = Scene::load(&path, &mut Assets::new()).unwrap_err().to_string();
        assert!(err.contains(expected), "expected {expected:?} in: {err}");
        assert!(err.starts_with(&format!("{}:", path.display())), "the error names the scene file: {err}");
    }
}

#[test]
fn check_lists_the_shoes_variants_with_what_each_changes() {
    let report = check_scene(&data_file(SHOE));
    assert!(report.is_ok(), "{:?}", report.errors);
    assert!(report.warnings.is_empty(), "no warning about the extension: {:?}", report.warnings);
    let expected = [
        "  variants:  \"MaterialsVariantsShoe\": 3 variants (KHR_materials_variants; drawn: default)",
        "    variant 0 \"midnight\": changes 0 of the 1 primitive it maps",
        "    variant 1 \"beach\": changes 1 of the 1 primitive it maps",
        "    variant 2 \"street\": changes 1 of the 1 primitive it maps",
    ];
    for line in expected {
        assert!(report.summary.lines().any(|l| l == line), "no line {line:?} in:\n{}", report.summary);
    }
}

fn piazza() -> Command {
    Command::new(env!("CARGO_BIN_EXE_piazza"))
}

#[test]
fn the_command_line_refuses_a_variant_the_model_lacks_naming_its_variants() {
    let dir = scratch("cli");
    let out = dir.join("shoe.png");
    let run =
        piazza().args(["render"]).arg(data_file(SHOE)).args(["--variant", "sunset", "-o"]).arg(&out).output().unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(!run.status.success(), "an unknown variant must fail");
    assert!(
        stderr.contains("--variant sunset:")
            && stderr.contains("has no variant \"sunset\" (its variants: midnight, beach, street; or default)"),
        "{stderr}"
    );
    assert!(!out.exists(), "nothing is rendered");

    let check = piazza().arg("check").arg(data_file(SHOE)).output().unwrap();
    let stdout = String::from_utf8_lossy(&check.stdout);
    assert!(check.status.success(), "{}", String::from_utf8_lossy(&check.stderr));
    assert!(stdout.contains("variant 1 \"beach\": changes 1 of the 1 primitive it maps"), "{stdout}");
}

#[test]
fn a_reloaded_scene_keeps_the_variant_chosen_by_name() {
    let mut before = Scene::load(&data_file(SHOE), &mut Assets::new()).unwrap();
    before.choose_variant("street").unwrap();
    let mut assets = Assets::new();
    let mut after = Scene::load(&data_file(SHOE), &mut assets).unwrap();
    after.keep_variants_of(&before);
    assert_eq!(after.variant_models()[0].active_name(), "street");
    assert_eq!(base_colour_maps(&after, &assets), ["diffuseStreet.jpg"]);
}
