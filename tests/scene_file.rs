//! Scene-file errors, asserted by their exact text: file:line:col, field path, expected/found.

use piazza::assets::Assets;
use piazza::scene::{Scene, ScriptRegistry};
use std::path::Path;

fn load(text: &str) -> Result<Scene, String> {
    Scene::from_str(Path::new("scenes/a.jsonc"), text, &mut Assets::new(), &ScriptRegistry::builtin())
        .map_err(|e| e.to_string())
}

fn error(text: &str) -> String {
    match load(text) {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(e) => e,
    }
}

#[track_caller]
fn check(text: &str, expected: &str) {
    assert_eq!(error(text), expected, "for:\n{text}");
}

#[test]
fn unknown_enum_value_names_the_choices_at_the_value() {
    let text = "{\n  \"objects\": [ {}, {},\n    { \"light\": { \"type\": \"sun\" } } ]\n}";
    check(text, "scenes/a.jsonc:3:26: objects[2].light.type: expected one of point, spot, directional, found \"sun\"");
}

#[test]
fn line_and_column_stay_exact_after_multi_line_block_comments() {
    let text = "{ /* one\n two\n three */ \"objects\": [\n  // a line comment\n  { /* x */ \"light\": { \"type\": \"sun\" } } ] }";
    check(text, "scenes/a.jsonc:5:32: objects[0].light.type: expected one of point, spot, directional, found \"sun\"");
    let text = "/*\n\n\n*/{\"objects\": [{\"name\": 1}]}";
    check(text, "scenes/a.jsonc:4:25: objects[0].name: expected a string, found 1");
}

#[test]
fn unknown_field_points_at_its_key_and_lists_the_fields() {
    check(
        "{ \"objects\": [ { \"colour\": 1 } ] }",
        "scenes/a.jsonc:1:18: objects[0].colour: expected one of name, position, rotation, scale, look_at, mesh, gltf, animation, variant, \
         material, cast_shadows, light, camera, behaviours, children, found unknown field \"colour\"",
    );
    check("{ \"nmae\": \"x\" }", "scenes/a.jsonc:1:3: nmae: expected one of name, environment, tonemap, post, settings, materials, script, objects, found unknown field \"nmae\"");
}

#[test]
fn wrong_array_lengths_and_element_types() {
    check(
        "{ \"objects\": [ { \"position\": [1, 2] } ] }",
        "scenes/a.jsonc:1:30: objects[0].position: expected an array of 3 numbers, found 2 elements",
    );
    check(
        "{ \"objects\": [ { \"position\": [1, \"a\", 3] } ] }",
        "scenes/a.jsonc:1:34: objects[0].position[1]: expected a number, found \"a\"",
    );
    check(
        "{ \"objects\": [ { \"position\": [1e39, 0, 0] } ] }",
        "scenes/a.jsonc:1:31: objects[0].position[0]: expected a number, found 1e39, beyond the 3.4e38 limit of 32-bit floats",
    );
    check(
        "{ \"objects\": [ { \"light\": [] } ] }",
        "scenes/a.jsonc:1:27: objects[0].light: expected a light (an object with a type), found an array",
    );
}

#[test]
fn zero_scale_and_bad_rotations_are_refused_where_written() {
    check(
        "{ \"objects\": [ { \"scale\": [1, 0, 1] } ] }",
        "scenes/a.jsonc:1:31: objects[0].scale[1]: expected a non-zero number, found 0",
    );
    check(
        "{ \"objects\": [ { \"scale\": 0 } ] }",
        "scenes/a.jsonc:1:27: objects[0].scale: expected a non-zero scale (a number or [x, y, z]), found 0",
    );
    check(
        "{ \"objects\": [ { \"rotation\": { \"quat\": [0, 0, 0, 0] } } ] }",
        "scenes/a.jsonc:1:40: objects[0].rotation.quat: expected a quaternion [x, y, z, w] of non-zero length, found zero",
    );
    check(
        "{ \"objects\": [ { \"rotation\": \"up\" } ] }",
        "scenes/a.jsonc:1:30: objects[0].rotation: expected Euler degrees [x, y, z] or {\"quat\": [x, y, z, w]}, found \"up\"",
    );
}

