//! The deform pass (glsl/deform.comp): morph targets then skinning on the GPU, read back from
//! the mesh pool and checked against the CPU. A glTF made here exercises every path at once
//! (two morph targets with position, normal and tangent deltas at the mesh's default weights,
//! eight influences from JOINTS_0 as bytes and JOINTS_1 as shorts with weights that sum to 2,
//! a joint chain with inverse bind matrices, a mesh node moved off the origin, whose transform
//! the spec says skinning ignores), against the spec's formulas written out here; the sample
//! models (two skins, two morphs) against `scene::animation::deform` at a time mid-clip.
//! Tolerance: the issue's, 1e-4 of the deformed mesh's bounds.

mod gltf_builder;

use glam::{Mat3, Mat4, Quat, Vec3, Vec4Swizzles};
use gltf_builder::*;
use piazza::assets::{Assets, Vertex};
use piazza::render::scene_upload::SceneGpu;
use piazza::scene::animation::deform::deform_vertices;
use piazza::scene::{Scene, ScriptRegistry};
use piazza::testing::data::data_file;
use piazza::testing::GpuTest;
use serde_json::json;
use std::path::Path;

/// The largest relative error allowed: of the deformed positions' bounds, and of unit vectors.
const TOLERANCE: f32 = 1e-4;

/// One deformed object as read back: GPU vertices, rest vertices, morph weights, joints.
type Deformed = (Vec<Vertex>, Vec<Vertex>, Vec<f32>, Vec<Mat4>);

/// Renders `scene` once and reads back each deformed mesh's copy, with the CPU's view of it:
/// (GPU vertices, rest vertices, the frame's deform inputs) per deformed object.
fn deformed_on_gpu(scene: &Scene, assets: &Assets) -> Vec<Deformed> {
    let gpu = GpuTest::new();
    let rendered = gpu.render(64, 64, |r| Ok(SceneGpu::upload(r, assets, scene)?.frame(scene, assets)));
    let draws = scene.deforms();
    assert_eq!(rendered.scene.deforms.len(), draws.len(), "every deformed object reaches the renderer");
    assert!(!draws.is_empty(), "the scene has no deformed mesh");
    let out = rendered
        .scene
        .deforms
        .iter()
        .zip(&draws)
        .map(|(job, d)| {
            let read = rendered.renderer.mesh_pool().read_vertices(job.target).unwrap_or_else(|e| panic!("{e}"));
            (read, assets.mesh(d.source).vertices.clone(), d.weights.to_vec(), d.joints.clone())
        })
        .collect();
    gpu.assert_no_validation_errors();
    out
}

/// The largest position error over the bounds' largest side, and the largest normal and
/// tangent error (unit vectors), of `got` against `want`.
fn errors(got: &[Vertex], want: &[Vertex]) -> (f32, f32) {
    assert_eq!(got.len(), want.len(), "vertex count");
    let (lo, hi) = want
        .iter()
        .fold((Vec3::MAX, Vec3::MIN), |(lo, hi), v| (lo.min(Vec3::from(v.position)), hi.max(Vec3::from(v.position))));
    let size = (hi - lo).max_element().max(f32::MIN_POSITIVE);
    let mut position = 0.0f32;
    let mut direction = 0.0f32;
    for (g, w) in got.iter().zip(want) {
        position = position.max((Vec3::from(g.position) - Vec3::from(w.position)).abs().max_element() / size);
        direction = direction.max((Vec3::from(g.normal) - Vec3::from(w.normal)).abs().max_element());
        let (gt, wt) = (Vec3::from_slice(&g.tangent[..3]), Vec3::from_slice(&w.tangent[..3]));
        direction = direction.max((gt - wt).abs().max_element());
        assert_eq!(g.tangent[3], w.tangent[3], "the bitangent sign is kept");
        assert_eq!((g.uv, g.color), (w.uv, w.color), "what deforming does not touch stays");
    }
    (position, direction)
}

fn scene_of(model: &Path, time: f64) -> (Scene, Assets) {
    let text = json!({ "objects": [{ "name": "m", "gltf": model.to_string_lossy() }] }).to_string();
    let mut assets = Assets::new();
    let file = model.with_extension("scene.json");
    let mut scene =
        Scene::from_str(&file, &text, &mut assets, &ScriptRegistry::builtin()).unwrap_or_else(|e| panic!("{e}"));
    scene.advance_to(time);
    (scene, assets)
}

