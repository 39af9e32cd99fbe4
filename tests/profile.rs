//! `piazza profile`, run as a user runs it: the JSON report and the Chrome trace it writes, and
//! `--panel`'s workbench panel, timed and drawn.

use serde_json::Value;
use std::path::PathBuf;
use std::process::{Command, Output};

const SCENE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/piazza.jsonc");
/// The top-level passes the demo scene must be timed in (it has SSAO; `shadow` joins when built).
const TOP_LEVEL: [&str; 4] = ["gbuffer", "ssao", "lighting", "post"];

fn profile(args: &[&str]) -> Output {
    let run = Command::new(env!("CARGO_BIN_EXE_piazza"))
        .args(["profile", SCENE, "--size", "160x90"])
        .args(args)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "stdout:\n{}\nstderr:\n{}",
        String::from_utf8_lossy(&run.stdout),
        String::from_utf8_lossy(&run.stderr)
    );
    run
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("piazza-profile-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn f(v: &Value, key: &str) -> f64 {
    v[key].as_f64().unwrap_or_else(|| panic!("no number {key} in {v}"))
}

/// Checks a pass's numbers and its children's, recursively; returns how many passes it saw.
fn check_pass(pass: &Value) -> usize {
    let name = pass["name"].as_str().unwrap();
    let (median, p95, max) = (f(pass, "median_ms"), f(pass, "p95_ms"), f(pass, "max_ms"));
    assert!(median > 0.0 && median <= p95 && p95 <= max && max < 10_000.0, "{name}: {median} {p95} {max}");
    let share = f(pass, "share");
    assert!(share > 0.0 && share <= 1.0, "{name}: share {share}");
    let mut seen = 1;
    for child in pass["children"].as_array().unwrap() {
        let child_name = child["name"].as_str().unwrap();
        assert!(child_name.starts_with(&format!("{name}/")), "{child_name} listed under {name}");
        // Each frame's child span lies inside its parent's, so every order statistic does too.
        for key in ["median_ms", "p95_ms", "max_ms"] {
            assert!(f(child, key) <= f(pass, key) + 1e-9, "{child_name} {key} exceeds {name}'s");
        }
        seen += check_pass(child);
    }
    seen
}

#[test]
fn json_report_holds_every_top_level_pass_with_nested_children_and_sane_numbers() {
    let run = profile(&["--json", "--frames", "7", "--validation"]);
    let stdout = String::from_utf8(run.stdout).unwrap();
    // The whole of stdout is one JSON object: logs and the validation summary go elsewhere.
    let report: Value = serde_json::from_str(&stdout).unwrap_or_else(|e| panic!("{e}:\n{stdout}"));
    assert_eq!(report["frames"], 7, "--frames not honoured");
    assert_eq!(report["size"], serde_json::json!([160, 90]));
    assert!(report["device"].as_str().is_some_and(|d| !d.is_empty()));
    assert_eq!(report["validation"]["errors"], 0, "{}", report["validation"]);

    let passes = report["passes"].as_array().unwrap();
    let names: Vec<&str> = passes.iter().map(|p| p["name"].as_str().unwrap()).collect();
    for pass in TOP_LEVEL {
        assert!(names.contains(&pass), "no top-level {pass} in {names:?}");
    }
    let post = &passes[names.iter().position(|n| *n == "post").unwrap()];
    let post_children: Vec<&str> =
        post["children"].as_array().unwrap().iter().map(|c| c["name"].as_str().unwrap()).collect();
    assert!(post_children.contains(&"post/tonemap"), "{post_children:?}");
    let total: usize = passes.iter().map(check_pass).sum();
    assert!(total > passes.len(), "no pass has children");

    // Top-level passes follow each other, so they sum to about the frame (medians of sums
    // and sums of medians differ a little).
    let frame = f(&report, "frame_median_ms");
    let sum: f64 = passes.iter().map(|p| f(p, "median_ms")).sum();
    assert!((sum - frame).abs() <= 0.25 * frame, "passes sum to {sum} ms, frame {frame} ms");

    let cpu = &report["cpu"];
    for step in ["prepare", "upload", "record", "submit", "wait", "frame"] {
        let median = f(&cpu[step], "median_ms");
        assert!(median >= 0.0 && median <= f(&cpu[step], "max_ms"), "cpu {step}: {}", cpu[step]);
    }
    // The CPU waits for the GPU's frame at the fence, so the wall time covers the GPU time.
    assert!(f(&cpu["frame"], "median_ms") >= 0.9 * frame, "{cpu} vs {frame}");
    assert!(report["counters"]["draws"].as_u64().unwrap() > 0, "{}", report["counters"]);
    assert_eq!(report["warmup"]["frames"], 3);
    assert!(f(&report["warmup"], "first_frame_wall_ms") > 0.0);
    // The demo is lit by an HDR map: its precompute is reported once, outside every frame.
    let one_off = &report["one_off"][0];
    assert_eq!(one_off["name"], "ibl", "{}", report["one_off"]);
    let steps: Vec<&str> =
        one_off["children"].as_array().unwrap().iter().map(|c| c["name"].as_str().unwrap()).collect();
    assert_eq!(steps, ["ibl/cube", "ibl/mips", "ibl/prefilter", "ibl/sheen", "ibl/irradiance", "ibl/dfg"]);
    assert!(f(one_off, "median_ms") > 0.0 && !names.contains(&"ibl"), "{one_off}");
    // Without --panel the panel costs nothing: no pass, no CPU cost beside one.
    assert!(!names.contains(&"panel") && passes.iter().all(|p| p.get("cpu").is_none()), "{names:?}");
}

