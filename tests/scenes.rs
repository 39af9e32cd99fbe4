//! Every shipped scene passes `piazza check` and renders (160x90, a fixed time) under the Khronos
//! validation layer with zero errors.

use std::path::PathBuf;
use std::process::Command;

fn scenes() -> Vec<PathBuf> {
    let all = piazza::testing::shipped_scenes();
    assert!(all.len() >= 6, "expected the demo and the feature scenes in scenes/");
    all
}

#[test]
fn every_scene_passes_check() {
    for scene in scenes() {
        let run = Command::new(env!("CARGO_BIN_EXE_piazza")).arg("check").arg(&scene).output().unwrap();
        let out = String::from_utf8_lossy(&run.stdout).to_string() + &String::from_utf8_lossy(&run.stderr);
        assert!(run.status.success(), "{}: check failed:\n{out}", scene.display());
        assert!(!out.contains("warning"), "{}: check warns:\n{out}", scene.display());
    }
}

#[test]
fn every_scene_renders_with_zero_validation_errors() {
    let tmp = std::env::temp_dir().join(format!("piazza-scenes-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    for scene in scenes() {
        let out = tmp.join(scene.file_stem().unwrap()).with_extension("png");
        let run = Command::new(env!("CARGO_BIN_EXE_piazza"))
            .args(["render", "--validation", "--size", "160x90", "--time", "2", "-o"])
            .arg(&out)
            .arg(&scene)
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&run.stdout);
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert!(run.status.success(), "{}: render failed:\n{stdout}\n{stderr}", scene.display());
        assert!(stdout.contains("validation: 0 errors"), "{}:\n{stdout}\n{stderr}", scene.display());
        assert!(out.is_file(), "{}: no PNG written", scene.display());
    }
    std::fs::remove_dir_all(&tmp).unwrap();
}
