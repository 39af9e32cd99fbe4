//! The viewer's half of the validation sweep, with the layer's best-practices checks on as well:
//! the viewer under Xvfb through resizes down to 16x9, a simulated minimise, the HUD, the help,
//! debug views, a scene reload (R), a hot reload from an edited file and a shader hot reload (an
//! edit, a compile error, the fix), exiting with zero validation errors. Every best-practices
//! warning it raises must be one reviewed in docs/architecture.md ("Best practices"); each is
//! printed once with its count.

#[path = "viewer/harness.rs"]
#[allow(dead_code)] // each test binary uses part of the harness
mod harness;

use harness::{save, temp_dir, Viewer, Xvfb};
use std::collections::BTreeMap;
use std::time::Duration;

const LONG: Duration = Duration::from_secs(180);
const BEST_PRACTICES: (&str, &str) = ("VK_LAYER_ENABLES", "VK_VALIDATION_FEATURE_ENABLE_BEST_PRACTICES_EXT");

/// The warnings reviewed in docs/architecture.md, each kept for the reason given there.
const REVIEWED: &[&str] = &[
    "UNASSIGNED-BestPractices-ImageBarrierAccessLayout",
    "UNASSIGNED-BestPractices-vkCreateInstance-specialuse-extension-debugging",
    "UNASSIGNED-BestPractices-SpirvDeprecated_WorkgroupSize",
];

/// `[WARN  vulkan] VALIDATION [id] text` lines of `log`, counted by id.
fn warning_ids(log: &str) -> BTreeMap<String, (usize, String)> {
    let mut ids: BTreeMap<String, (usize, String)> = BTreeMap::new();
    for line in log.lines().filter(|l| l.contains(" vulkan]")) {
        let id = line.split('[').nth(2).and_then(|s| s.split(']').next()).unwrap_or(line).trim().to_string();
        ids.entry(id).or_insert((0, line.to_string())).0 += 1;
    }
    ids
}

/// Asserts a clean exit with zero errors and only reviewed warnings; prints the warnings.
fn check(name: &str, viewer: Viewer) {
    let (ok, log) = viewer.finish(LONG);
    assert!(ok, "{name}: the viewer failed:\n{log}");
    let summary = log.lines().find(|l| l.starts_with("validation: ")).unwrap_or_else(|| panic!("no summary:\n{log}"));
    assert!(summary.starts_with("validation: 0 errors"), "{name}: {summary}\n{log}");
    let ids = warning_ids(&log);
    for (id, (count, first)) in &ids {
        println!("{name}: {id} x{count}, first: {}", &first[..first.len().min(400)]);
    }
    // debug_utils raises this one at every instance creation: proof that best practices was on.
    assert!(ids.contains_key(REVIEWED[1]), "{name}: no best-practices warning at all; was the check on?\n{log}");
    let unreviewed: Vec<&String> = ids.keys().filter(|id| !REVIEWED.contains(&id.as_str())).collect();
    assert!(unreviewed.is_empty(), "{name}: warnings not reviewed in docs/architecture.md: {unreviewed:?}\n{log}");
    println!("{name}: {summary}");
}

#[test]
fn the_demo_through_resizes_a_minimise_overlays_and_a_reload_passes_best_practices() {
    let x = Xvfb::start();
    let dir = temp_dir("bp-demo");
    let shot = dir.join("after-reload.png");
    let script = format!(
        "@3 resize 240 135\n@5 key u\n@6 resize 16 9\n@8 key h\n@9 resize 0 0\n+1500 resize 300 170\n\
         @12 key h\n@12 key v\n@13 key g\n@14 key l\n@15 key v\n@16 key r\n@20 screenshot {}\n@21 quit\n",
        shot.display()
    );
    let script_path = dir.join("script.txt");
    std::fs::write(&script_path, script).unwrap();
    let args = [
        "scenes/piazza.jsonc",
        "--validation",
        "--aa",
        "taa",
        "--size",
        "320x180",
        "--input-script",
        script_path.to_str().unwrap(),
    ];
    let mut viewer = Viewer::start_with_env(&x, &args, &[BEST_PRACTICES]);
    viewer.wait_for("script: minimised", LONG);
    viewer.wait_for("reloaded", LONG);
    check("demo", viewer);
    assert_eq!(image::image_dimensions(&shot).unwrap(), (300, 170), "the screenshot after the reload");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_hot_reload_and_a_broken_edit_pass_best_practices() {
    let x = Xvfb::start();
    let dir = temp_dir("bp-reload");
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/viewer");
    std::fs::create_dir_all(dir.join("materials")).unwrap();
    std::fs::copy(root.join("materials/stone.json"), dir.join("materials/stone.json")).unwrap();
    let original = std::fs::read_to_string(root.join("piazza.jsonc")).unwrap();
    let scene = dir.join("piazza.jsonc");
    std::fs::write(&scene, &original).unwrap();
    let glsl = dir.join("glsl");
    piazza::testing::copy_tree(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("glsl"), &glsl).unwrap();
    let args = [scene.to_str().unwrap(), "--validation", "--size", "160x90", "--shaders", glsl.to_str().unwrap()];
    let mut viewer = Viewer::start_with_env(&x, &[&args[..], &["--input-script", "-"]].concat(), &[BEST_PRACTICES]);
    viewer.send("@3 resize 200 120");
    viewer.send("@5 key u");
    let shot = dir.join("before.png");
    viewer.send(&format!("@6 screenshot {}", shot.display()));
    viewer.wait_for("before.png", LONG);
    let red = original.replace("\"sky_color\": [0.35, 0.45, 0.65]", "\"sky_color\": [0.9, 0.1, 0.1]");
    assert_ne!(red, original);
    save(&scene, &red);
    viewer.wait_for("reloaded", LONG);
    save(&scene, &red.replacen("\"name\": \"Piazza\",", "\"name\": \"Piazza\"", 1));
    viewer.wait_for("reload failed", LONG);
    save(&scene, &original);
    viewer.wait_for("reloaded", LONG);
    // A shader edit, a compile error and the fix: pipelines rebuilt while frames are in flight.
    let tonemap = glsl.join("post/tonemap.frag");
    let shader = std::fs::read_to_string(&tonemap).unwrap();
    let dimmed = shader.replacen("out_color = vec4(tonemap(", "out_color = 0.5 * vec4(tonemap(", 1);
    assert_ne!(dimmed, shader, "the anchor is in tonemap.frag");
    save(&tonemap, &dimmed);
    viewer.wait_for("shaders: recompiled", LONG);
    let broken = dimmed.replacen("tonemap_operator()), 1.0);", "tonemap_operator()), 1.0)", 1);
    assert_ne!(broken, dimmed, "the semicolon to remove is in tonemap.frag");
    save(&tonemap, &broken);
    viewer.wait_for("shader error", LONG);
    save(&tonemap, &shader);
    viewer.wait_for("shaders: recompiled", LONG);
    viewer.send("+0 resize 0 0");
    viewer.wait_for("script: minimised", LONG);
    viewer.send("+500 resize 160 90");
    viewer.send("+500 quit");
    check("hot reload", viewer);
    let _ = std::fs::remove_dir_all(&dir);
}
