//! Loading scenes from files: materials (inline and files), OBJ + MTL, fallbacks with one warning,
//! draws, lights and cameras with world transforms, time.

use glam::{Vec3, Vec4};
use piazza::assets::{Assets, TextureUsage};
use piazza::scene::{check_scene, LightKind, ObjectKind, Scene};
use std::path::{Path, PathBuf};

fn data(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(p)
}

#[test]
fn full_scene_resolves_materials_meshes_and_textures_once() {
    let mut assets = Assets::new();
    let scene = Scene::load(&data("scenes/full.jsonc"), &mut assets).unwrap();
    assert_eq!(scene.name, "Full");
    // red and also_red name one file: one material.
    assert_eq!(scene.materials["red"], scene.materials["also_red"]);
    let red = assets.material(scene.materials["red"]);
    assert_eq!(red.albedo, Vec4::new(0.8, 0.1, 0.1, 1.0));
    let checker = red.albedo_map.expect("red has an albedo map");
    assert_eq!(assets.texture(checker).width, 4);
    assert!(assets.texture(checker).srgb);
    // quad.obj is named twice but loaded once.
    let meshes: Vec<_> = scene
        .objects()
        .filter_map(|o| match &o.kind {
            ObjectKind::Mesh(m) => Some(m.mesh),
            _ => None,
        })
        .collect();
    assert_eq!(meshes[0], meshes[1]);
    // The same checker.png is shared by the MTL's map_Kd and red.json's albedo_map.
    let draws = scene.draws(&assets);
    let quad_draws: Vec<_> = draws.iter().filter(|d| d.mesh == meshes[0]).collect();
    assert_eq!(quad_draws.len(), 4, "two objects x two submeshes");
    let textured = assets.material(quad_draws[0].material);
    assert_eq!(textured.name, "textured");
    assert_eq!(textured.albedo_map, Some(checker));
    assert_eq!(quad_draws[2].material, scene.materials["red"], "the object's material overrides the MTL");
    assert!(!quad_draws[0].flips_winding && quad_draws[2].flips_winding, "negative x scale mirrors");
    let plain = draws.iter().find(|d| scene.object(d.node).name == "plain").unwrap();
    assert_eq!(plain.material, assets.default_material());
}

#[test]
fn missing_textures_fall_back_visibly_with_one_warning_naming_file_and_material() {
    let mut assets = Assets::new();
    let scene = Scene::load(&data("scenes/full.jsonc"), &mut assets).unwrap();
    let ghost = assets.material(scene.materials["ghost"]);
    let albedo = assets.texture(ghost.albedo_map.unwrap());
    assert_eq!(albedo.name, "fallback:checker");
    assert_eq!(&albedo.mips[0].data[..4], &[255, 0, 255, 255], "magenta checker");
    assert_eq!(assets.texture(ghost.normal_map.unwrap()).name, "fallback:flat-normal");
    let scene_file = data("scenes/full.jsonc");
    let ghost_warnings: Vec<&String> = scene.warnings.iter().filter(|w| w.contains("\"ghost\"")).collect();
    assert_eq!(
        ghost_warnings[0],
        &format!(
            "{}: material \"ghost\": cannot load texture {}: cannot read: No such file or directory (os error 2); using fallback:checker",
            scene_file.display(),
            data("scenes/missing/ghost.png").display()
        )
    );
    assert_eq!(
        ghost_warnings.len(),
        2,
        "one per missing file, though two objects use the material: {ghost_warnings:?}"
    );
}

#[test]
fn a_greyscale_bump_map_is_detected_and_dropped_with_a_warning() {
    let mut assets = Assets::new();
    let scene = Scene::load(&data("scenes/full.jsonc"), &mut assets).unwrap();
    let plain = assets.materials().find(|(_, m)| m.name == "plain").unwrap().1;
    assert_eq!(plain.normal_map, None);
    let expected = format!(
        "{}: material \"plain\": bump map {} is a greyscale height map, not a normal map; ignored",
        data("meshes/quad.mtl").display(),
        data("meshes/textures/height.png").display()
    );
    assert!(scene.warnings.contains(&expected), "{:#?}", scene.warnings);
    let textured = assets.materials().find(|(_, m)| m.name == "textured").unwrap().1;
    let normal = assets.texture(textured.normal_map.unwrap());
    assert!(!normal.srgb && normal.name.ends_with("normal.png"));
}

#[test]
fn the_skybox_is_a_six_face_cube_map_in_vulkan_layer_order() {
    let mut assets = Assets::new();
    let scene = Scene::load(&data("scenes/full.jsonc"), &mut assets).unwrap();
    let sky = assets.texture(scene.skybox.unwrap());
    assert_eq!((sky.layers, sky.width, sky.height), (6, 2, 2));
    let face = |i: usize| &sky.mips[0].data[i * 16..i * 16 + 3];
    let expected: [[u8; 3]; 6] = [[255, 0, 0], [0, 255, 255], [0, 255, 0], [255, 0, 255], [0, 0, 255], [255, 255, 0]];
    for (i, e) in expected.iter().enumerate() {
        assert_eq!(face(i), e, "layer {i} (px, nx, py, ny, pz, nz)");
    }
    assert_eq!(sky.mips.len(), 2);
}

#[test]
fn a_missing_skybox_warns_and_uses_the_sky_colour() {
    let mut assets = Assets::new();
    let scene = Scene::load(&data("scenes/missing_sky.jsonc"), &mut assets).unwrap();
    let sky = assets.texture(scene.skybox.unwrap());
    assert_eq!((sky.layers, &sky.mips[0].data[..4]), (6, &[0u8, 0, 255, 255][..]));
    let expected = format!(
        "{}: environment.skybox: no px.png, px.jpg or px.tga in {}; using the sky colour",
        data("scenes/missing_sky.jsonc").display(),
        data("scenes/no_such_sky").display()
    );
    assert_eq!(scene.warnings, [expected]);
}

