//! CPU cost of glTF animation per frame: 1 000 animated nodes (a chain of ten under each of 100
//! roots, so world matrices propagate), each with a translation (LINEAR), a rotation (LINEAR,
//! slerp) and a scale (CUBICSPLINE) channel of 30 keyframes over 2 s, in one clip. Measured:
//! `Scene::seek_animation`, what a viewer frame does for it (sample every channel, write the
//! changed locals into the hierarchy), and `Scene::deforms` for a skinned mesh of 1 000 joints
//! (the joint matrices the deform pass uploads).

#[path = "../tests/gltf_builder/mod.rs"]
mod gltf_builder;

use criterion::{criterion_group, criterion_main, Criterion};
use gltf_builder::*;
use piazza::assets::Assets;
use piazza::scene::{Scene, ScriptRegistry};
use serde_json::{json, Value};

const ROOTS: usize = 100;
const CHAIN: usize = 10;
const KEYS: usize = 30;

/// The 1 000-node model; `skinned`: plus a mesh skinned to every node.
fn model(skinned: bool) -> Value {
    let mut b = Builder::default();
    let n = ROOTS * CHAIN;
    let times: Vec<f32> = (0..KEYS).map(|k| 2.0 * k as f32 / (KEYS - 1) as f32).collect();
    let input = b.accessor(&f32s(&times), FLOAT, KEYS, "SCALAR", false);
    let mut nodes = Vec::new();
    let mut samplers = Vec::new();
    let mut channels = Vec::new();
    for i in 0..n {
        let phase = i as f32 * 0.37;
        let t: Vec<f32> = times.iter().flat_map(|&s| [0.0, 0.5 + 0.1 * (s + phase).sin(), 0.0]).collect();
        let r: Vec<f32> = times
            .iter()
            .flat_map(|&s| {
                let a = 0.3 * (2.0 * s + phase).sin();
                [0.0, (a / 2.0).sin(), 0.0, (a / 2.0).cos()]
            })
            .collect();
        // CUBICSPLINE: in-tangent, value, out-tangent per key.
        let s: Vec<f32> =
            times.iter().flat_map(|&s| [[0.1f32; 3], [1.0 + 0.05 * (s + phase).cos(); 3], [0.1; 3]].concat()).collect();
        let (t, r, s) = (
            b.accessor(&f32s(&t), FLOAT, KEYS, "VEC3", false),
            b.accessor(&f32s(&r), FLOAT, KEYS, "VEC4", false),
            b.accessor(&f32s(&s), FLOAT, 3 * KEYS, "VEC3", false),
        );
        for (output, path, interpolation) in
            [(t, "translation", "LINEAR"), (r, "rotation", "LINEAR"), (s, "scale", "CUBICSPLINE")]
        {
            channels.push(json!({ "sampler": samplers.len(), "target": { "node": i, "path": path } }));
            samplers.push(json!({ "input": input, "output": output, "interpolation": interpolation }));
        }
        let children: Vec<usize> = if i % CHAIN + 1 < CHAIN { vec![i + 1] } else { vec![] };
        nodes.push(json!({ "name": format!("n{i}"), "children": children }));
    }
    let roots: Vec<usize> = (0..ROOTS).map(|r| r * CHAIN).collect();
    let mut rest = json!({
        "scenes": [{ "nodes": roots }],
        "nodes": nodes,
        "animations": [{ "name": "wave", "samplers": samplers, "channels": channels }],
    });
    if skinned {
        // A quad per joint, each vertex bound to its joint.
        let mut positions = Vec::new();
        let (mut joints, mut weights, mut indices) = (Vec::new(), Vec::new(), Vec::new());
        for j in 0..n {
            let x = (j % 40) as f32;
            let y = (j / 40) as f32;
            let base = positions.len() as u16;
            positions.extend([[x, y, 0.0], [x + 1.0, y, 0.0], [x + 1.0, y + 1.0, 0.0], [x, y + 1.0, 0.0]]);
            for _ in 0..4 {
                joints.extend([j as u16, 0, 0, 0]);
                weights.extend([1.0f32, 0.0, 0.0, 0.0]);
            }
            indices.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
        }
        let count = positions.len();
        let pos = b.positions(&positions);
        let joints = b.accessor(&u16s(&joints), UNSIGNED_SHORT, count, "VEC4", false);
        let weights = b.accessor(&f32s(&weights), FLOAT, count, "VEC4", false);
        let indices = b.accessor(&u16s(&indices), UNSIGNED_SHORT, indices.len(), "SCALAR", false);
        rest["nodes"].as_array_mut().unwrap().push(json!({ "name": "skinned", "mesh": 0, "skin": 0 }));
        rest["scenes"][0]["nodes"].as_array_mut().unwrap().push(json!(n));
        rest["skins"] = json!([{ "joints": (0..n).collect::<Vec<_>>() }]);
        rest["meshes"] = json!([{ "primitives": [{ "attributes": { "POSITION": pos, "JOINTS_0": joints, "WEIGHTS_0": weights }, "indices": indices }] }]);
    }
    b.gltf(rest)
}

fn scene(skinned: bool) -> Scene {
    let dir = std::env::temp_dir().join("piazza-bench");
    std::fs::create_dir_all(&dir).expect("temp dir");
    let file = dir.join(if skinned { "animated_1000_skinned.gltf" } else { "animated_1000.gltf" });
    std::fs::write(&file, serde_json::to_vec(&model(skinned)).expect("json")).expect("writing the model");
    let text = json!({ "objects": [{ "name": "m", "gltf": file }] }).to_string();
    Scene::from_str(&file.with_extension("scene.json"), &text, &mut Assets::new(), &ScriptRegistry::builtin())
        .unwrap_or_else(|e| panic!("{e}"))
}

fn bench(c: &mut Criterion) {
    let mut nodes = scene(false);
    assert_eq!(nodes.animators()[0].clips()[0].channels.len(), 3 * ROOTS * CHAIN, "every channel loaded");
    let mut t = 0.0;
    c.bench_function("animation/pose_1000_nodes", |b| {
        b.iter(|| {
            t = (t + 1.0 / 60.0) % 2.0; // a new time each frame, as playing does
            nodes.seek_animation(t);
        })
    });
    let mut skinned = scene(true);
    c.bench_function("animation/pose_and_joints_1000_skinned", |b| {
        b.iter(|| {
            t = (t + 1.0 / 60.0) % 2.0;
            skinned.seek_animation(t);
            std::hint::black_box(skinned.deforms());
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
