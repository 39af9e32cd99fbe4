//! Hardening: bad scene and material files a user can write, each asserted by its exact message
//! (`file:line:col: field.path: expected ..., found ...`), and huge hierarchies that must load.
//! Cases already pinned in `tests/scene_file.rs` are not repeated here.

use piazza::assets::Assets;
use piazza::scene::{parse_material_str, Scene, ScriptRegistry};
use std::path::Path;

fn load(text: &str) -> Result<Scene, String> {
    Scene::from_str(Path::new("scenes/a.jsonc"), text, &mut Assets::new(), &ScriptRegistry::builtin())
        .map_err(|e| e.to_string())
}

#[track_caller]
fn check(text: &str, expected: &str) {
    match load(text) {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(e) => assert_eq!(e, expected, "for:\n{text}"),
    }
}

#[test]
fn syntax_errors_trailing_commas_and_unterminated_comments() {
    check("{ \"objects\": [ {} ], }", "scenes/a.jsonc:1:22: trailing comma");
    check("{ \"objects\": [ 1, ] }", "scenes/a.jsonc:1:16: objects[0]: expected an object (with name, position, mesh, gltf, animation, light, camera, children...), found 1");
    check("{ \"name\": \"a\" /* open", "scenes/a.jsonc:1:15: unterminated block comment (/* without */)");
    check(
        "{ \"name\": \"a\", /* x */ \"objects\": [ /* open ] }",
        "scenes/a.jsonc:1:37: unterminated block comment (/* without */)",
    );
    check("{ \"name\": \"a\" } /", "scenes/a.jsonc:1:17: trailing characters");
    check("{ \"name\": 'a' }", "scenes/a.jsonc:1:11: name: expected value");
    check("{ \"name\": \"a\" \"b\" }", "scenes/a.jsonc:1:15: expected `,` or `}`");
}

#[test]
fn a_byte_order_mark_is_not_a_syntax_error() {
    let scene = load("\u{feff}{ \"name\": \"bom\" }").unwrap();
    assert_eq!(scene.name, "bom");
    // Positions after it still count bytes from the start of the line.
    check("\u{feff}{ \"name\": 1 }", "scenes/a.jsonc:1:14: name: expected a string, found 1");
}

#[test]
fn wrong_types_name_the_field_and_what_was_found() {
    check("{ \"objects\": {} }", "scenes/a.jsonc:1:14: objects: expected an array, found an object");
    check(
        "{ \"objects\": [ { \"children\": 3 } ] }",
        "scenes/a.jsonc:1:30: objects[0].children: expected an array, found 3",
    );
    check(
        "{ \"objects\": [ { \"cast_shadows\": \"yes\" } ] }",
        "scenes/a.jsonc:1:34: objects[0].cast_shadows: expected a boolean, found \"yes\"",
    );
    check(
        "{ \"post\": [ 3 ] }",
        "scenes/a.jsonc:1:13: post[0]: expected a post effect (an object with an effect), found 3",
    );
    check("{ \"post\": [ { \"strength\": 1 } ] }", "scenes/a.jsonc:1:13: post[0]: missing field \"effect\"");
    check(
        "{ \"environment\": { \"fog\": { \"density\": 1 } } }",
        "scenes/a.jsonc:1:27: environment.fog: missing field \"mode\"",
    );
}

#[test]
fn unknown_light_types_and_effects_list_the_choices() {
    check(
        "{ \"objects\": [ { \"light\": { \"type\": \"area\" } } ] }",
        "scenes/a.jsonc:1:37: objects[0].light.type: expected one of point, spot, directional, found \"area\"",
    );
    check(
        "{ \"post\": [ { \"effect\": \"glow\" } ] }",
        "scenes/a.jsonc:1:25: post[0].effect: expected one of sharpen, edges, ascii, fxaa, bloom, found \"glow\"",
    );
}