#[test]
fn missing_and_duplicate_fields() {
    check("{ \"objects\": [ { \"light\": {} } ] }", "scenes/a.jsonc:1:27: objects[0].light: missing field \"type\"");
    check(
        "{ \"objects\": [ { \"light\": { \"type\": \"point\", \"type\": \"spot\" } } ] }",
        "scenes/a.jsonc:1:27: objects[0].light: duplicate field \"type\"",
    );
    check("{ \"materials\": { \"a\": {}, \"a\": {} } }", "scenes/a.jsonc:1:16: materials: duplicate entry \"a\"");
}

#[test]
fn names_are_unique_and_references_must_exist() {
    check(
        "{ \"objects\": [ { \"name\": \"a\" }, { \"name\": \"a\" } ] }",
        "scenes/a.jsonc:1:43: objects[1].name: expected a unique name, found \"a\" again (first at objects[0])",
    );
    check(
        "{ \"materials\": { \"red\": {}, \"blue\": {} }, \"objects\": [ { \"mesh\": \"builtin:cube\", \"material\": \"green\" } ] }",
        "scenes/a.jsonc:1:94: objects[0].material: expected one of blue, red, found \"green\"",
    );
    check(
        "{ \"objects\": [ { \"behaviours\": [ { \"look_at_target\": { \"target\": \"x\" } } ] } ] }",
        "scenes/a.jsonc:1:66: objects[0].behaviours[0].look_at_target.target: expected the name of an object in this scene, found \"x\"",
    );
    check(
        "{ \"script\": \"surreal_demo\" }",
        "scenes/a.jsonc:1:13: script: expected a registered script (piazza, turntable), found \"surreal_demo\"",
    );
}

#[test]
fn meshes_and_kinds() {
    check(
        "{ \"objects\": [ { \"mesh\": \"builtin:teapot\" } ] }",
        "scenes/a.jsonc:1:26: objects[0].mesh: expected one of builtin:cube, builtin:sphere, builtin:plane, builtin:cylinder, \
         builtin:cone, builtin:torus, found \"builtin:teapot\"",
    );
    check(
        "{ \"objects\": [ { \"mesh\": \"builtin:cube\", \"light\": { \"type\": \"point\" } } ] }",
        "scenes/a.jsonc:1:42: objects[0].light: expected at most one of mesh, gltf, light, camera, found mesh and light",
    );
    check(
        "{ \"objects\": [ { \"material\": \"x\" } ] }",
        "scenes/a.jsonc:1:18: objects[0].material: material needs a mesh on the same object",
    );
    check(
        "{ \"objects\": [ { \"mesh\": \"missing.obj\" } ] }",
        "scenes/a.jsonc:1:26: objects[0].mesh: cannot load scenes/missing.obj: cannot read: No such file or directory (os error 2)",
    );
}

#[test]
fn lights_and_cameras_are_checked_against_their_type() {
    check(
        "{ \"objects\": [ { \"light\": { \"type\": \"directional\", \"range\": 3 } } ] }",
        "scenes/a.jsonc:1:52: objects[0].light.range: a directional light has no range",
    );
    check(
        "{ \"objects\": [ { \"light\": { \"type\": \"spot\", \"inner_angle\": 40, \"outer_angle\": 30 } } ] }",
        "scenes/a.jsonc:1:60: objects[0].light.inner_angle: expected at most outer_angle (30), found 40",
    );
    check(
        "{ \"objects\": [ { \"light\": { \"type\": \"point\", \"intensity\": -1 } } ] }",
        "scenes/a.jsonc:1:59: objects[0].light.intensity: expected a number >= 0, found -1",
    );
    check(
        "{ \"objects\": [ { \"camera\": { \"near\": 1, \"far\": 0.5 } } ] }",
        "scenes/a.jsonc:1:48: objects[0].camera.far: expected a number > near (1), found 0.5",
    );
    check(
        "{ \"objects\": [ { \"camera\": { \"fov\": 200 } } ] }",
        "scenes/a.jsonc:1:37: objects[0].camera.fov: expected a vertical angle below 180 degrees, found 200",
    );
    check(
        "{ \"objects\": [ { \"camera\": { \"projection\": \"orthographic\", \"fov\": 60 } } ] }",
        "scenes/a.jsonc:1:60: objects[0].camera.fov: an orthographic camera has no fov (use height)",
    );
}