#[test]
fn trace_has_a_cpu_and_a_gpu_track_with_every_gpu_span_inside_its_frame() {
    let dir = scratch("trace");
    let path = dir.join("trace.json");
    let run = profile(&["--frames", "4", "--trace", path.to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&run.stdout).contains("gbuffer"), "no table on stdout");
    let trace: Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    // Calibrated where the device has VK_EXT_calibrated_timestamps (lavapipe does), else submit.
    let alignment = trace["otherData"]["gpu_alignment"].as_str().unwrap().to_string();
    assert!(["calibrated", "submit"].contains(&alignment.as_str()), "gpu_alignment {alignment}");
    if trace["otherData"]["device"].as_str().is_some_and(|d| d.starts_with("llvmpipe")) {
        assert_eq!(alignment, "calibrated", "lavapipe offers VK_EXT_calibrated_timestamps");
    }
    assert!(trace["otherData"]["gpu_alignment_note"].as_str().is_some_and(|n| !n.is_empty()));
    let events = trace["traceEvents"].as_array().unwrap();
    let track = |label: &str| {
        events
            .iter()
            .find(|e| {
                e["ph"] == "M" && e["name"] == "thread_name" && e["args"]["name"].as_str().unwrap().starts_with(label)
            })
            .unwrap_or_else(|| panic!("no {label} track"))["tid"]
            .clone()
    };
    let (cpu, gpu) = (track("CPU"), track("GPU"));
    assert_ne!(cpu, gpu);
    for e in events.iter().filter(|e| e["ph"] == "X") {
        for key in ["name", "ts", "dur", "pid", "tid"] {
            assert!(!e[key].is_null(), "{key} missing from {e}");
        }
    }
    let spans = |tid: &Value, frame: usize| -> Vec<(String, f64, f64)> {
        events
            .iter()
            .filter(|e| e["ph"] == "X" && e["tid"] == *tid && e["args"]["frame"] == frame)
            .map(|e| (e["name"].as_str().unwrap().to_string(), f(e, "ts"), f(e, "ts") + f(e, "dur")))
            .collect()
    };
    let cpu_frames = events
        .iter()
        .filter(|e| e["tid"] == cpu && e["name"].as_str().is_some_and(|n| n.starts_with("frame ")))
        .count();
    assert_eq!(cpu_frames, 4, "--frames not honoured");

    const EPS: f64 = 1e-6;
    let mut previous_end = f64::MIN;
    for frame in 0..4 {
        let cpu_spans = spans(&cpu, frame);
        let gpu_spans = spans(&gpu, frame);
        let (_, start, end) = cpu_spans.iter().find(|s| s.0 == format!("frame {frame}")).unwrap().clone();
        assert!(start >= previous_end - EPS, "frame {frame} starts before the last one ended");
        previous_end = end;
        // The frame span and at least every top-level pass.
        assert!(gpu_spans.len() > TOP_LEVEL.len(), "frame {frame}: {gpu_spans:?}");
        for (name, s, e) in cpu_spans.iter().chain(&gpu_spans) {
            assert!(*s >= start - EPS && *e <= end + EPS, "frame {frame}: {name} [{s}, {e}] outside [{start}, {end}]");
        }
        // Top-level GPU passes are in order and do not overlap; children lie inside parents.
        let top: Vec<_> = gpu_spans.iter().filter(|s| !s.0.contains('/') && !s.0.starts_with("frame")).collect();
        for pair in top.windows(2) {
            assert!(pair[0].2 <= pair[1].1 + EPS, "frame {frame}: {} overlaps {}", pair[0].0, pair[1].0);
        }
        for (name, s, e) in gpu_spans.iter().filter(|s| s.0.contains('/')) {
            let parent_name = &name[..name.rfind('/').unwrap()];
            let parent = gpu_spans.iter().find(|p| p.0 == parent_name).unwrap();
            assert!(*s >= parent.1 - EPS && *e <= parent.2 + EPS, "frame {frame}: {name} outside {parent_name}");
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn memory_report_lists_resident_and_peak_after_the_upload_and_decades_of_frames() {
    let run = profile(&["--json", "--frames", "9", "--memory"]);
    let report: Value = serde_json::from_slice(&run.stdout).unwrap();
    assert!(f(&report, "load_ms") > 0.0, "load_ms: {}", report["load_ms"]);
    assert!(report["memory"].is_array(), "--memory gives a list: {}", report["memory"]);
    // 3 warm-up frames and 9 measured: after the upload, frames 1 and 10, and the last (12).
    let samples = report["memory"].as_array().unwrap();
    let frames: Vec<u64> = samples.iter().map(|s| s["frame"].as_u64().unwrap()).collect();
    assert_eq!(frames, [0, 1, 10, 12]);
    let mut peak = 0;
    for s in samples {
        let (rss, hwm) = (s["rss_kib"].as_u64().unwrap(), s["peak_rss_kib"].as_u64().unwrap());
        assert!(rss > 0 && rss <= hwm && hwm >= peak, "{s} after a peak of {peak} KiB");
        peak = hwm;
    }
    let plain = profile(&["--json", "--frames", "1"]);
    let plain: Value = serde_json::from_slice(&plain.stdout).unwrap();
    assert!(plain["memory"].is_null(), "no --memory, no list: {}", plain["memory"]);
}

/// The JSON says whether occlusion culling ran, and its counters agree: off, nothing is
/// occlusion-culled and there are no late passes.
#[test]
fn the_json_records_whether_occlusion_culling_ran() {
    let json = |args: &[&str]| -> Value {
        let run = profile(&[&["--json", "--frames", "1", "--culling", "gpu"], args].concat());
        serde_json::from_slice(&run.stdout).unwrap()
    };
    let (on, off) = (json(&[]), json(&["--occlusion", "off"]));
    let late = |r: &Value| r["passes"].as_array().unwrap().iter().any(|p| p["name"] == "cull_late");
    // lavapipe and every desktop GPU have indirect-count draws, so `--culling gpu` stays gpu.
    assert_eq!(on["culling_mode"], "gpu");
    assert_eq!(on["occlusion"], true);
    assert!(late(&on), "occlusion on runs its late pass");
    assert_eq!(off["occlusion"], false);
    assert!(!late(&off), "occlusion off records no late pass");
    assert_eq!(off["gpu_cull"]["occlusion_culled"].as_u64().unwrap_or(0), 0, "{}", off["gpu_cull"]);
}

/// `--time-step` moves the scene's clock between measured frames: the demo's script sinks the sun
/// and swings the camera, so its cascades are re-rendered, where at a fixed time the shadow cache
/// keeps every map after the warm-up; and `--shadow-budget 1` holds all but one due cascade a
/// frame (the demo has one shadowed light, four cascades).
#[test]
fn time_step_moves_the_scene_and_the_shadow_budget_holds_cascades_back() {
    let shadows = |args: &[&str]| -> Value {
        let run = profile(&[&["--json", "--frames", "4"], args].concat());
        let report: Value = serde_json::from_slice(&run.stdout).unwrap();
        report["shadow_cache"].clone()
    };
    let still = shadows(&[]);
    assert_eq!(still["rendered"], 0, "a still demo re-rendered shadow maps: {still}");
    let moving = shadows(&["--time-step", "0.1"]);
    let rendered = moving["rendered"].as_u64().unwrap();
    assert!(rendered >= 8, "the moving demo re-rendered only {rendered} shadow views in 4 frames: {moving}");
    let budget = shadows(&["--time-step", "0.1", "--shadow-budget", "1"]);
    assert!(budget["rendered"].as_u64().unwrap() < rendered, "the budget rendered as many: {budget} vs {moving}");
    assert!(budget["deferred"].as_u64().unwrap() > 0, "no cascade waited for the budget: {budget}");
}

/// The JSON names who filtered textures anisotropically: `--anisotropy` as resolved (auto is the
/// shader on a CPU device and the sampler on a GPU), and the named one as asked.
#[test]
fn the_json_records_who_filtered_anisotropically() {
    let json = |args: &[&str]| -> Value {
        let run = profile(&[&["--json", "--frames", "1"], args].concat());
        serde_json::from_slice(&run.stdout).unwrap()
    };
    let auto = json(&[]);
    let cpu = auto["device"].as_str().unwrap_or_default().contains("llvmpipe");
    assert_eq!(auto["anisotropy"], if cpu { "shader" } else { "sampler" }, "on {}", auto["device"]);
    assert_eq!(json(&["--anisotropy", "sampler"])["anisotropy"], "sampler");
    assert_eq!(json(&["--anisotropy", "shader"])["anisotropy"], "shader");
}

#[test]
fn calibration_times_each_floor_pass_and_states_every_frame_pass_against_the_copy_floor() {
    // 320x180: enough pixels that 25 fetches a pixel stand clear of a one-fetch copy.
    let run = Command::new(env!("CARGO_BIN_EXE_piazza"))
        .args(["--validation", "profile", SCENE, "--size", "320x180", "--frames", "2", "--warmup", "1"])
        .args(["--json", "--calibrate", "5"])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(run.status.success(), "stdout:\n{stdout}\nstderr:\n{}", String::from_utf8_lossy(&run.stderr));
    let report: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(report["validation"]["errors"], 0, "{}", report["validation"]);
    let c = &report["calibration"];
    assert_eq!(c["repeats"], 5, "{c}");
    let floor = f(c, "copy_floor_ms");
    let floors = c["floors"].as_array().unwrap();
    let by_name = |name: &str| floors.iter().find(|p| p["name"] == name).unwrap_or_else(|| panic!("no {name}: {c}"));
    for name in ["null/r8", "null/rgba8_srgb", "null/rgba16f", "null/d32", "null/gbuffer", "copy/rgba16f_to_rgba16f"] {
        let p = by_name(name);
        assert!(f(p, "median_ms") > 0.0 && f(p, "median_ms") <= f(p, "p95_ms"), "{p}");
    }
    let copy = by_name("copy/rgba16f_to_rgba16f");
    assert_eq!((f(copy, "median_ms"), f(copy, "x_copy")), (floor, 1.0));
    assert_eq!(
        (copy["bytes_read_per_pixel"].as_u64(), copy["bytes_written_per_pixel"].as_u64()),
        (Some(8), Some(16 / 2))
    );
    let g = by_name("null/gbuffer");
    assert_eq!(g["bytes_written_per_pixel"], 24, "RGBA8 + 2 RGBA16F + D32: {g}");
    // Measured, not assumed: 25 fetches a pixel cost several copies (about 9x here).
    let taps = by_name("taps/25");
    assert_eq!(taps["taps"], 25);
    assert!(f(taps, "median_ms") > 2.0 * floor, "25 taps {} ms against a {floor} ms copy", f(taps, "median_ms"));
    // Every frame pass, children too, against the same floor.
    let passes = c["passes"].as_array().unwrap();
    for name in TOP_LEVEL.iter().copied().chain(["ssao/blur", "post/tonemap"]) {
        let p = passes.iter().find(|p| p["name"] == name).unwrap_or_else(|| panic!("no {name} in {c}"));
        assert!((f(p, "x_copy") - f(p, "median_ms") / floor).abs() < 1e-9, "{p}");
    }
}

/// A small scene for the panel's runs: a floor and a box under a sun, at 320x180 (the panel is
/// 260 points wide, so it needs more than the 160x90 the demo is profiled at).
const PANEL_SCENE: &str = r#"{
  "name": "Panel",
  "environment": { "sky_color": [0.2, 0.3, 0.5], "ambient": { "color": [1, 1, 1], "intensity": 0.6 } },
  "settings": { "shadow_map_size": 512, "cascades": 1 },
  "materials": { "floor": { "albedo": [0.5, 0.25, 0.125] }, "red": { "albedo": [0.8, 0.05, 0.05] } },
  "objects": [
    { "name": "camera", "position": [0, 3, 6], "look_at": [0, 0, 0], "camera": { "fov": 50 } },
    { "name": "sun", "rotation": [-50, 30, 0], "light": { "type": "directional", "intensity": 2.0, "shadows": true } },
    { "name": "floor", "scale": [20, 1, 20], "mesh": "builtin:plane", "material": "floor" },
    { "name": "box", "position": [-1.6, 0.5, 0], "mesh": "builtin:cube", "material": "red" }
  ]
}
"#;

fn panel_scene(dir: &std::path::Path) -> PathBuf {
    let path = dir.join("panel.jsonc");
    std::fs::write(&path, PANEL_SCENE).unwrap();
    path
}

#[test]
fn profile_panel_times_the_panel_as_a_pass_with_its_cpu_cost_beside_it() {
    let dir = scratch("panel");
    let scene = panel_scene(&dir);
    let run = |extra: &[&str]| {
        let out = Command::new(env!("CARGO_BIN_EXE_piazza"))
            .arg("profile")
            .arg(&scene)
            .args(["--size", "320x180", "--frames", "4", "--warmup", "1", "--panel", "--validation"])
            .args(extra)
            .output()
            .unwrap();
        let stdout = String::from_utf8(out.stdout).unwrap();
        assert!(out.status.success(), "{stdout}\n{}", String::from_utf8_lossy(&out.stderr));
        stdout
    };
    let stdout = run(&["--json"]);
    let report: Value = serde_json::from_str(&stdout).unwrap_or_else(|e| panic!("{e}:\n{stdout}"));
    assert_eq!(report["validation"]["errors"], 0, "{}", report["validation"]);
    let passes = report["passes"].as_array().unwrap();
    let names: Vec<&str> = passes.iter().map(|p| p["name"].as_str().unwrap()).collect();
    // Drawn last, over everything, as in the viewer.
    assert_eq!(names.last(), Some(&"panel"), "{names:?}");
    let panel = passes.last().unwrap();
    check_pass(panel);
    let cpu = &panel["cpu"];
    let (median, p95, max) = (f(cpu, "median_ms"), f(cpu, "p95_ms"), f(cpu, "max_ms"));
    println!("panel: GPU median {:.3} ms, CPU median {median:.3} ms", f(panel, "median_ms"));
    // egui lays out a few hundred widgets: well above nothing, well below a second.
    assert!(median > 0.01 && median <= p95 && p95 <= max && max < 1000.0, "panel cpu {cpu}");
    for other in &passes[..passes.len() - 1] {
        assert!(other.get("cpu").is_none(), "only the panel has a CPU cost beside it: {other}");
    }
    let table = run(&[]);
    let rows: Vec<&str> = table.lines().filter(|l| l.starts_with("panel")).collect();
    assert!(rows.len() == 2 && rows[1].starts_with("panel (CPU)"), "{table}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn profile_panel_draws_the_panel_at_the_right_over_the_profiled_frames() {
    use piazza::app::headless::{render_headless, HeadlessDesc};
    let dir = scratch("panel-pixels");
    let scene = panel_scene(&dir);
    let (w, h) = (320u32, 180u32);
    let render = |panel: bool| {
        let desc = HeadlessDesc { gpu: None, frames: 2, panel, ..HeadlessDesc::new(scene.clone(), (w, h)) };
        let result = render_headless(&desc).unwrap();
        let errors = result.validation.as_ref().map(|c| c.errors());
        assert_eq!(errors, Some(0), "validation errors with panel {panel}");
        assert_eq!(result.panel_cpu_ms.len(), if panel { 2 } else { 0 });
        let rgba = result.image.to_srgb8();
        let name = dir.join(format!("panel-{panel}.png"));
        image::save_buffer(&name, &rgba, w, h, image::ColorType::Rgba8).unwrap();
        println!("wrote {}", name.display());
        rgba
    };
    let (without, with) = (render(false), render(true));
    let px = |img: &[u8], x: u32, y: u32| {
        let i = ((y * w + x) * 4) as usize;
        [img[i], img[i + 1], img[i + 2]]
    };
    // The panel is PANEL_WIDTH (260) points plus egui's margins at scale factor 1: the image
    // left of it is untouched, and most of the panel's columns are egui's dark grey (27).
    let panel_left = w - 268;
    let mut changed_left = 0;
    let (mut grey_with, mut grey_without, mut total) = (0, 0, 0);
    for y in 0..h {
        for x in 0..w {
            let (a, b) = (px(&without, x, y), px(&with, x, y));
            if x + 8 < panel_left && a != b {
                changed_left += 1;
            }
            if x >= panel_left + 8 {
                total += 1;
                let grey = |p: [u8; 3]| p.iter().all(|&c| c.abs_diff(27) <= 3);
                grey_with += grey(b) as u32;
                grey_without += grey(a) as u32;
            }
        }
    }
    let share = |n: u32| n as f64 / total as f64;
    println!("panel columns in egui grey: {:.2} with, {:.2} without", share(grey_with), share(grey_without));
    assert_eq!(changed_left, 0, "the panel changed pixels left of it");
    assert!(share(grey_with) > 0.4 && share(grey_without) < 0.01, "the panel is not drawn at the right");
    if std::env::var_os("KEEP_PANEL_PNG").is_none() {
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