#[test]
fn a_broken_material_file_reports_its_own_file_line_and_column() {
    let e = Scene::load(&data("scenes/broken_material.jsonc"), &mut Assets::new()).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!(
            "{}:4:16: roughness: expected a number from 0 to 1, found \"high\"",
            data("scenes/materials/broken.json").display()
        )
    );
}

#[test]
fn lights_and_cameras_come_with_world_transforms() {
    let mut assets = Assets::new();
    let scene = Scene::load(&data("scenes/full.jsonc"), &mut assets).unwrap();
    let sun = scene.lights().next().unwrap();
    assert_eq!(sun.light.kind, LightKind::Directional);
    assert!((sun.direction - Vec3::NEG_Y).length() < 1e-5, "pitched -90: shines straight down, {}", sun.direction);
    let cam = scene.camera(&assets);
    assert_eq!(cam.world.w_axis.truncate(), Vec3::new(0.0, 0.0, 5.0));
    assert_eq!(scene.cameras().count(), 1);
}

#[test]
fn a_scene_without_a_camera_gets_one_that_frames_it() {
    let mut assets = Assets::new();
    let scene = Scene::load(&data("scenes/missing_sky.jsonc"), &mut assets).unwrap();
    assert!(scene.active_camera_node().is_none());
    let cam = scene.camera(&assets);
    let vp = cam.view_projection(1.0);
    let b = scene.bounds(&assets);
    for corner in [b.min, b.max, Vec3::new(b.min.x, b.max.y, b.min.z)] {
        let ndc = vp.project_point3(corner);
        assert!(ndc.x.abs() <= 1.0 && ndc.y.abs() <= 1.0 && (0.0..=1.0).contains(&ndc.z), "{corner} -> {ndc}");
    }
}

#[test]
fn behaviours_make_time_reproducible_however_it_is_reached() {
    let text = r#"{ "objects": [ { "name": "a", "position": [2, 0, 0],
        "behaviours": [ { "orbit": { "speed": 36 } }, { "bob": { "amplitude": 1, "speed": 90 } } ] } ] }"#;
    let load = || Scene::from_str(Path::new("t.jsonc"), text, &mut Assets::new(), &Default::default()).unwrap();
    let mut stepped = load();
    for _ in 0..150 {
        stepped.step();
    }
    let mut jumped = load();
    jumped.advance_to(2.5);
    assert_eq!(stepped.time(), 2.5);
    let a = stepped.find("a").unwrap();
    assert_eq!(stepped.hierarchy().position(a), jumped.hierarchy().position(a));
    // 2.5 s at 36 deg/s is 90 degrees about +Y: (2, 0, 0) -> (0, 0, -2); bob at 225 degrees.
    let p = jumped.hierarchy().position(a);
    assert!((p - Vec3::new(0.0, (225f32).to_radians().sin(), -2.0)).length() < 1e-4, "{p}");
}

#[test]
fn the_turntable_script_moves_the_camera_around_the_origin() {
    let text = r#"{ "script": "turntable", "objects": [ { "name": "c", "position": [0, 0, 10], "camera": {} } ] }"#;
    let mut scene =
        Scene::from_str(Path::new("t.jsonc"), text, &mut Assets::new(), &piazza::scene::ScriptRegistry::builtin())
            .unwrap();
    scene.advance_to(9.0);
    let c = scene.find("c").unwrap();
    let p = scene.hierarchy().position(c);
    assert!((p.length() - 10.0).abs() < 1e-3 && p.x.abs() > 1.0, "{p}");
    assert!((scene.hierarchy().forward(c) - (-p.normalize())).length() < 1e-4);
}

#[test]
fn set_active_camera_picks_by_name_or_says_which_exist() {
    let text = r#"{ "objects": [ { "name": "a", "camera": {} }, { "name": "b", "camera": {} }, { "name": "x" } ] }"#;
    let mut scene = Scene::from_str(Path::new("t.jsonc"), text, &mut Assets::new(), &Default::default()).unwrap();
    assert_eq!(scene.object(scene.active_camera_node().unwrap()).name, "a");
    scene.set_active_camera("b").unwrap();
    assert_eq!(scene.object(scene.active_camera_node().unwrap()).name, "b");
    assert_eq!(scene.set_active_camera("x").unwrap_err(), "t.jsonc: no camera named \"x\" (cameras: a, b)");
}

#[test]
fn check_passes_on_every_shipped_scene_and_reports_errors() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap().flatten() {
        let p = entry.path();
        if p.extension().is_some_and(|e| e == "jsonc") {
            let report = check_scene(&p);
            assert!(report.is_ok(), "{}: {:?}", p.display(), report.errors);
            assert!(report.warnings.is_empty(), "{}: {:?}", p.display(), report.warnings);
            println!("{}", report.summary);
            n += 1;
        }
    }
    assert!(n >= 1);
    let report = check_scene(&data("scenes/broken_material.jsonc"));
    assert!(!report.is_ok());
    assert!(report.errors[0].contains("broken.json:4:16: roughness"), "{:?}", report.errors);
    let full = check_scene(&data("scenes/full.jsonc"));
    assert!(full.summary.contains("objects:   7 (1 camera, 1 light, 5 mesh)"), "{}", full.summary);
    assert!(full.is_ok() && full.warnings.len() >= 3);
}

#[test]
fn texture_usage_decides_colour_space() {
    assert!(TextureUsage::Color.is_srgb());
    assert!(!TextureUsage::Normal.is_srgb() && !TextureUsage::Data.is_srgb());
}