#[test]
fn behaviours_post_settings_and_environment() {
    check(
        "{ \"objects\": [ { \"behaviours\": [ { \"wobble\": {} } ] } ] }",
        "scenes/a.jsonc:1:34: objects[0].behaviours[0]: expected one of spin, orbit, bob, look_at_target, found \"wobble\"",
    );
    check(
        "{ \"objects\": [ { \"behaviours\": [ { \"spin\": { \"speed\": \"fast\" } } ] } ] }",
        "scenes/a.jsonc:1:55: objects[0].behaviours[0].spin.speed: expected a number, found \"fast\"",
    );
    check(
        "{ \"post\": [ { \"effect\": \"sharpen\", \"cell\": 3 } ] }",
        "scenes/a.jsonc:1:36: post[0].cell: the sharpen effect takes strength, found cell",
    );
    check(
        "{ \"post\": [ { \"effect\": \"blur\" } ] }",
        "scenes/a.jsonc:1:25: post[0].effect: expected one of sharpen, edges, ascii, fxaa, bloom, found \"blur\"",
    );
    check(
        "{ \"post\": [ { \"effect\": \"ascii\", \"cell\": 2 } ] }",
        "scenes/a.jsonc:1:42: post[0].cell: expected a cell size from 4 to 64, found 2",
    );
    check(
        "{ \"settings\": { \"shadow_map_size\": 1000 } }",
        "scenes/a.jsonc:1:36: settings.shadow_map_size: expected a power of two from 256 to 8192, found 1000",
    );
    check(
        "{ \"settings\": { \"cascades\": -1 } }",
        "scenes/a.jsonc:1:29: settings.cascades: expected a whole number >= 0, found -1",
    );
    check("{ \"tonemap\": { \"operator\": \"filmic\" } }", "scenes/a.jsonc:1:28: tonemap.operator: expected one of none, reinhard, aces, agx, uncharted2, khronos_neutral, aces_hill, aces_hill_exposure_boost, found \"filmic\"");
    check(
        "{ \"environment\": { \"fog\": { \"mode\": \"linear\", \"density\": 1 } } }",
        "scenes/a.jsonc:1:47: environment.fog.density: linear fog has no density",
    );
    check(
        "{ \"environment\": { \"fog\": { \"mode\": \"linear\", \"start\": 5, \"end\": 2 } } }",
        "scenes/a.jsonc:1:66: environment.fog.end: expected a number > start (5), found 2",
    );
    check(
        "{ \"materials\": { \"a\": { \"roughness\": 2 } } }",
        "scenes/a.jsonc:1:38: materials.a.roughness: expected a number from 0 to 1, found 2",
    );
    check(
        "{ \"materials\": { \"a\": \"nope.json\" } }",
        "scenes/a.jsonc:1:23: materials.a: cannot read material file scenes/nope.json: no such file",
    );
}

#[test]
fn syntax_errors_keep_the_parsers_position() {
    check("{ \"objects\": [ ,] }", "scenes/a.jsonc:1:16: objects[0]: expected value");
    check("{ \"objects\": [ ] } x", "scenes/a.jsonc:1:20: trailing characters");
    check("{\n  \"name\": \"a\",\n}", "scenes/a.jsonc:3:1: trailing comma");
    check("", "scenes/a.jsonc:1:1: end of file while parsing a value");
    check("[]", "scenes/a.jsonc:1:1: expected a scene (an object), found an array");
    check("{\n  /* open", "scenes/a.jsonc:2:3: unterminated block comment (/* without */)");
}

