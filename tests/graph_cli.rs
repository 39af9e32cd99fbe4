//! `piazza graph`: the frame's render graph for every shipped scene, as JSON and as Graphviz,
//! with validation on.

use serde_json::Value;
use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::process::Command;

fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn shipped_scenes() -> Vec<PathBuf> {
    let dir = repo().join("scenes");
    let mut scenes: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "jsonc"))
        .collect();
    scenes.sort();
    assert!(scenes.len() >= 10, "the shipped scenes are missing from {}: {scenes:?}", dir.display());
    scenes
}

/// `piazza --validation graph SCENE --size 64x36 ARGS...` (no `--json` or `--dot`: the text).
fn graph(scene: &Path, args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_piazza"))
        .args(["--validation", "graph"])
        .arg(scene)
        .args(["--size", "64x36"])
        .args(args)
        .output()
        .expect("running piazza graph");
    let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "{}: {stderr}", scene.display());
    assert!(stderr.contains("validation: 0 errors"), "{}: {stderr}", scene.display());
    stdout.into_owned()
}

fn edge_name(edge: &Value) -> (&str, bool) {
    match edge {
        Value::String(name) => (name, false),
        _ => (edge["resource"].as_str().unwrap(), edge["history"] == true),
    }
}

#[test]
fn every_shipped_scene_has_a_graph_whose_edges_name_its_resources() {
    for scene in shipped_scenes() {
        let json: Value = serde_json::from_str(&graph(&scene, &["--json"])).unwrap();
        let name = scene.display();
        let resources: HashSet<&str> =
            json["resources"].as_array().unwrap().iter().map(|r| r["name"].as_str().unwrap()).collect();
        let passes = json["passes"].as_array().unwrap();
        assert!(passes.len() >= 5, "{name}: {passes:?}");
        let mut seen = HashSet::new();
        let mut written: HashSet<&str> =
            json["imported"].as_array().unwrap().iter().filter_map(|i| i.as_str()).collect();
        for pass in passes {
            let pass_name = pass["name"].as_str().unwrap();
            assert!(seen.insert(pass_name), "{name}: two passes named {pass_name}");
            assert!(["graphics", "compute", "transfer"].contains(&pass["queue"].as_str().unwrap()), "{pass}");
            for read in pass["reads"].as_array().unwrap() {
                let (r, _) = edge_name(read);
                assert!(resources.contains(r), "{name}: {pass_name} reads {r}, not a resource");
                assert!(written.contains(r), "{name}: {pass_name} reads {r} before anything wrote it");
            }
            for write in pass["writes"].as_array().unwrap() {
                let (r, history) = edge_name(write);
                assert!(resources.contains(r) && !history, "{name}: {pass_name} writes {write}");
                written.insert(r);
            }
        }
        // The frame ends in the output, which the last pass that touches it writes.
        assert!(written.contains("output"), "{name}: nothing writes the output");
        for (p, needs) in [("lighting", "hdr"), ("post/tonemap", "")] {
            let pass = passes.iter().find(|x| x["name"] == p).unwrap_or_else(|| panic!("{name}: no {p}"));
            if !needs.is_empty() {
                assert!(pass["writes"].as_array().unwrap().iter().any(|w| w == needs), "{name}: {pass}");
            }
        }
    }
}

#[test]
fn the_demo_reads_last_frames_visibility_and_the_dot_dashes_it() {
    let demo = repo().join("scenes/piazza.jsonc");
    // The graph is the second frame's; with the shadow cache on it keeps every map of the first
    // (nothing moved) and has no shadow pass, so the order is read with the cache off.
    let json: Value = serde_json::from_str(&graph(&demo, &["--json", "--shadow-cache", "off"])).unwrap();
    let passes = json["passes"].as_array().unwrap();
    let names: Vec<&str> = passes.iter().map(|p| p["name"].as_str().unwrap()).collect();
    // GPU culling's early pass reads what last frame's late pass wrote; the late pass reads the
    // pyramid built from this frame's depth.
    let early = &passes[names.iter().position(|&n| n == "cull/frustum").expect("cull/frustum")];
    assert!(
        early["reads"]
            .as_array()
            .unwrap()
            .contains(&serde_json::json!({"resource": "cull_visibility", "history": true})),
        "{early}"
    );
    let late = &passes[names.iter().position(|&n| n == "cull_late").expect("cull_late")];
    assert!(late["reads"].as_array().unwrap().iter().any(|r| r == "hiz_level0"), "{late}");
    let order = |n: &str| names.iter().position(|&x| x == n).unwrap_or_else(|| panic!("no {n} in {names:?}"));
    assert!(order("shadow") < order("gbuffer") && order("gbuffer") < order("hiz/level0"));
    assert!(order("gbuffer_late") < order("lighting") && order("lighting") < order("post/tonemap"));

    let dot = graph(&demo, &["--dot", "--shadow-cache", "off"]);
    assert!(dot.starts_with("digraph frame {") && dot.trim_end().ends_with('}'), "{dot}");
    assert!(dot.contains("\"r:cull_visibility\" -> \"p:cull/frustum\" [style=dashed];"), "{dot}");
    assert!(dot.contains("\"p:lighting\" -> \"r:hdr\";"), "{dot}");
    for name in &names {
        assert!(dot.contains(&format!("\"p:{name}\" [label=")), "no box for {name}");
    }
}