#[test]
fn out_of_range_lights_and_cameras() {
    check(
        "{ \"objects\": [ { \"light\": { \"type\": \"point\", \"range\": 0 } } ] }",
        "scenes/a.jsonc:1:55: objects[0].light.range: expected a number > 0, found 0",
    );
    check(
        "{ \"objects\": [ { \"light\": { \"type\": \"point\", \"color\": [-1, 0, 0] } } ] }",
        "scenes/a.jsonc:1:56: objects[0].light.color[0]: expected a number >= 0, found -1",
    );
    check(
        "{ \"objects\": [ { \"light\": { \"type\": \"spot\", \"outer_angle\": 90 } } ] }",
        "scenes/a.jsonc:1:60: objects[0].light.outer_angle: expected a half-angle below 90 degrees, found 90",
    );
    check(
        "{ \"objects\": [ { \"camera\": { \"fov\": 0 } } ] }",
        "scenes/a.jsonc:1:37: objects[0].camera.fov: expected a number > 0, found 0",
    );
    check(
        "{ \"objects\": [ { \"camera\": { \"fov\": 180 } } ] }",
        "scenes/a.jsonc:1:37: objects[0].camera.fov: expected a vertical angle below 180 degrees, found 180",
    );
    check(
        "{ \"objects\": [ { \"camera\": { \"near\": 1, \"far\": 1 } } ] }",
        "scenes/a.jsonc:1:48: objects[0].camera.far: expected a number > near (1), found 1",
    );
    check(
        "{ \"objects\": [ { \"camera\": { \"near\": 0 } } ] }",
        "scenes/a.jsonc:1:38: objects[0].camera.near: expected a number > 0, found 0",
    );
    check(
        "{ \"objects\": [ { \"camera\": { \"projection\": \"orthographic\", \"height\": 0 } } ] }",
        "scenes/a.jsonc:1:70: objects[0].camera.height: expected a number > 0, found 0",
    );
}

#[test]
fn out_of_range_settings_post_tonemap_and_environment() {
    check(
        "{ \"settings\": { \"shadow_map_size\": 0 } }",
        "scenes/a.jsonc:1:36: settings.shadow_map_size: expected a power of two from 256 to 8192, found 0",
    );
    check(
        "{ \"settings\": { \"shadow_map_size\": 1000000000 } }",
        "scenes/a.jsonc:1:36: settings.shadow_map_size: expected a power of two from 256 to 8192, found 1000000000",
    );
    check(
        "{ \"settings\": { \"shadow_map_size\": 1e9 } }",
        "scenes/a.jsonc:1:36: settings.shadow_map_size: expected a whole number >= 0, found 1e9 \
         (write whole numbers without a decimal point or exponent)",
    );
    check(
        "{ \"settings\": { \"shadow_map_size\": 5000000000 } }",
        "scenes/a.jsonc:1:36: settings.shadow_map_size: expected a whole number >= 0, found 5000000000 (at most 4294967295)",
    );
    check(
        "{ \"settings\": { \"cascades\": 0 } }",
        "scenes/a.jsonc:1:29: settings.cascades: expected 1 to 4 cascades, found 0",
    );
    check(
        "{ \"settings\": { \"ssao\": { \"samples\": 0 } } }",
        "scenes/a.jsonc:1:38: settings.ssao.samples: expected 1 to 64 samples, found 0",
    );
    check(
        "{ \"settings\": { \"max_anisotropy\": 0 } }",
        "scenes/a.jsonc:1:35: settings.max_anisotropy: expected 1 to 16, found 0",
    );
    check(
        "{ \"settings\": { \"shadow_distance\": 0 } }",
        "scenes/a.jsonc:1:36: settings.shadow_distance: expected a number > 0, found 0",
    );
    check(
        "{ \"post\": [ { \"effect\": \"ascii\", \"cell\": 0 } ] }",
        "scenes/a.jsonc:1:42: post[0].cell: expected a cell size from 4 to 64, found 0",
    );
    check(
        "{ \"post\": [ { \"effect\": \"ascii\", \"cell\": 8.5 } ] }",
        "scenes/a.jsonc:1:42: post[0].cell: expected a whole number >= 0, found 8.5",
    );
    check(
        "{ \"post\": [ { \"effect\": \"sharpen\", \"strength\": -1 } ] }",
        "scenes/a.jsonc:1:48: post[0].strength: expected a number from 0 to 1, found -1",
    );
    check(
        "{ \"tonemap\": { \"exposure\": 0 } }",
        "scenes/a.jsonc:1:28: tonemap.exposure: expected a number > 0, found 0",
    );
    check(
        "{ \"environment\": { \"ambient\": { \"intensity\": -1 } } }",
        "scenes/a.jsonc:1:46: environment.ambient.intensity: expected a number >= 0, found -1",
    );
    check(
        "{ \"environment\": { \"fog\": { \"mode\": \"exponential\", \"density\": -1 } } }",
        "scenes/a.jsonc:1:63: environment.fog.density: expected a number >= 0, found -1",
    );
}

