//! Stress: a generated scene of 100k objects and 1k point lights loads, culls and renders headless
//! for 1000 frames, and the process's memory after frame 1000 is no more than after frame 100
//! plus a small margin. The run takes ~13 minutes on lavapipe at 96x54, so it is ignored in `cargo test`:
//!
//! ```sh
//! cargo test --release --test stress -- --ignored --nocapture
//! ```
//!
//! (`PIAZZA_STRESS_FRAMES=N` for a shorter look). The figures are in docs/performance.md.

use piazza::app::headless::load_scene;
use piazza::testing::stress::{write_stress_scene, STRESS_LIGHTS, STRESS_OBJECTS};
use serde_json::Value;
use std::process::Command;

fn scratch(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("piazza-stress-{name}-{}", std::process::id()))
}

#[test]
fn the_generated_scene_loads_with_every_object_and_light_it_was_asked_for() {
    let dir = scratch("small");
    let path = write_stress_scene(&dir, 2_000, 20).unwrap();
    let (scene, assets) = load_scene(&path, None, 0.0).unwrap();
    // The objects, the ground plane, the sun, the lights and the camera.
    assert_eq!(scene.objects().count(), 2_000 + 1 + 1 + 20 + 1);
    assert_eq!(scene.draws(&assets).len(), 2_000 + 1);
    assert_eq!(scene.lights().count(), 20 + 1);
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Memory after `frame` in the report's `memory` list: (resident, peak) MiB.
fn memory_at(report: &Value, frame: u64) -> (f64, f64) {
    let samples = report["memory"].as_array().expect("--memory gives a memory list");
    let s = samples.iter().find(|s| s["frame"] == frame).unwrap_or_else(|| panic!("no sample at frame {frame}"));
    let mib = |k: &str| s[k].as_f64().unwrap() / 1024.0;
    (mib("rss_kib"), mib("peak_rss_kib"))
}

#[test]
#[ignore = "~13 minutes on lavapipe: cargo test --release --test stress -- --ignored --nocapture"]
fn a_hundred_thousand_objects_and_a_thousand_lights_render_a_thousand_frames_in_bounded_memory() {
    let frames: u64 = std::env::var("PIAZZA_STRESS_FRAMES").ok().and_then(|v| v.parse().ok()).unwrap_or(1000);
    let warmup = 3;
    let dir = scratch("full");
    let path = write_stress_scene(&dir, STRESS_OBJECTS, STRESS_LIGHTS).unwrap();
    let bytes = std::fs::metadata(&path).unwrap().len();
    println!("scene: {} ({:.1} MB)", path.display(), bytes as f64 / 1e6);
    let started = std::time::Instant::now();
    let run = Command::new(env!("CARGO_BIN_EXE_piazza"))
        .args(["profile", "--size", "96x54", "--memory", "--json", "--warmup", &warmup.to_string()])
        .args(["--frames", &(frames - warmup).to_string()])
        .arg(&path)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "profile failed:\n{stdout}\n{stderr}");
    let report: Value = serde_json::from_str(&stdout).unwrap_or_else(|e| panic!("{e}:\n{stdout}"));
    let c = &report["counters"];
    let (draws, culled) = (c["draws"].as_u64().unwrap(), c["culled"].as_u64().unwrap());
    println!(
        "{frames} frames in {:.0} s; load {:.0} ms, setup {:.0} ms; gbuffer {draws} draws, {culled} culled, {} triangles",
        started.elapsed().as_secs_f64(),
        report["load_ms"].as_f64().unwrap(),
        report["setup_ms"].as_f64().unwrap(),
        c["triangles"]
    );
    let wall = &report["cpu"]["frame"];
    println!(
        "frame wall ms: median {:.1}, p95 {:.1}, max {:.1}; GPU median {:.1}; prepare median {:.2} ms",
        wall["median_ms"].as_f64().unwrap(),
        wall["p95_ms"].as_f64().unwrap(),
        wall["max_ms"].as_f64().unwrap(),
        report["frame_median_ms"].as_f64().unwrap(),
        report["cpu"]["prepare"]["median_ms"].as_f64().unwrap()
    );
    for pass in report["passes"].as_array().unwrap() {
        println!("  {:<10} {:>9.2} ms", pass["name"].as_str().unwrap(), pass["median_ms"].as_f64().unwrap());
    }
    for s in report["memory"].as_array().unwrap() {
        let mib = |k: &str| s[k].as_f64().unwrap() / 1024.0;
        println!(
            "memory after frame {:>5}: RSS {:7.1} MiB, peak {:7.1} MiB",
            s["frame"],
            mib("rss_kib"),
            mib("peak_rss_kib")
        );
    }
    // Every object but the ground plane is a draw candidate; only a sliver is in view.
    assert_eq!(draws + culled, STRESS_OBJECTS as u64 + 1);
    assert!(draws > 0 && culled > 99 * draws, "{c}");
    if frames >= 1000 {
        let (rss100, peak100) = memory_at(&report, 100);
        let (rss1000, peak1000) = memory_at(&report, 1000);
        // A leak of 20 KiB a frame would add 17.6 MiB over these 900 frames; what llvmpipe allocates
        // and frees within a frame comes and goes by ~40 MiB, but every sample is taken at the
        // same point (after the fence and the timings), where it is steady.
        let margin = 16.0;
        assert!(peak1000 <= peak100 + margin, "peak grew from {peak100:.1} to {peak1000:.1} MiB");
        assert!(rss1000 <= rss100 + margin, "resident grew from {rss100:.1} to {rss1000:.1} MiB");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