#[test]
fn the_ascii_and_debug_scenes_show_their_passes_steps() {
    let ascii: Value = serde_json::from_str(&graph(&repo().join("scenes/ascii.jsonc"), &["--json"])).unwrap();
    let names: Vec<&str> = ascii["passes"].as_array().unwrap().iter().map(|p| p["name"].as_str().unwrap()).collect();
    for step in ["post/ascii/blur", "post/ascii/edges", "post/ascii/cells", "post/ascii/compose"] {
        assert!(names.contains(&step), "{step} not in {names:?}");
    }
    let text = graph(&repo().join("scenes/ascii.jsonc"), &[]);
    assert!(text.contains("post/ascii/compose") && text.contains("resources:"), "{text}");
    let debug: Value = serde_json::from_str(&graph(
        &repo().join("scenes/debug.jsonc"),
        &["--json", "--debug-view", "normal,wireframe,bounds"],
    ))
    .unwrap();
    let names: Vec<&str> = debug["passes"].as_array().unwrap().iter().map(|p| p["name"].as_str().unwrap()).collect();
    for pass in ["debug/views", "debug/wireframe", "debug/lines"] {
        assert!(names.contains(&pass), "no {pass} in {names:?}");
    }
}

/// The first and last pass (by position) that use a resource.
type Life = (usize, usize);

/// The first and last pass (by position) that reads or writes each resource; an exported one
/// lives to the end of the frame.
fn lives(json: &Value) -> std::collections::HashMap<String, Life> {
    let passes = json["passes"].as_array().unwrap();
    let mut lives = std::collections::HashMap::new();
    for (i, pass) in passes.iter().enumerate() {
        for edge in pass["reads"].as_array().unwrap().iter().chain(pass["writes"].as_array().unwrap()) {
            let life = lives.entry(edge_name(edge).0.to_string()).or_insert((i, i));
            life.1 = i;
        }
    }
    for r in json["resources"].as_array().unwrap() {
        if let (Some(life), true) = (lives.get_mut(r["name"].as_str().unwrap()), r["exported"] == true) {
            life.1 = passes.len();
        }
    }
    lives
}

/// A resource of a block of shared memory: its name, its life, the image it is a part of.
type BlockMember<'j> = (&'j str, Life, Option<&'j str>);

#[test]
fn transients_that_share_memory_are_never_in_use_at_once_in_any_shipped_scene() {
    let mut shared = 0;
    for scene in shipped_scenes() {
        let json: Value = serde_json::from_str(&graph(&scene, &["--json"])).unwrap();
        let lives = lives(&json);
        // The parts of one image (`part_of`) may be in use at once.
        let mut blocks: std::collections::BTreeMap<u64, Vec<BlockMember>> = Default::default();
        for r in json["resources"].as_array().unwrap() {
            let name = r["name"].as_str().unwrap();
            match (r["memory_block"].as_u64(), lives.get(name)) {
                (Some(block), Some(&life)) => {
                    blocks.entry(block).or_default().push((name, life, r["part_of"].as_str()))
                }
                (Some(_), None) => {} // not used this frame: it may share with anything
                (None, _) => {}
            }
            if r["memory_block"].as_u64().is_some() {
                assert_eq!(r["lifetime"], "transient", "{}: only transients share memory: {r}", scene.display());
            }
        }
        for (block, members) in &blocks {
            for (i, &(a, la, pa)) in members.iter().enumerate() {
                for &(b, lb, pb) in &members[i + 1..] {
                    assert!(
                        la.1 < lb.0 || lb.1 < la.0 || (pa.is_some() && pa == pb),
                        "{}: {a} {la:?} and {b} {lb:?} share block {block}",
                        scene.display()
                    );
                }
            }
            shared += usize::from(members.len() > 1);
        }
    }
    assert!(shared > 0, "some shipped scene has two targets used in one block, one after the other");
}