#[test]
fn numbers_too_large_for_f32_say_so() {
    check(
        "{ \"objects\": [ { \"light\": { \"type\": \"point\", \"intensity\": 1e39 } } ] }",
        "scenes/a.jsonc:1:59: objects[0].light.intensity: expected a number >= 0, found 1e39, beyond the 3.4e38 limit of 32-bit floats",
    );
    check(
        "{ \"objects\": [ { \"camera\": { \"far\": 1e39 } } ] }",
        "scenes/a.jsonc:1:37: objects[0].camera.far: expected a number > 0, found 1e39, beyond the 3.4e38 limit of 32-bit floats",
    );
    check(
        "{ \"objects\": [ { \"rotation\": [-1e300, 0, 0] } ] }",
        "scenes/a.jsonc:1:31: objects[0].rotation[0]: expected a number, found -1e300, beyond the 3.4e38 limit of 32-bit floats",
    );
    check(
        "{ \"post\": [ { \"effect\": \"ascii\", \"cell\": 1e39 } ] }",
        "scenes/a.jsonc:1:42: post[0].cell: expected a whole number >= 0, found 1e39 \
         (write whole numbers without a decimal point or exponent)",
    );
}

#[test]
fn zero_and_denormal_scales_are_refused() {
    check(
        "{ \"objects\": [ { \"scale\": [1e-45, 1, 1] } ] }",
        "scenes/a.jsonc:1:28: objects[0].scale[0]: expected a non-zero number, found 1e-45",
    );
    check(
        "{ \"objects\": [ { \"children\": [ { \"scale\": [1, 1, 0] } ] } ] }",
        "scenes/a.jsonc:1:50: objects[0].children[0].scale[2]: expected a non-zero number, found 0",
    );
}

#[test]
fn duplicate_names_across_levels_and_self_references() {
    check(
        "{ \"objects\": [ { \"name\": \"a\", \"children\": [ { \"name\": \"a\" } ] } ] }",
        "scenes/a.jsonc:1:55: objects[0].children[0].name: expected a unique name, found \"a\" again (first at objects[0])",
    );
    check(
        "{ \"objects\": [ { \"name\": \"a\", \"behaviours\": [ { \"look_at_target\": { \"target\": \"a\" } } ] } ] }",
        "scenes/a.jsonc:1:79: objects[0].behaviours[0].look_at_target.target: expected another object's name, found \"a\" (itself)",
    );
    check(
        "{ \"objects\": [ { \"behaviours\": [ { \"spin\": { \"axis\": [0, 0, 0] } } ] } ] }",
        "scenes/a.jsonc:1:54: objects[0].behaviours[0].spin.axis: expected a non-zero axis, found [0, 0, 0]",
    );
}

#[test]
fn look_at_its_own_position_is_an_error_and_straight_up_is_finite() {
    check(
        "{ \"objects\": [ { \"position\": [1, 2, 3], \"look_at\": [1, 2, 3] } ] }",
        "scenes/a.jsonc:1:52: objects[0].look_at: expected a point away from the object's own position, found [1, 2, 3]",
    );
    // In world space: the child sits at x = 2, where it is told to look.
    check(
        "{ \"objects\": [ { \"position\": [1, 0, 0], \"children\": [ { \"position\": [1, 0, 0], \"look_at\": [2, 0, 0] } ] } ] }",
        "scenes/a.jsonc:1:91: objects[0].children[0].look_at: expected a point away from the object's own position, found [2, 0, 0]",
    );
    let scene = load("{ \"objects\": [ { \"name\": \"up\", \"look_at\": [0, 5, 0] } ] }").unwrap();
    let m = scene.hierarchy().world_matrix(scene.find("up").unwrap());
    assert!(m.is_finite(), "{m}");
    let forward = -m.z_axis.truncate();
    assert!((forward - glam::Vec3::Y).length() < 1e-5, "looks up: {forward}");
}

