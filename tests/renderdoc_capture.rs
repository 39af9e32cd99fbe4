//! `piazza render SCENE --capture` under Debian's RenderDoc (on lavapipe, which RenderDoc 1.24
//! presents as Vulkan 1.2, so the frame runs on the extension route): the capture it writes opens
//! in RenderDoc's own replay (its Python module, through scripts/renderdoc_passes.py), its action
//! tree has the passes as named regions, its images and buffers carry their names, and the PNG
//! is the one the plain run writes. Skipped, saying so, only where renderdoccmd or
//! python3-renderdoc is not installed (scripts/setup.sh installs both).

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The Python that has RenderDoc's module: Debian builds python3-renderdoc for /usr/bin/python3,
/// which a `python3` earlier on PATH (pyenv, a venv) may not be.
fn python_with_renderdoc() -> Option<&'static str> {
    ["/usr/bin/python3", "python3"]
        .into_iter()
        .find(|python| Command::new(python).args(["-c", "import renderdoc"]).output().is_ok_and(|o| o.status.success()))
}

/// Why the test cannot run here, if it cannot.
fn missing_renderdoc() -> Option<String> {
    if Command::new("renderdoccmd").arg("version").output().is_err() {
        return Some("renderdoccmd is not installed (Debian: renderdoccmd; scripts/setup.sh)".into());
    }
    if python_with_renderdoc().is_none() {
        return Some("RenderDoc's Python module is not installed (Debian: python3-renderdoc; scripts/setup.sh)".into());
    }
    None
}

struct Captured {
    capture: PathBuf,
    png: PathBuf,
}

/// `renderdoccmd capture -w -d ROOT piazza render SCENE --capture`, into a folder of the test's
/// own (`-d`: renderdoccmd starts the program in its executable's folder otherwise).
fn capture(scene: &str, dir: &Path) -> Captured {
    let png = dir.join("under_renderdoc.png");
    let out = Command::new("renderdoccmd")
        .args(["capture", "-w", "-d"])
        .arg(root())
        .arg("-c")
        .arg(dir.join("capture"))
        .arg(env!("CARGO_BIN_EXE_piazza"))
        .args(["render", scene, "--size", "320x180", "--capture", "-o"])
        .arg(&png)
        .current_dir(root())
        .output()
        .expect("running renderdoccmd");
    let stderr = String::from_utf8_lossy(&out.stderr);
    let capture = stderr
        .lines()
        .find_map(|l| l.strip_prefix("piazza: wrote RenderDoc capture "))
        .unwrap_or_else(|| panic!("no capture path printed:\n{stderr}\n{}", String::from_utf8_lossy(&out.stdout)));
    Captured { capture: PathBuf::from(capture), png }
}

/// scripts/renderdoc_passes.py's output: the region tree, then `resources:` and the names.
fn replay(capture: &Path) -> (Vec<String>, Vec<String>) {
    let python = python_with_renderdoc().expect("checked before");
    let out = Command::new(python)
        .arg(root().join("scripts/renderdoc_passes.py"))
        .arg(capture)
        .arg("--resources")
        .output()
        .expect("running scripts/renderdoc_passes.py");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "RenderDoc's replay failed:\n{stdout}\n{}", String::from_utf8_lossy(&out.stderr));
    let mut parts = stdout.split("\nresources:\n");
    let tree = parts.next().unwrap_or_default().lines().map(str::to_string).collect();
    let names = parts.next().unwrap_or_default().lines().map(str::to_string).collect();
    (tree, names)
}

/// The region's name at `depth`, without its count: `  tonemap (2)` -> (1, "tonemap").
fn regions(tree: &[String]) -> Vec<(usize, String)> {
    tree.iter()
        .map(|line| {
            let depth = (line.len() - line.trim_start().len()) / 2;
            let name = line.trim().rsplit_once(" (").map_or(line.trim(), |(name, _)| name);
            (depth, name.to_string())
        })
        .collect()
}