#[test]
fn thousands_of_levels_deep_parse_and_report_errors_at_the_bottom() {
    let depth = 5000;
    let open = "{ \"children\": [\n".repeat(depth);
    let close = "] }".repeat(depth);
    let scene = load(&format!("{{ \"objects\": [ {open}{{ \"name\": \"leaf\" }}{close} ] }}")).unwrap();
    assert_eq!(scene.objects().count(), depth + 1);
    let leaf = scene.find("leaf").unwrap();
    assert_eq!(scene.hierarchy().world_matrix(leaf), glam::Mat4::IDENTITY);

    let e = error(&format!("{{ \"objects\": [ {open}{{ \"light\": {{ \"type\": \"sun\" }} }}{close} ] }}"));
    let expected_path = format!("objects[0]{}", ".children[0]".repeat(depth));
    assert_eq!(
        e,
        format!(
            "scenes/a.jsonc:{}:22: {expected_path}.light.type: expected one of point, spot, directional, found \"sun\"",
            depth + 1
        )
    );
}

#[test]
fn a_valid_scene_needs_no_fields_at_all() {
    let scene = load("// nothing but a comment\n{}").unwrap();
    assert_eq!(scene.objects().count(), 0);
    assert_eq!(scene.name, "a");
}

#[test]
fn shadow_and_ssao_settings_parse_and_are_range_checked() {
    let text = r#"{ "settings": { "shadow_filter": 1, "shadow_distance": 40, "ssao": { "half_res": true } },
        "objects": [ { "name": "sun", "light": { "type": "directional", "shadows": true, "shadow_bias": 0.05, "shadow_normal_bias": 1.0 } } ] }"#;
    let scene = load(text).unwrap();
    assert_eq!(
        (scene.settings.shadow_filter, scene.settings.shadow_distance, scene.settings.ssao.half_res),
        (1, 40.0, true)
    );
    let light = scene.lights().next().unwrap().light;
    assert_eq!((light.shadow_bias, light.shadow_normal_bias), (0.05, 1.0));
    let err = error(r#"{ "settings": { "shadow_filter": 9 } }"#);
    assert!(err.contains("settings.shadow_filter: expected a PCF radius from 0 (hard) to 4 texels, found 9"), "{err}");
}