#[test]
fn material_files_report_their_own_file() {
    let err = |text: &str| parse_material_str(Path::new("scenes/materials/m.json"), text, "m").unwrap_err().to_string();
    assert_eq!(
        err("{ \"roughness\": \"high\" }"),
        "scenes/materials/m.json:1:16: roughness: expected a number from 0 to 1, found \"high\""
    );
    assert_eq!(err("{ \"albedo\": [1, 1, 1], }"), "scenes/materials/m.json:1:24: trailing comma");
    assert_eq!(err("{ /* never closed"), "scenes/materials/m.json:1:3: unterminated block comment (/* without */)");
    assert_eq!(
        err("{ \"shader\": \"toon\" }"),
        "scenes/materials/m.json:1:13: shader: expected pbr or unlit, found \"toon\""
    );
    assert_eq!(
        err("{ \"metallic\": 1e40 }"),
        "scenes/materials/m.json:1:15: metallic: expected a number from 0 to 1, found 1e40, beyond the 3.4e38 limit of 32-bit floats"
    );
    assert_eq!(err("[1]"), "scenes/materials/m.json:1:1: expected a material (an object), found an array");
    assert_eq!(err("\n  []"), "scenes/materials/m.json:2:3: expected a material (an object), found an array");
    check("[ { \"name\": 1 } ]", "scenes/a.jsonc:1:1: expected a scene (an object), found an array");
    check(
        "{ \"materials\": { \"a\": { \"albedo\": [1, 1] } } }",
        "scenes/a.jsonc:1:35: materials.a.albedo: expected an RGB or RGBA colour, found 2 elements",
    );
    check(
        "{ \"materials\": { \"a\": { \"alpha_cutoff\": 2 } } }",
        "scenes/a.jsonc:1:41: materials.a.alpha_cutoff: expected a number from 0 to 1, found 2",
    );
    check(
        "{ \"materials\": { \"a\": 5 } }",
        "scenes/a.jsonc:1:23: materials.a: expected a material file path or a material object, found 5",
    );
}

/// Deep recursion runs on a thread with a known stack, not whatever the test harness gives.
fn on_big_stack<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
    std::thread::Builder::new().stack_size(64 << 20).spawn(f).unwrap().join().unwrap()
}

#[test]
fn ten_thousand_levels_deep_load_and_report_errors_at_the_bottom() {
    on_big_stack(|| {
        let depth = 10_000;
        let open = "{ \"children\": [\n".repeat(depth);
        let close = "] }".repeat(depth);
        let scene =
            load(&format!("{{ \"objects\": [ {open}{{ \"name\": \"leaf\", \"position\": [0, 1, 0] }}{close} ] }}"))
                .unwrap();
        assert_eq!(scene.objects().count(), depth + 1);
        let leaf = scene.hierarchy().world_matrix(scene.find("leaf").unwrap());
        assert_eq!(leaf.w_axis, glam::Vec4::new(0.0, 1.0, 0.0, 1.0));
        let e = load(&format!("{{ \"objects\": [ {open}{{ \"scale\": 0 }}{close} ] }}")).unwrap_err();
        assert!(e.starts_with(&format!("scenes/a.jsonc:{}:", depth + 1)), "{}", &e[..200]);
        assert!(e.ends_with(".children[0].scale: expected a non-zero scale (a number or [x, y, z]), found 0"));
    });
}

#[test]
fn a_hundred_thousand_objects_wide_load() {
    let width = 100_000;
    let objects: Vec<String> =
        (0..width).map(|i| format!("{{ \"name\": \"o{i}\", \"position\": [{i}, 0, 0] }}")).collect();
    let text = format!("{{ \"objects\": [ {{ \"name\": \"root\", \"children\": [ {} ] }} ] }}", objects.join(",\n"));
    let scene = load(&text).unwrap();
    assert_eq!(scene.objects().count(), width + 1);
    let last = scene.hierarchy().world_matrix(scene.find("o99999").unwrap());
    assert_eq!(last.w_axis.x, 99999.0);
    // And a duplicate at the far end is still found, on its own line.
    let dup = text.replacen("\"o99999\"", "\"o5\"", 1);
    assert_eq!(
        load(&dup).unwrap_err(),
        format!(
            "scenes/a.jsonc:{width}:11: objects[0].children[99999].name: expected a unique name, found \"o5\" again (first at objects[0].children[5])"
        )
    );
}
