//! `piazza profile --stats`: each pass's pipeline statistics, checked against what the passes
//! must make the pipeline do (a fullscreen triangle shades every pixel once, the culler runs one
//! thread per object in groups of 64, a pass counts its children), in the JSON, the trace and
//! the table.

use serde_json::Value;
use std::path::PathBuf;
use std::process::{Command, Output};

const SCENE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/piazza.jsonc");
const SIZE: (u64, u64) = (160, 90);
const COUNTERS: [&str; 4] = ["vertices", "primitives", "fragments", "compute"];

fn profile(args: &[&str]) -> Output {
    let run = Command::new(env!("CARGO_BIN_EXE_piazza"))
        .args(["profile", SCENE, "--size", &format!("{}x{}", SIZE.0, SIZE.1), "--frames", "3", "--warmup", "1"])
        // Shadows rendered every frame, so the shadow pass and its cascades are counted too.
        .args(["--shadow-cache", "off"])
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

fn counter(pass: &Value, name: &str) -> u64 {
    pass["pipeline"][name].as_u64().unwrap_or_else(|| panic!("{}: no pipeline.{name} in {pass}", pass["name"]))
}

fn find<'a>(passes: &'a [Value], path: &str) -> &'a Value {
    let (head, rest) = path.split_once('/').map_or((path, None), |(h, r)| (h, Some(r)));
    let pass = passes
        .iter()
        .find(|p| p["name"].as_str().and_then(|n| n.rsplit('/').next()) == Some(head))
        .unwrap_or_else(|| panic!("no pass {head} among {:?}", passes.iter().map(|p| &p["name"]).collect::<Vec<_>>()));
    match rest {
        Some(rest) => find(pass["children"].as_array().unwrap(), rest),
        None => pass,
    }
}

/// Every pass has the four counters, and each counter of a pass holds at least its children's
/// sum (its own work outside them comes on top); returns how many passes it saw.
fn check_sums(pass: &Value) -> usize {
    let children = pass["children"].as_array().unwrap();
    for name in COUNTERS {
        let own = counter(pass, name);
        let sum: u64 = children.iter().map(|c| counter(c, name)).sum();
        assert!(own >= sum, "{}: {name} {own} < its children's {sum}", pass["name"]);
    }
    1 + children.iter().map(check_sums).sum::<usize>()
}

#[test]
fn stats_count_each_pass_as_its_work_demands() {
    let run = profile(&["--stats", "--json", "--validation"]);
    let report: Value = serde_json::from_slice(&run.stdout).expect("one JSON object on stdout");
    assert_eq!(report["validation"]["errors"], 0, "{}", report["validation"]);
    let passes = report["passes"].as_array().unwrap();
    let seen: usize = passes.iter().map(check_sums).sum();
    assert!(seen >= 15, "only {seen} passes counted");

    // A fullscreen triangle: three vertices, every pixel shaded once. Clipped to the screen it
    // may leave the clipper as several primitives (a triangle clipped by the four sides is at
    // most a 7-gon: 5 triangles), and a device may shade a few pixels more than once where
    // those meet (lavapipe shades the 4x4 blocks an inner edge crosses for each side: 7% more
    // at 160x90, 2.5% at 320x180).
    let pixels = SIZE.0 * SIZE.1;
    for path in ["lighting", "ssao/sample", "ssao/blur", "post/sharpen"] {
        let pass = find(passes, path);
        assert_eq!(counter(pass, "vertices"), 3, "{path}: {pass}");
        assert!((1..=5).contains(&counter(pass, "primitives")), "{path}: {pass}");
        let fragments = counter(pass, "fragments");
        assert!(
            (pixels..=pixels + pixels / 10).contains(&fragments),
            "{path}: {fragments} fragments for {pixels} pixels"
        );
        assert_eq!(counter(pass, "compute"), 0, "{path}: {pass}");
    }
    // The SSAO group does nothing of its own: it is exactly its two children.
    let ssao = find(passes, "ssao");
    for name in COUNTERS {
        assert_eq!(
            counter(ssao, name),
            counter(find(passes, "ssao/sample"), name) + counter(find(passes, "ssao/blur"), name)
        );
    }

    // The culler: one thread per object, in workgroups of 64, and nothing drawn.
    let objects = report["gpu_cull"]["tested"].as_u64().expect("gpu culling on lavapipe");
    for path in ["cull", "cull_late"] {
        let pass = find(passes, path);
        assert_eq!(counter(pass, "compute"), objects.div_ceil(64) * 64, "{path}: {pass} for {objects} objects");
        assert_eq!(counter(pass, "fragments") + counter(pass, "vertices"), 0, "{path}: {pass}");
    }

    // The G-buffer draws the scene's triangles: some shaded, no compute.
    let gbuffer = find(passes, "gbuffer");
    assert!(counter(gbuffer, "vertices") > 0 && counter(gbuffer, "primitives") > 0, "{gbuffer}");
    assert!(counter(gbuffer, "fragments") > pixels / 4, "{gbuffer}");
    assert_eq!(counter(gbuffer, "compute"), 0, "{gbuffer}");
    // Each cascade is counted, and the shadow pass holds their sum.
    let light = find(passes, "shadow/light0");
    let cascades = light["children"].as_array().unwrap();
    assert_eq!(cascades.len(), 4, "{light}");
    let sum: u64 = cascades.iter().map(|c| counter(c, "primitives")).sum();
    assert_eq!(counter(light, "primitives"), sum, "{light}");
}

#[test]
fn stats_are_in_the_trace_and_the_table_and_absent_without_the_flag() {
    let dir = std::env::temp_dir().join(format!("piazza-profile-stats-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let trace: PathBuf = dir.join("trace.json");
    let table = profile(&["--stats", "--trace", trace.to_str().unwrap()]);
    let table = String::from_utf8(table.stdout).unwrap();
    let heading = table.lines().find(|l| l.starts_with("pass (GPU)")).expect("a pass table");
    for column in COUNTERS {
        assert!(heading.contains(column), "no {column} column in {heading:?}");
    }
    let lighting = table.lines().find(|l| l.starts_with("lighting ")).expect("a lighting row");
    let numbers: Vec<&str> = lighting.split_whitespace().collect();
    assert_eq!(numbers.len(), 9, "{lighting:?}: name, 3 times, share, 4 counters");
    assert_eq!(numbers[5], "3", "{lighting:?}: the fullscreen triangle's vertices");

    let events: Value = serde_json::from_slice(&std::fs::read(&trace).unwrap()).unwrap();
    let events = events["traceEvents"].as_array().or(events.as_array()).expect("trace events").clone();
    let gpu_lighting: Vec<&Value> = events.iter().filter(|e| e["name"] == "lighting" && e["cat"] == "gpu").collect();
    assert_eq!(gpu_lighting.len(), 3, "one lighting event per measured frame");
    for e in gpu_lighting {
        assert_eq!(e["args"]["pipeline"]["vertices"], 3, "{e}");
    }

    let plain = profile(&["--json"]);
    let plain = String::from_utf8(plain.stdout).unwrap();
    assert!(!plain.contains("\"pipeline\""), "statistics reported without --stats");
    let _ = std::fs::remove_dir_all(&dir);
}
