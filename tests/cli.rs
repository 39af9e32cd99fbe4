//! The command line, run as a user runs it: the binary in a scratch folder.

use std::path::{Path, PathBuf};
use std::process::Command;

fn piazza() -> Command {
    Command::new(env!("CARGO_BIN_EXE_piazza"))
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("piazza-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn png_size(path: &Path) -> (u32, u32) {
    image::image_dimensions(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn render_writes_the_png_it_was_asked_for_with_no_validation_errors() {
    let dir = scratch("render");
    let out = dir.join("out.png");
    let run = piazza().args(["render", "-o"]).arg(&out).args(["--size", "320x180", "--validation"]).output().unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(run.status.success(), "stdout:\n{stdout}\nstderr:\n{}", String::from_utf8_lossy(&run.stderr));
    assert_eq!(png_size(&out), (320, 180));
    assert!(stdout.contains("validation: 0 errors"), "{stdout}");
    for pass in ["gbuffer", "lighting", "tonemap", "frame"] {
        assert!(stdout.lines().any(|l| l.trim_start().starts_with(pass)), "no {pass} timing in:\n{stdout}");
    }
}

#[test]
fn render_never_overwrites_a_file_it_was_not_told_to() {
    let dir = scratch("nooverwrite");
    std::fs::write(dir.join("piazza.png"), b"the user's own file").unwrap();
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/piazza.jsonc");
    let run = piazza().current_dir(&dir).args(["render", scene, "--size", "64x36"]).output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    assert_eq!(std::fs::read(dir.join("piazza.png")).unwrap(), b"the user's own file");
    assert_eq!(png_size(&dir.join("piazza-1.png")), (64, 36));
    assert!(String::from_utf8_lossy(&run.stdout).contains("piazza-1.png"));
}

#[test]
fn devices_lists_at_least_one_device_with_its_api_and_driver() {
    let run = piazza().arg("devices").output().unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(run.status.success());
    assert!(stdout.contains("Vulkan 1.3") && stdout.contains("driver") && stdout.contains("<- chosen"), "{stdout}");
}

#[test]
fn a_missing_validation_layer_fails_and_names_the_package() {
    // VK_LAYER_PATH replaces the loader's layer search path: point it at an empty folder.
    let dir = scratch("nolayer");
    let run = piazza()
        .env("VK_LAYER_PATH", &dir)
        .env_remove("VK_ADD_LAYER_PATH")
        .args(["render", "--size", "32x18", "--validation", "-o"])
        .arg(dir.join("x.png"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(!run.status.success(), "rendered without the layer it was asked for");
    assert!(stderr.contains("vulkan-validationlayers"), "{stderr}");
    assert!(!dir.join("x.png").exists());
}

#[test]
fn no_vulkan_driver_fails_and_names_the_package() {
    let dir = scratch("nodriver");
    let missing = dir.join("no-such-icd.json");
    let run = piazza()
        .env("VK_ICD_FILENAMES", &missing)
        .env("VK_DRIVER_FILES", &missing)
        .args(["render", "--size", "32x18", "-o"])
        .arg(dir.join("x.png"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(!run.status.success());
    assert!(stderr.contains("mesa-vulkan-drivers"), "{stderr}");
}

#[test]
fn a_bad_size_is_a_clear_usage_error() {
    let run = piazza().args(["render", "--size", "wide"]).output().unwrap();
    assert_eq!(run.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&run.stderr).contains("WIDTHxHEIGHT"));
}

#[test]
fn check_passes_on_the_default_scene_and_fails_on_a_malformed_one_with_its_position() {
    let ok = piazza().args(["check", "scenes/piazza.jsonc"]).output().unwrap();
    assert!(ok.status.success(), "{}", String::from_utf8_lossy(&ok.stderr));
    let dir = scratch("check");
    let bad = dir.join("bad.jsonc");
    std::fs::write(&bad, "{\n  // a comment\n  \"objects\": [ { \"name\": 3 } ]\n}\n").unwrap();
    let run = piazza().arg("check").arg(&bad).output().unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("bad.jsonc:3:"), "{stderr}");
}

#[test]
fn render_of_a_missing_scene_names_the_file_and_writes_nothing() {
    let dir = scratch("missing");
    let run = piazza().current_dir(&dir).args(["render", "no-such-scene.jsonc"]).output().unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(!run.status.success());
    assert!(stderr.contains("no-such-scene.jsonc"), "{stderr}");
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0, "wrote something for a scene that does not exist");
}

/// A 2-unit cube, faces wound counter-clockwise seen from outside with a normal each, and a
/// material library that does not exist (one warning).
const BOX_OBJ: &str = "mtllib nowhere.mtl
v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1
vn 0 0 1\nvn 0 0 -1\nvn 1 0 0\nvn -1 0 0\nvn 0 1 0\nvn 0 -1 0
f 5//1 6//1 7//1 8//1\nf 2//2 1//2 4//2 3//2\nf 6//3 2//3 3//3 7//3
f 1//4 5//4 8//4 4//4\nf 8//5 7//5 3//5 4//5\nf 1//6 2//6 6//6 5//6
";

#[test]
fn a_bare_obj_renders_framed_by_its_bounds_under_a_default_light() {
    let dir = scratch("bare-model");
    std::fs::write(dir.join("box.obj"), BOX_OBJ).unwrap();
    let run = piazza()
        .current_dir(&dir)
        .args(["render", "box.obj", "-o", "box.png", "--size", "160x90", "--validation"])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(run.status.success(), "stdout:\n{stdout}\nstderr:\n{}", String::from_utf8_lossy(&run.stderr));
    assert!(stdout.contains("validation: 0 errors"), "{stdout}");
    let img = image::open(dir.join("box.png")).unwrap().to_rgb8();
    let sky = *img.get_pixel(1, 1);
    let differs = |p: &image::Rgb<u8>| p.0.iter().zip(sky.0).map(|(a, b)| a.abs_diff(b) as u32).sum::<u32>() > 24;
    let drawn: Vec<(u32, u32)> =
        img.enumerate_pixels().filter(|(_, _, p)| differs(p)).map(|(x, y, _)| (x, y)).collect();
    let (x0, x1) = (drawn.iter().map(|p| p.0).min().unwrap(), drawn.iter().map(|p| p.0).max().unwrap());
    let (y0, y1) = (drawn.iter().map(|p| p.1).min().unwrap(), drawn.iter().map(|p| p.1).max().unwrap());
    // Framed: centred, and filling a good part of the height (the bounding sphere fits the view).
    assert!(((x0 + x1) as i32 - 160).abs() <= 16 && ((y0 + y1) as i32 - 90).abs() <= 16, "{x0}..{x1} x {y0}..{y1}");
    assert!(y1 - y0 >= 36 && y1 - y0 < 90, "model spans rows {y0}..{y1} of 90");
    // Lit by a sun: the faces it sees are brighter than the one it does not (seen from above).
    let luma = |p: &image::Rgb<u8>| p.0.iter().map(|&c| c as u32).sum::<u32>();
    let model: Vec<u32> = drawn.iter().map(|&(x, y)| luma(img.get_pixel(x, y))).collect();
    assert!(model.iter().max().unwrap() - model.iter().min().unwrap() > 60, "faces shaded alike");
    // `view` without a display renders the same bare model to a PNG.
    let run = piazza()
        .current_dir(&dir)
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .args(["view", "box.obj", "--size", "64x36"])
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    assert_eq!(png_size(&dir.join("box-1.png")), (64, 36));
}

#[test]
fn each_warning_is_printed_once() {
    let dir = scratch("warn-once");
    std::fs::write(dir.join("box.obj"), BOX_OBJ).unwrap();
    let check = piazza().current_dir(&dir).args(["check", "box.obj"]).output().unwrap();
    let stdout = String::from_utf8_lossy(&check.stdout);
    assert!(check.status.success(), "{}", String::from_utf8_lossy(&check.stderr));
    assert!(stdout.contains("12 triangles") && stdout.contains("1 directional"), "{stdout}");
    let render = piazza().current_dir(&dir).args(["render", "box.obj", "--size", "32x18"]).output().unwrap();
    assert!(render.status.success(), "{}", String::from_utf8_lossy(&render.stderr));
    for run in [check, render] {
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert_eq!(stderr.matches("nowhere.mtl").count(), 1, "{stderr}");
    }
}

/// Output into a pipe whose reader has gone (`piazza check ... | head -0`) ends the process
/// quietly, as other Unix tools do, instead of `println!` panicking on EPIPE.
#[test]
fn printing_into_a_closed_pipe_ends_quietly_without_a_panic() {
    use std::os::unix::process::ExitStatusExt;
    use std::process::Stdio;
    let mut child = piazza()
        .args(["check", "scenes/piazza.jsonc"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take()); // the reader goes away before anything is printed
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(out.status.signal(), Some(libc::SIGPIPE), "ended by SIGPIPE, as `head` expects: {:?}", out.status);
}