fn test_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("piazza-renderdoc-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn materials_capture_replays_with_its_passes_as_named_regions_and_the_same_image() {
    if let Some(why) = missing_renderdoc() {
        eprintln!("skipped: {why}");
        return;
    }
    let dir = test_dir("materials");
    let captured = capture("scenes/materials.jsonc", &dir);
    assert!(captured.capture.starts_with(&dir), "{} is not under -c {}", captured.capture.display(), dir.display());
    let (tree, names) = replay(&captured.capture);
    let regions = regions(&tree);
    for pass in ["cull", "gbuffer", "ssao", "lighting", "post"] {
        assert!(regions.contains(&(0, pass.to_string())), "no top-level region {pass}:\n{}", tree.join("\n"));
    }
    for (parent, child) in [("ssao", "sample"), ("ssao", "blur"), ("post", "tonemap")] {
        let at = regions.iter().position(|r| r == &(0, parent.to_string())).unwrap();
        let inside = regions[at + 1..].iter().take_while(|(d, _)| *d > 0);
        assert!(inside.clone().any(|r| r == &(1, child.to_string())), "no {parent}/{child}:\n{}", tree.join("\n"));
    }
    for target in ["albedo_metallic", "normal_roughness", "depth", "hdr", "output", "mesh pool vertices"] {
        assert!(names.iter().any(|n| n == target), "no resource named {target}: {names:?}");
    }

    let plain = dir.join("plain.png");
    let out = Command::new(env!("CARGO_BIN_EXE_piazza"))
        .args(["render", "scenes/materials.jsonc", "--size", "320x180", "-o"])
        .arg(&plain)
        .current_dir(root())
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let same = std::fs::read(&plain).unwrap() == std::fs::read(&captured.png).unwrap();
    assert!(same, "the PNG under RenderDoc (Vulkan 1.2 route) differs from the plain run's");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_shadowed_scene_capture_has_each_light_and_cascade_as_a_region() {
    if let Some(why) = missing_renderdoc() {
        eprintln!("skipped: {why}");
        return;
    }
    let dir = test_dir("shadows");
    let captured = capture("scenes/shadows.jsonc", &dir);
    let (tree, _) = replay(&captured.capture);
    let regions = regions(&tree);
    // The captured frame draws its maps though the shadow cache would keep them.
    for region in [(0, "shadow"), (1, "light0"), (2, "cascade0"), (2, "cascade3"), (0, "gbuffer"), (0, "lighting")] {
        assert!(regions.contains(&(region.0, region.1.to_string())), "no region {region:?}:\n{}", tree.join("\n"));
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn capture_without_renderdoc_says_how_to_launch_under_it() {
    let out = Command::new(env!("CARGO_BIN_EXE_piazza"))
        .args(["render", "scenes/materials.jsonc", "--size", "64x36", "--capture", "-o"])
        .arg(std::env::temp_dir().join(format!("piazza-no-renderdoc-{}.png", std::process::id())))
        .current_dir(root())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{stderr}");
    assert!(stderr.contains("not running under RenderDoc"), "{stderr}");
    assert!(stderr.contains("`renderdoccmd capture -w -d . piazza render scenes/materials.jsonc"), "{stderr}");
}

#[test]
fn the_viewer_captures_the_frame_after_an_input_scripts_capture() {
    if let Some(why) = missing_renderdoc() {
        eprintln!("skipped: {why}");
        return;
    }
    let dir = test_dir("viewer");
    let script = dir.join("capture.script");
    // `capture` is what F12 does; a script is how a test presses it without a keyboard.
    std::fs::write(&script, "@5 capture\n@8 quit\n").unwrap();
    // The viewer on a virtual display (Xvfb, as tests/viewer.rs runs it), bounded by `timeout`.
    let out = Command::new("timeout")
        .args(["300", "xvfb-run", "-a", "-s", "-screen 0 640x480x24", "renderdoccmd", "capture", "-w", "-d"])
        .arg(root())
        .arg("-c")
        .arg(dir.join("viewer"))
        .arg(env!("CARGO_BIN_EXE_piazza"))
        .args(["view", "scenes/materials.jsonc", "--size", "320x180", "--input-script"])
        .arg(&script)
        .current_dir(root())
        .output()
        .expect("running xvfb-run and renderdoccmd");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let capture = stdout.lines().find_map(|l| l.strip_prefix("capture: wrote ")).unwrap_or_else(|| {
        panic!("the viewer printed no capture:\n{stdout}\n{}", String::from_utf8_lossy(&out.stderr))
    });
    let path = capture.rsplit_once(" (frame ").map_or(capture, |(path, _)| path);
    let (tree, _) = replay(Path::new(path));
    let regions = regions(&tree);
    for pass in ["gbuffer", "lighting", "post", "present"] {
        assert!(regions.contains(&(0, pass.to_string())), "no region {pass}:\n{}", tree.join("\n"));
    }
    let _ = std::fs::remove_dir_all(&dir);
}