#[test]
fn soft_shadows_parse_per_light_kind_and_are_checked() {
    let text = r#"{ "objects": [
        { "name": "sun", "light": { "type": "directional", "shadows": true, "soft": { "size": 3 } } },
        { "name": "lamp", "light": { "type": "point", "shadows": true, "soft": { "size": 0.3 } } },
        { "name": "plain", "light": { "type": "spot", "shadows": true } } ] }"#;
    let scene = load(text).unwrap();
    let soft: Vec<Option<f32>> = scene.lights().map(|l| l.light.soft.map(|s| s.size)).collect();
    assert_eq!(soft, vec![Some(3f32.to_radians()), Some(0.3), None], "the sun's angle in radians, sizes in metres");
    let err = error(r#"{ "objects": [ { "name": "l", "light": { "type": "point", "soft": { "size": 0 } } } ] }"#);
    assert!(err.contains("objects[0].light.soft.size: expected a number > 0, found 0"), "{err}");
    let err = error(r#"{ "objects": [ { "name": "l", "light": { "type": "point", "soft": { "radius": 1 } } } ] }"#);
    assert!(err.contains("objects[0].light.soft") && err.contains("radius"), "{err}");
    let err =
        error(r#"{ "objects": [ { "name": "l", "light": { "type": "directional", "soft": { "size": 60 } } } ] }"#);
    assert!(
        err.contains("objects[0].light.soft.size: expected a directional light's angular diameter below 45"),
        "{err}"
    );
}

#[test]
fn height_fog_parses_with_defaults() {
    let text =
        r#"{ "environment": { "fog": { "mode": "exponential", "density": 0.01, "height": { "falloff": 0.5 } } } }"#;
    let h = load(text).unwrap().environment.fog.unwrap().height.unwrap();
    assert_eq!((h.base, h.falloff, h.density), (0.0, 0.5, 0.05));
    let err = error(r#"{ "environment": { "fog": { "mode": "linear", "height": { "falloff": 0 } } } }"#);
    assert!(err.contains("environment.fog.height.falloff: expected a number > 0, found 0"), "{err}");
}

#[test]
fn bloom_takes_intensity_and_radius_once_and_refuses_what_is_out_of_range() {
    use piazza::scene::PostEffect;
    let scene = load("{ \"post\": [ { \"effect\": \"fxaa\" }, { \"effect\": \"bloom\", \"radius\": 2 } ] }").unwrap();
    assert_eq!(scene.post, vec![PostEffect::Fxaa, PostEffect::Bloom { intensity: 0.04, radius: 2.0 }]);
    check(
        "{ \"post\": [ { \"effect\": \"bloom\", \"radius\": 6 } ] }",
        "scenes/a.jsonc:1:44: post[0].radius: expected a radius above 0 and at most 4 texels, found 6",
    );
    check(
        "{ \"post\": [ { \"effect\": \"bloom\", \"intensity\": 1.5 } ] }",
        "scenes/a.jsonc:1:47: post[0].intensity: expected a number from 0 to 1, found 1.5",
    );
    check(
        "{ \"post\": [ { \"effect\": \"bloom\", \"strength\": 1 } ] }",
        "scenes/a.jsonc:1:34: post[0].strength: the bloom effect takes intensity, radius, found strength",
    );
    check(
        "{ \"post\": [ { \"effect\": \"bloom\" }, { \"effect\": \"bloom\" } ] }",
        "scenes/a.jsonc:1:48: post[1].effect: expected at most one bloom effect (post[0] is one already), found a second",
    );
}

#[test]
fn ascii_palettes_are_read_by_name_or_as_a_list_and_checked() {
    use piazza::scene::environment::{NamedPalette, Palette, PostEffect};
    let palette_of = |text: &str| match load(text).expect("a valid scene").post[0] {
        PostEffect::Ascii(a) => a.palette,
        other => panic!("expected ascii, got {other:?}"),
    };
    assert_eq!(palette_of(r#"{ "post": [ { "effect": "ascii" } ] }"#), Palette::Levels(6));
    assert_eq!(palette_of(r#"{ "post": [ { "effect": "ascii", "levels": 3 } ] }"#), Palette::Levels(3));
    assert_eq!(
        palette_of(r#"{ "post": [ { "effect": "ascii", "palette": "pico8" } ] }"#),
        Palette::Named(NamedPalette::Pico8)
    );
    match palette_of(r#"{ "post": [ { "effect": "ascii", "palette": [[0, 0, 0], [1, 0.5, 0], [1, 1, 1]] } ] }"#) {
        Palette::List(list) => assert_eq!(list.colors()[1], glam::Vec3::new(1.0, 0.5, 0.0)),
        other => panic!("expected a list, got {other:?}"),
    }
    check(
        r#"{ "post": [ { "effect": "ascii", "palette": "vga" } ] }"#,
        "scenes/a.jsonc:1:45: post[0].palette: expected one of cga, ega, pico8, gameboy, found \"vga\"",
    );
    check(
        r#"{ "post": [ { "effect": "ascii", "palette": [[0, 0, 0], [1, 2, 0]] } ] }"#,
        "scenes/a.jsonc:1:57: post[0].palette[1]: expected a displayable colour (each channel 0 to 1), found [1, 2, 0]",
    );
    check(
        r#"{ "post": [ { "effect": "ascii", "palette": [[0, 0, 0]] } ] }"#,
        "scenes/a.jsonc:1:45: post[0].palette: expected 2 to 64 colours, found 1",
    );
    check(
        r#"{ "post": [ { "effect": "ascii", "palette": [[0, 0]] } ] }"#,
        "scenes/a.jsonc:1:46: post[0].palette[0]: expected an RGB colour [r, g, b], found 2 elements",
    );
    check(
        r#"{ "post": [ { "effect": "ascii", "levels": 4, "palette": "cga" } ] }"#,
        "scenes/a.jsonc:1:47: post[0].palette: give levels or a palette, not both",
    );
    check(
        r#"{ "post": [ { "effect": "edges", "palette": "cga" } ] }"#,
        "scenes/a.jsonc:1:34: post[0].palette: the edges effect takes threshold, color, found palette",
    );
}