// The hand-made model: four vertices, two morph targets, three joints.
const REST: [[f32; 3]; 4] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 2.0, 0.0], [0.0, 2.0, 0.5]];
const NORMALS: [[f32; 3]; 4] = [[0.0, 0.0, 1.0]; 4];
const TANGENTS: [[f32; 4]; 4] =
    [[1.0, 0.0, 0.0, 1.0], [1.0, 0.0, 0.0, -1.0], [1.0, 0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 1.0]];
const DELTAS: [[[f32; 3]; 4]; 2] = [
    [[0.0, 0.0, 0.3], [0.1, 0.0, 0.0], [0.0, 0.2, 0.0], [0.0, 0.0, 0.0]],
    [[0.2, 0.1, 0.0], [0.0, 0.0, 0.0], [0.0, -0.4, 0.1], [0.3, 0.0, 0.0]],
];
const NORMAL_DELTAS: [[[f32; 3]; 4]; 2] =
    [[[0.3, 0.0, 0.0]; 4], [[0.0, 0.5, 0.0], [0.0, 0.0, 0.0], [0.0, 0.5, 0.0], [0.0, 0.0, 0.0]]];
const TANGENT_DELTAS: [[[f32; 3]; 4]; 2] = [[[0.0, 0.4, 0.0]; 4], [[0.0, 0.0, 0.2]; 4]];
const MORPH_WEIGHTS: [f32; 2] = [0.5, 0.75];
/// Per vertex, JOINTS_0 then JOINTS_1 and WEIGHTS_0 then WEIGHTS_1 (summing to 2: normalised).
const JOINTS: [[u16; 8]; 4] =
    [[0, 1, 0, 0, 2, 0, 0, 0], [0, 0, 0, 0, 0, 0, 0, 0], [1, 2, 0, 0, 0, 1, 0, 0], [2, 0, 0, 0, 1, 0, 0, 0]];
