//! The scene file's `environment.map` and its fields: defaults, values, and errors for a
//! missing or malformed .hdr that name the scene position, the field and the file.

use piazza::assets::environment::{encode_hdr, load_environment, EnvironmentImage};
use piazza::assets::Assets;
use piazza::scene::{Background, Scene, ScriptRegistry};
use std::path::{Path, PathBuf};

fn load(dir: &Path, text: &str) -> Result<Scene, String> {
    Scene::from_str(&dir.join("a.jsonc"), text, &mut Assets::new(), &ScriptRegistry::builtin())
        .map_err(|e| e.to_string())
}

/// A fresh folder holding `files` (name, bytes).
fn folder(tag: &str, files: &[(&str, Vec<u8>)]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("piazza-scene-ibl-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    for (name, bytes) in files {
        std::fs::write(dir.join(name), bytes).unwrap();
    }
    dir
}

fn studio_bytes() -> Vec<u8> {
    encode_hdr(&EnvironmentImage::from_fn("t", 32, 16, |d| glam::Vec3::splat(1.0 + d.y))).unwrap()
}

#[test]
fn map_fields_have_documented_defaults_and_read_their_values() {
    let dir = folder("fields", &[("sky.hdr", studio_bytes())]);
    let scene = load(&dir, r#"{ "environment": { "map": "sky.hdr" } }"#).unwrap();
    let env = &scene.environment;
    assert_eq!(env.map.as_deref(), Some(dir.join("sky.hdr").as_path()));
    assert_eq!((env.intensity, env.rotation, env.background, env.background_blur), (1.0, 0.0, Background::Map, 0.5));
    let map = scene.environment_map.as_ref().expect("the map is decoded at load");
    assert_eq!((map.width, map.height), (32, 16));

    let text = r#"{ "environment": { "map": "sky.hdr", "intensity": 2.5, "rotation": -90, "background": "blur", "background_blur": 0.25 } }"#;
    let env = load(&dir, text).unwrap().environment;
    assert_eq!(
        (env.intensity, env.rotation, env.background, env.background_blur),
        (2.5, -90.0, Background::Blur, 0.25)
    );
    assert!(load(&dir, r#"{ "environment": {} }"#).unwrap().environment_map.is_none());
}

#[test]
fn bad_fields_are_errors_at_their_position() {
    let dir = folder("bad-fields", &[("sky.hdr", studio_bytes())]);
    let e = load(&dir, r#"{ "environment": { "map": "sky.hdr", "background": "fog" } }"#).unwrap_err();
    assert!(e.contains(":1:") && e.contains("environment.background") && e.contains("fog"), "{e}");
    let e = load(&dir, r#"{ "environment": { "map": "sky.hdr", "background_blur": 2 } }"#).unwrap_err();
    assert!(e.contains("environment.background_blur"), "{e}");
    let e = load(&dir, r#"{ "environment": { "map": "sky.hdr", "intensity": -1 } }"#).unwrap_err();
    assert!(e.contains("environment.intensity"), "{e}");
}

#[test]
fn missing_or_malformed_hdr_files_are_errors_naming_the_file_and_what_is_wrong() {
    let good = studio_bytes();
    let dir = folder(
        "malformed",
        &[
            ("empty.hdr", Vec::new()),
            ("png.hdr", b"\x89PNG\r\n\x1a\nnot an hdr".to_vec()),
            ("cut.hdr", good[..good.len() / 2].to_vec()),
            ("header.hdr", b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n".to_vec()),
        ],
    );
    for (file, what) in [
        ("nope.hdr", "cannot read"),
        ("empty.hdr", "size 0"),
        ("png.hdr", "not a Radiance"),
        ("cut.hdr", "truncated"),
        ("header.hdr", "Radiance header"),
    ] {
        let text = format!(r#"{{ "environment": {{ "map": "{file}" }} }}"#);
        let e = load(&dir, &text).unwrap_err();
        let path = dir.join(file).display().to_string();
        assert!(e.starts_with(&format!("{}:1:", dir.join("a.jsonc").display())), "{e}");
        assert!(e.contains("environment.map") && e.contains(&path) && e.contains(what), "{file}: {e}");
        // The loader on its own says the same, without panicking.
        let direct = load_environment(&dir.join(file)).unwrap_err().to_string();
        assert!(direct.contains(&path) && direct.contains(what), "{direct}");
    }
}

#[test]
fn the_shipped_studio_map_decodes() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/env/studio.hdr");
    let map = load_environment(&path).unwrap();
    assert_eq!((map.width, map.height), (piazza::assets::gen::studio::WIDTH, piazza::assets::gen::studio::HEIGHT));
    let brightest = map.texels.iter().map(|t| t[0].max(t[1]).max(t[2])).fold(0.0, f32::max);
    assert!(brightest > 5.0, "the softboxes are HDR: brightest texel {brightest}");
}

#[test]
fn a_six_face_folder_is_resampled_so_each_direction_sees_its_face() {
    let colours: [[u8; 3]; 6] = [[255, 0, 0], [0, 255, 0], [0, 0, 255], [255, 255, 0], [0, 255, 255], [255, 0, 255]];
    let dir = folder("faces", &[]);
    for (name, c) in ["px", "nx", "py", "ny", "pz", "nz"].iter().zip(colours) {
        image::RgbImage::from_pixel(8, 8, image::Rgb(c)).save(dir.join(format!("{name}.png"))).unwrap();
    }
    let map = load_environment(&dir).unwrap();
    assert_eq!((map.width, map.height), (32, 16), "4 x 2 faces");
    let axes = [glam::Vec3::X, glam::Vec3::NEG_X, glam::Vec3::Y, glam::Vec3::NEG_Y, glam::Vec3::Z, glam::Vec3::NEG_Z];
    for (axis, c) in axes.iter().zip(colours) {
        let got = map.sample(*axis);
        let expected = glam::Vec3::new(f32::from(c[0]), f32::from(c[1]), f32::from(c[2])) / 255.0;
        assert!((got - expected).abs().max_element() < 1e-3, "towards {axis}: {got} vs {expected}");
    }
}