const WEIGHTS: [[f32; 8]; 4] = [
    [1.0, 0.6, 0.0, 0.0, 0.4, 0.0, 0.0, 0.0],
    [2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [0.5, 0.5, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0],
    [1.2, 0.0, 0.0, 0.0, 0.8, 0.0, 0.0, 0.0],
];
/// The joints' rest locals (translation, rotation about z in radians, scale) as the file gives
/// them, joint 1 under joint 0, joint 2 under joint 1; and joint 1's rotation at t = 1, a key.
const JOINT_LOCALS: [([f32; 3], f32, f32); 3] =
    [([0.0, 0.0, 0.0], 0.2, 1.0), ([0.0, 1.0, 0.0], 0.0, 1.0), ([0.0, 1.0, 0.0], -0.3, 1.5)];
const JOINT1_AT_1: f32 = 0.9;
const MESH_NODE: [f32; 3] = [5.0, 0.0, -2.0];

fn local(t: [f32; 3], angle: f32, scale: f32) -> Mat4 {
    Mat4::from_scale_rotation_translation(Vec3::splat(scale), Quat::from_rotation_z(angle), Vec3::from(t))
}

/// The joints' world matrices with joint 1 turned to `angle1`.
fn joint_worlds(angle1: f32) -> [Mat4; 3] {
    let l = |i: usize, angle: f32| local(JOINT_LOCALS[i].0, angle, JOINT_LOCALS[i].2);
    let w0 = l(0, JOINT_LOCALS[0].1);
    let w1 = w0 * l(1, angle1);
    [w0, w1, w1 * l(2, JOINT_LOCALS[2].1)]
}

fn every_path_model() -> serde_json::Value {
    let mut b = Builder::default();
    let flat = |v: &[[f32; 3]]| v.iter().flatten().copied().collect::<Vec<f32>>();
    let pos = b.positions(&REST);
    let nrm = b.accessor(&f32s(&flat(&NORMALS)), FLOAT, 4, "VEC3", false);
    let tan = b.accessor(&f32s(&TANGENTS.concat()), FLOAT, 4, "VEC4", false);
    let targets: Vec<_> = (0..2)
        .map(|t| {
            let p = b.positions(&DELTAS[t]);
            let n = b.accessor(&f32s(&flat(&NORMAL_DELTAS[t])), FLOAT, 4, "VEC3", false);
            let g = b.accessor(&f32s(&flat(&TANGENT_DELTAS[t])), FLOAT, 4, "VEC3", false);
            json!({ "POSITION": p, "NORMAL": n, "TANGENT": g })
        })
        .collect();
    let j0: Vec<u8> = JOINTS.iter().flat_map(|j| j[..4].iter().map(|&x| x as u8)).collect();
    let j1: Vec<u16> = JOINTS.iter().flat_map(|j| j[4..].to_vec()).collect();
    let joints0 = b.accessor(&j0, UNSIGNED_BYTE, 4, "VEC4", false);
    let joints1 = b.accessor(&u16s(&j1), UNSIGNED_SHORT, 4, "VEC4", false);
    let w0: Vec<f32> = WEIGHTS.iter().flat_map(|w| w[..4].to_vec()).collect();
    let w1: Vec<f32> = WEIGHTS.iter().flat_map(|w| w[4..].to_vec()).collect();
    let weights0 = b.accessor(&f32s(&w0), FLOAT, 4, "VEC4", false);
    let weights1 = b.accessor(&f32s(&w1), FLOAT, 4, "VEC4", false);
    let indices = b.accessor(&u16s(&[0, 1, 2, 0, 2, 3]), UNSIGNED_SHORT, 6, "SCALAR", false);
    // Bind pose: the rest pose; the inverse bind matrices undo it.
    let ibm: Vec<f32> = joint_worlds(JOINT_LOCALS[1].1).iter().flat_map(|m| m.inverse().to_cols_array()).collect();
    let ibm = b.accessor(&f32s(&ibm), FLOAT, 3, "MAT4", false);
    let times = b.accessor(&f32s(&[0.0, 1.0, 2.0]), FLOAT, 3, "SCALAR", false);
    let q = |a: f32| Quat::from_rotation_z(a).to_array();
    let rot = b.accessor(&f32s(&[q(0.0), q(JOINT1_AT_1), q(0.0)].concat()), FLOAT, 3, "VEC4", false);
    let node = |i: usize, children: &[usize]| {
        let (t, a, s) = JOINT_LOCALS[i];
        json!({ "name": format!("j{i}"), "translation": t, "rotation": q(a), "scale": [s, s, s], "children": children })
    };
    b.gltf(json!({
        "scenes": [{ "nodes": [0, 1] }],
        "nodes": [{ "name": "mesh", "mesh": 0, "skin": 0, "translation": MESH_NODE }, node(0, &[2]), node(1, &[3]), node(2, &[])],
        "skins": [{ "joints": [1, 2, 3], "inverseBindMatrices": ibm }],
        "meshes": [{ "primitives": [{ "attributes": { "POSITION": pos, "NORMAL": nrm, "TANGENT": tan,
            "JOINTS_0": joints0, "WEIGHTS_0": weights0, "JOINTS_1": joints1, "WEIGHTS_1": weights1 },
            "indices": indices, "targets": targets }], "weights": MORPH_WEIGHTS }],
        "animations": [{ "samplers": [{ "input": times, "output": rot, "interpolation": "LINEAR" }],
            "channels": [{ "sampler": 0, "target": { "node": 2, "path": "rotation" } }] }],
    }))
}

/// The spec's formulas for source vertex `i` at t = 1, in the mesh node's space (piazza
/// places the result with the node's world matrix, so the node's own transform cancels).
fn expected(i: usize) -> (Vec3, Vec3, Vec3) {
    let (mut p, mut n, mut t) = (Vec3::from(REST[i]), Vec3::from(NORMALS[i]), Vec3::from_slice(&TANGENTS[i][..3]));
    for k in 0..2 {
        p += MORPH_WEIGHTS[k] * Vec3::from(DELTAS[k][i]);
        n += MORPH_WEIGHTS[k] * Vec3::from(NORMAL_DELTAS[k][i]);
        t += MORPH_WEIGHTS[k] * Vec3::from(TANGENT_DELTAS[k][i]);
    }
    let bind = joint_worlds(JOINT_LOCALS[1].1);
    let now = joint_worlds(JOINT1_AT_1);
    let to_mesh = Mat4::from_translation(Vec3::from(MESH_NODE)).inverse();
    let sum: f32 = WEIGHTS[i].iter().sum();
    let (mut skin, mut normal) = (Mat4::ZERO, Mat3::ZERO);
    for k in 0..8 {
        let w = WEIGHTS[i][k] / sum;
        let j = JOINTS[i][k] as usize;
        let m = to_mesh * now[j] * bind[j].inverse();
        skin += m * w;
        normal += Mat3::from_mat4(m).inverse().transpose() * w;
    }
    let p = (skin * p.extend(1.0)).xyz();
    (p, (normal * n).normalize(), (Mat3::from_mat4(skin) * t).normalize())
}

#[test]
fn morph_then_skin_on_the_gpu_matches_the_spec_on_every_path() {
    let dir = std::env::temp_dir().join(format!("piazza-gpu-deform-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let model = dir.join("every_path.gltf");
    std::fs::write(&model, serde_json::to_vec(&every_path_model()).unwrap()).unwrap();
    let (scene, assets) = scene_of(&model, 1.0);
    let deformed = deformed_on_gpu(&scene, &assets);
    let (gpu, rest, _, _) = &deformed[0];
    let span = 3.0; // the deformed mesh's bounds are about this wide
    for (v, r) in gpu.iter().zip(rest) {
        let i = REST.iter().position(|p| *p == r.position).expect("each built vertex is one of the file's");
        let (p, n, t) = expected(i);
        let (got_p, got_n, got_t) = (Vec3::from(v.position), Vec3::from(v.normal), Vec3::from_slice(&v.tangent[..3]));
        assert!((got_p - p).abs().max_element() <= TOLERANCE * span, "vertex {i}: position {got_p} expected {p}");
        assert!((got_n - n).abs().max_element() <= TOLERANCE, "vertex {i}: normal {got_n} expected {n}");
        assert!((got_t - t).abs().max_element() <= TOLERANCE, "vertex {i}: tangent {got_t} expected {t}");
        assert_eq!(v.tangent[3], TANGENTS[i][3], "vertex {i}: the bitangent sign is kept");
        // It moved: a wrong order (skin before morph) or a missing term would not land here.
        assert!((got_p - Vec3::from(REST[i])).length() > 0.05, "vertex {i} did not move");
    }
}

/// GPU against the CPU reference for a sample model at `time`; returns the position error.
fn sample_model_matches_the_cpu(model: &str, time: f64, skinned: bool) -> f32 {
    let path = data_file(format!("gltf-ext/models/{model}/glTF/{model}.gltf"));
    let (scene, assets) = scene_of(&path, time);
    let mut worst = 0.0f32;
    for (gpu, rest, weights, joints) in deformed_on_gpu(&scene, &assets) {
        assert_eq!(!joints.is_empty(), skinned, "{model}: skinned");
        let cpu = deform_vertices(&rest, scene.deforms()[0].deform, &weights, &joints);
        let moved = cpu.iter().zip(&rest).any(|(c, r)| c.position != r.position);
        assert!(moved, "{model} at {time} s: the pose is the rest pose, so the test checks nothing");
        let (position, direction) = errors(&gpu, &cpu);
        assert!(position <= TOLERANCE, "{model} at {time} s: position error {position:e} of the bounds");
        assert!(direction <= TOLERANCE, "{model} at {time} s: normal or tangent error {direction:e}");
        worst = worst.max(position);
    }
    piazza::testing::report(&format!(
        "deform: {model} at {time} s, GPU vs CPU position error {worst:.2e} of the bounds"
    ));
    worst
}

// Three times per model, spread over its clips (SimpleSkin's 5.5 s clip bends one way, then
// the other; RiggedSimple's is 2.08 s; AnimatedMorphCube's two weights run over 4.2 s;
// MorphStressTest's three clips end at 2.0, 6.4 and 9.4 s, each at weight 0: without looping
// its pose at 7 s is the rest pose).

#[test]
fn skinned_sample_models_match_cpu_skinning() {
    for t in [0.75, 1.25, 3.75] {
        sample_model_matches_the_cpu("SimpleSkin", t, true);
    }
    for t in [0.5, 1.0, 1.6] {
        sample_model_matches_the_cpu("RiggedSimple", t, true);
    }
}

#[test]
fn morphed_sample_models_match_cpu_morphing() {
    for t in [1.0, 2.0, 3.2] {
        sample_model_matches_the_cpu("AnimatedMorphCube", t, false);
    }
    for t in [1.0, 3.5, 5.0] {
        sample_model_matches_the_cpu("MorphStressTest", t, false);
    }
}
