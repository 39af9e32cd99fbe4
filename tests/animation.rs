//! glTF animation sampling (#32): every interpolation and path against the spec's formulas
//! evaluated here independently, clamping and looping, several clips at once, the Khronos
//! InterpolationTest and BoxAnimated files, and the refusals of malformed animation data.

// The reference formulas index by component, as the spec writes them.
#![allow(clippy::needless_range_loop)]

mod gltf_builder;

use glam::{Quat, Vec3};
use gltf_builder::*;
use piazza::assets::gltf::{parse_gltf, Interpolation, Keyframes};
use piazza::assets::Assets;
use piazza::scene::animation::sample::sample;
use piazza::scene::{Scene, ScriptRegistry};
use piazza::testing::data::data_file;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

const TIMES: [f32; 4] = [0.5, 1.25, 2.0, 3.5];

/// The spec's interval search, written out: the last keyframe at or before `t`.
fn interval(t: f32) -> Option<(usize, f32, f32)> {
    for k in 0..TIMES.len() - 1 {
        if TIMES[k] <= t && t < TIMES[k + 1] {
            return Some((k, (t - TIMES[k]) / (TIMES[k + 1] - TIMES[k]), TIMES[k + 1] - TIMES[k]));
        }
    }
    None
}

/// The reference for a channel of `c` components: `values` holds, per keyframe, the value (or
/// for cubic, the in-tangent, value and out-tangent triple).
fn reference(interp: Interpolation, values: &[f32], c: usize, t: f32, rotation: bool) -> Vec<f32> {
    let cubic = interp == Interpolation::CubicSpline;
    let v = |k: usize| -> Vec<f32> {
        let base = if cubic { (3 * k + 1) * c } else { k * c };
        values[base..base + c].to_vec()
    };
    let out = if t <= TIMES[0] {
        v(0)
    } else if t >= TIMES[3] {
        v(3)
    } else {
        let (k, s, td) = interval(t).unwrap();
        match interp {
            Interpolation::Step => v(k),
            Interpolation::Linear if rotation => {
                let q0 = Quat::from_slice(&v(k));
                let q1 = Quat::from_slice(&v(k + 1));
                q0.slerp(q1, s).to_array().to_vec() // glam takes the shorter arc
            }
            Interpolation::Linear => (0..c).map(|i| v(k)[i] * (1.0 - s) + v(k + 1)[i] * s).collect(),
            Interpolation::CubicSpline => {
                // The spec's Hermite basis in matrix form: [s^3 s^2 s 1] * M * [p0 m0 p1 m1].
                let b = |k: usize, which: usize| values[(3 * k + which) * c..(3 * k + which + 1) * c].to_vec();
                let (p0, m0, p1, m1) = (v(k), b(k, 2), v(k + 1), b(k + 1, 0));
                let pw = [s * s * s, s * s, s, 1.0];
                let m = [[2.0, 1.0, -2.0, 1.0], [-3.0, -2.0, 3.0, -1.0], [0.0, 1.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]];
                let w: Vec<f32> = (0..4).map(|j| (0..4).map(|r| pw[r] * m[r][j]).sum()).collect();
                (0..c).map(|i| w[0] * p0[i] + w[1] * td * m0[i] + w[2] * p1[i] + w[3] * td * m1[i]).collect()
            }
        }
    };
    if rotation {
        let q = Quat::from_slice(&out).normalize();
        q.to_array().to_vec()
    } else {
        out
    }
}

fn keys(interp: Interpolation, c: usize, rotation: bool) -> Keyframes {
    let per = if interp == Interpolation::CubicSpline { 3 } else { 1 };
    let mut values = Vec::new();
    for k in 0..TIMES.len() {
        for j in 0..per * c {
            values.push(((k * 7 + j * 3) % 11) as f32 * 0.37 - 1.5);
        }
        if rotation && interp != Interpolation::CubicSpline {
            let q = Quat::from_slice(&values[k * 4..k * 4 + 4]).normalize();
            // Every other keyframe on the far hemisphere, so the shorter-arc rule matters.
            let q = if k % 2 == 1 { -q } else { q };
            values[k * 4..k * 4 + 4].copy_from_slice(&q.to_array());
        }
    }
    Keyframes { interpolation: interp, times: TIMES.to_vec(), values, components: c }
}

#[test]
fn every_interpolation_of_every_component_count_matches_the_spec_formulas() {
    for interp in [Interpolation::Step, Interpolation::Linear, Interpolation::CubicSpline] {
        // Scalars (one weight), 3 (translation, scale), 4 (rotation), 5 (five weights).
        for (c, rotation) in [(1, false), (3, false), (4, true), (5, false)] {
            let k = keys(interp, c, rotation);
            let mut t = -0.5f32;
            while t < 4.5 {
                let mut got = vec![0.0; c];
                sample(&k, t, rotation, &mut got);
                let want = reference(interp, &k.values, c, t, rotation);
                for i in 0..c {
                    // A quaternion and its negation are the same rotation.
                    let close = (got[i] - want[i]).abs() < 2e-5
                        || (rotation && got.iter().zip(&want).all(|(a, b)| (a + b).abs() < 2e-5));
                    assert!(close, "{interp:?} c={c} t={t}: got {got:?}, want {want:?}");
                }
                if rotation {
                    let len: f32 = got.iter().map(|v| v * v).sum::<f32>().sqrt();
                    assert!((len - 1.0).abs() < 1e-5, "{interp:?} t={t}: |q| = {len}");
                }
                t += 0.0625;
            }
        }
    }
}

#[test]
fn channels_clamp_to_their_own_first_and_last_keyframes() {
    let k = keys(Interpolation::Linear, 3, false);
    let mut before = [0.0; 3];
    let mut after = [0.0; 3];
    sample(&k, -10.0, false, &mut before);
    sample(&k, 99.0, false, &mut after);
    assert_eq!(before, k.values[0..3]);
    assert_eq!(after, k.values[9..12]);
    let mut nan = [0.0; 3];
    sample(&k, f32::NAN, false, &mut nan);
    assert_eq!(nan, k.values[0..3], "a NaN time holds the first keyframe, not NaN");
}

#[test]
fn step_holds_each_keyframe_until_the_next_one() {
    let k = keys(Interpolation::Step, 1, false);
    let mut v = [0.0];
    sample(&k, 1.2499, false, &mut v);
    assert_eq!(v[0], k.values[0]);
    sample(&k, 1.25, false, &mut v);
    assert_eq!(v[0], k.values[1]);
}

/// A folder of its own for the files of one test.
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("piazza-animation-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A scene holding the glTF `model` under an object `m` with `animation` (JSON, or none).
fn scene_of(model: &Path, animation: Option<Value>) -> Result<(Scene, Assets), String> {
    let mut object = json!({ "name": "m", "gltf": model.to_string_lossy() });
    if let Some(a) = animation {
        object["animation"] = a;
    }
    let text = json!({ "objects": [object] }).to_string();
    let mut assets = Assets::new();
    let file = model.with_extension("scene.json");
    let scene = Scene::from_str(&file, &text, &mut assets, &ScriptRegistry::builtin()).map_err(|e| e.to_string())?;
    Ok((scene, assets))
}

/// One node `n` with a mesh of two morph targets, animated on every path by one clip per
/// interpolation: translation LINEAR, rotation LINEAR, scale STEP, weights CUBICSPLINE.
fn every_path_model(b: &mut Builder) -> Value {
    let pos = b.positions(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    let d0 = b.positions(&[[0.0, 0.0, 1.0], [0.0, 0.0, 1.0], [0.0, 0.0, 1.0]]);
    let d1 = b.positions(&[[1.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]);
    let times = b.accessor(&f32s(&[0.0, 1.0, 2.0]), FLOAT, 3, "SCALAR", false);
    let tr = b.accessor(&f32s(&[0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 2.0, 4.0, 0.0]), FLOAT, 3, "VEC3", false);
    let half = std::f32::consts::FRAC_1_SQRT_2;
    let rot =
        b.accessor(&f32s(&[0.0, 0.0, 0.0, 1.0, 0.0, half, 0.0, half, 0.0, 1.0, 0.0, 0.0]), FLOAT, 3, "VEC4", false);
    let sc = b.accessor(&f32s(&[1.0, 1.0, 1.0, 2.0, 2.0, 2.0, 3.0, 3.0, 3.0]), FLOAT, 3, "VEC3", false);
    // Cubic weights: per keyframe (in-tangent, value, out-tangent) x 2 targets.
    let w: Vec<f32> = [[0.0, 0.0, 0.0, 0.0, 1.0, 1.0], [1.0, 0.0, 1.0, 0.5, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0, 0.0, 0.0]]
        .iter()
        .flatten()
        .copied()
        .collect();
    let wts = b.accessor(&f32s(&w), FLOAT, 18, "SCALAR", false);
    let sampler = |i: usize, o: usize, interp: &str| json!({ "input": i, "output": o, "interpolation": interp });
    b.gltf(json!({
        "scenes": [{ "nodes": [0] }],
        "nodes": [{ "name": "n", "mesh": 0 }],
        "meshes": [{ "primitives": [{ "attributes": { "POSITION": pos },
            "targets": [{ "POSITION": d0 }, { "POSITION": d1 }] }], "weights": [0.25, 0.0] }],
        "animations": [
            { "name": "move", "samplers": [sampler(times, tr, "LINEAR")], "channels": [{ "sampler": 0, "target": { "node": 0, "path": "translation" } }] },
            { "name": "turn", "samplers": [sampler(times, rot, "LINEAR")], "channels": [{ "sampler": 0, "target": { "node": 0, "path": "rotation" } }] },
            { "name": "grow", "samplers": [sampler(times, sc, "STEP")], "channels": [{ "sampler": 0, "target": { "node": 0, "path": "scale" } }] },
            { "name": "morph", "samplers": [sampler(times, wts, "CUBICSPLINE")], "channels": [{ "sampler": 0, "target": { "node": 0, "path": "weights" } }] },
        ],
    }))
}

fn write(dir: &Path, name: &str, v: &Value) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, serde_json::to_vec(v).unwrap()).unwrap();
    path
}

#[test]
fn every_path_plays_and_several_clips_play_at_once() {
    let dir = temp_dir("paths");
    let mut b = Builder::default();
    let file = write(&dir, "paths.gltf", &every_path_model(&mut b));
    let (mut scene, _assets) = scene_of(&file, None).unwrap();
    let n = scene.find("m/n").unwrap();
    // At rest (t = 0): the mesh's default weights, the first keyframes.
    assert_eq!(scene.animators()[0].deformed[0].weights, [0.0, 0.0], "t=0 is the first keyframe's value");
    scene.advance_to(0.5);
    let local = *scene.hierarchy().local(n);
    assert!((local.position - Vec3::new(1.0, 0.0, 0.0)).length() < 1e-5, "{}", local.position);
    let want = Quat::IDENTITY.slerp(Quat::from_rotation_y(std::f32::consts::FRAC_PI_2), 0.5);
    assert!(local.rotation.abs_diff_eq(want, 1e-5), "{:?}", local.rotation);
    assert_eq!(local.scale, Vec3::ONE, "STEP holds the first scale until t=1");
    // Cubic weights at s=0.5 of the first interval (gap 1; h00 = h01 = 0.5, h10 = 0.125,
    // h11 = -0.125): target 0 p0=0 m0=1 p1=1 m1=1 gives 0.5; target 1 p0=0 m0=1 p1=0.5 m1=0
    // gives 0.375.
    let w = &scene.animators()[0].deformed[0].weights;
    assert!((w[0] - 0.5).abs() < 1e-5 && (w[1] - 0.375).abs() < 1e-5, "{w:?}");
    scene.advance_to(5.0);
    let local = *scene.hierarchy().local(n);
    assert!((local.position - Vec3::new(2.0, 4.0, 0.0)).length() < 1e-5, "clamped at the last keyframe");
    assert_eq!(local.scale, Vec3::splat(3.0));
}

#[test]
fn one_clip_by_name_or_index_leaves_the_others_at_rest_and_loops_when_asked() {
    let dir = temp_dir("one");
    let mut b = Builder::default();
    let file = write(&dir, "one.gltf", &every_path_model(&mut b));
    let (mut scene, _a) = scene_of(&file, Some(json!({ "clip": "grow", "loop": true, "speed": 2.0 }))).unwrap();
    let n = scene.find("m/n").unwrap();
    scene.advance_to(0.75); // animation time 1.5
    let local = *scene.hierarchy().local(n);
    assert_eq!(local.position, Vec3::ZERO, "move does not play");
    assert_eq!(local.scale, Vec3::splat(2.0));
    scene.advance_to(1.25); // 2.5, looped to 0.5 of the 2 s clip
    assert_eq!(scene.hierarchy().local(n).scale, Vec3::ONE);
    let (mut scene, _a) = scene_of(&file, Some(json!({ "clip": 0 }))).unwrap();
    scene.advance_to(1.0);
    let local = *scene.hierarchy().local(n);
    assert!((local.position - Vec3::new(2.0, 0.0, 0.0)).length() < 1e-5);
    assert_eq!(local.rotation, Quat::IDENTITY);
    scene.choose_clips("none").unwrap();
    assert_eq!(scene.hierarchy().local(n).position, Vec3::ZERO);
    let e = scene.choose_clips("jump").unwrap_err();
    assert!(e.contains("no clip \"jump\"") && e.contains("3 \"morph\""), "{e}");
    let Err(e) = scene_of(&file, Some(json!({ "clip": "jump" }))) else { panic!("an unknown clip loaded") };
    assert!(e.contains("objects[0].animation.clip") && e.contains("no clip \"jump\""), "{e}");
}

#[test]
fn the_viewers_controls_pause_change_speed_scrub_and_cycle_clips() {
    use piazza::scene::animation::controls::{apply, AnimationCommand as C};
    use piazza::scene::animation::ClipChoice;
    let dir = temp_dir("controls");
    let mut b = Builder::default();
    let file = write(&dir, "controls.gltf", &every_path_model(&mut b));
    let (mut scene, _a) = scene_of(&file, Some(json!({ "clip": "move" }))).unwrap();
    let n = scene.find("m/n").unwrap();
    let x = |s: &Scene| s.hierarchy().local(n).position.x;
    scene.advance_to(0.5); // move: x = 2t on the first second
    assert!((x(&scene) - 1.0).abs() < 1e-5);
    assert_eq!(apply(&mut scene, C::TogglePlay).as_deref(), Some("animation paused"));
    scene.advance_to(0.75);
    assert!((x(&scene) - 1.0).abs() < 1e-5, "paused: the pose holds while scene time goes on");
    apply(&mut scene, C::Scrub(1)); // 0.6 s of animation
    assert!((x(&scene) - 1.2).abs() < 1e-5, "{}", x(&scene));
    apply(&mut scene, C::Scrub(-10)); // never before 0
    assert!(x(&scene).abs() < 1e-5, "{}", x(&scene));
    apply(&mut scene, C::Scrub(3)); // 0.3 s
    assert_eq!(apply(&mut scene, C::TogglePlay).as_deref(), Some("animation playing"));
    assert_eq!(apply(&mut scene, C::Slower).as_deref(), Some("animation speed 0.5x"));
    scene.advance_to(1.15); // 0.4 s of scene time at half speed: 0.5 s of animation
    assert!((x(&scene) - 1.0).abs() < 1e-4, "playing on from where it was, at half speed: {}", x(&scene));
    for _ in 0..10 {
        apply(&mut scene, C::Faster);
    }
    assert_eq!(scene.animators()[0].playback.speed, 16.0, "speed stops at 16x");
    // Clips: move (0) -> 1 -> 2 -> 3 -> none -> all -> 0.
    let mut seen = vec![scene.animators()[0].playback.clips];
    for _ in 0..6 {
        apply(&mut scene, C::NextClip);
        seen.push(scene.animators()[0].playback.clips);
    }
    use ClipChoice::*;
    assert_eq!(seen, [One(0), One(1), One(2), One(3), None, All, One(0)]);
    // A scene without animation says so rather than doing nothing silently.
    let plain = dir.join("plain.scene.json");
    std::fs::write(&plain, r#"{ "objects": [{ "name": "c", "mesh": "builtin:cube" }] }"#).unwrap();
    let mut assets = Assets::new();
    let mut still = Scene::load_with(&plain, &mut assets, &ScriptRegistry::builtin()).unwrap();
    assert_eq!(apply(&mut still, C::TogglePlay), Option::None);
}

/// Reads float accessor `i` of a Khronos sample file (tightly packed, as these are).
fn floats(root: &Value, bin: &[u8], i: usize) -> Vec<f32> {
    let a = &root["accessors"][i];
    let v = &root["bufferViews"][a["bufferView"].as_u64().unwrap() as usize];
    assert!(v.get("byteStride").is_none() && a.get("sparse").is_none());
    assert_eq!(a["componentType"], 5126);
    let n = match a["type"].as_str().unwrap() {
        "SCALAR" => 1,
        "VEC3" => 3,
        "VEC4" => 4,
        t => panic!("{t}"),
    };
    let start = (v["byteOffset"].as_u64().unwrap_or(0) + a["byteOffset"].as_u64().unwrap_or(0)) as usize;
    let count = a["count"].as_u64().unwrap() as usize * n;
    bin[start..start + count * 4].chunks_exact(4).map(|c| f32::from_le_bytes(c.try_into().unwrap())).collect()
}

/// Each clip of a Khronos model played alone, at every keyframe time and half-way between: the
/// node's animated property is the spec's value, evaluated here from the raw file.
fn check_model_against_its_file(model: &str, bin_name: &str) {
    let path = data_file(format!("gltf-ext/models/{model}/glTF/{model}.gltf"));
    let root: Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    let bin = std::fs::read(path.with_file_name(bin_name)).unwrap();
    let (mut probe, _a) = scene_of(&path, None).unwrap();
    let mut checked = 0;
    for (ci, clip) in root["animations"].as_array().unwrap().iter().enumerate() {
        for ch in clip["channels"].as_array().unwrap() {
            let s = &clip["samplers"][ch["sampler"].as_u64().unwrap() as usize];
            let times = floats(&root, &bin, s["input"].as_u64().unwrap() as usize);
            let values = floats(&root, &bin, s["output"].as_u64().unwrap() as usize);
            let interp = match s["interpolation"].as_str().unwrap_or("LINEAR") {
                "STEP" => Interpolation::Step,
                "CUBICSPLINE" => Interpolation::CubicSpline,
                _ => Interpolation::Linear,
            };
            let node = ch["target"]["node"].as_u64().unwrap() as usize;
            let path_name = ch["target"]["path"].as_str().unwrap();
            let c = if path_name == "rotation" { 4 } else { 3 };
            let probe_times: Vec<f32> = times
                .windows(2)
                .flat_map(|w| [w[0], (w[0] + w[1]) * 0.5])
                .chain([times[times.len() - 1] + 1.0])
                .collect();
            let scene_node = probe.animators()[0].nodes[node].unwrap();
            for t in probe_times {
                probe.choose_clips(&ci.to_string()).unwrap();
                probe.seek_animation(t as f64);
                let local = *probe.hierarchy().local(scene_node);
                let got: Vec<f32> = match path_name {
                    "translation" => local.position.to_array().to_vec(),
                    "scale" => local.scale.to_array().to_vec(),
                    _ => local.rotation.to_array().to_vec(),
                };
                // The spec's value, evaluated here: at a keyframe its value, between two
                // LINEAR ones the lerp (slerp), STEP the earlier one, CUBICSPLINE the Hermite.
                let mut want = vec![0.0; c];
                let k = times.iter().rposition(|&x| x <= t).unwrap_or(0);
                let cubic = interp == Interpolation::CubicSpline;
                let val = |k: usize, c: usize| -> Vec<f32> {
                    let base = if cubic { (3 * k + 1) * c } else { k * c };
                    values[base..base + c].to_vec()
                };
                if k + 1 >= times.len() || t == times[k] || interp == Interpolation::Step {
                    want.copy_from_slice(&val(k, c));
                } else {
                    let s = (t - times[k]) / (times[k + 1] - times[k]);
                    if cubic {
                        let td = times[k + 1] - times[k];
                        let m0 = &values[(3 * k + 2) * c..(3 * k + 3) * c];
                        let m1 = &values[(3 * (k + 1)) * c..(3 * (k + 1) + 1) * c];
                        for i in 0..c {
                            want[i] = (2.0 * s.powi(3) - 3.0 * s.powi(2) + 1.0) * val(k, c)[i]
                                + (s.powi(3) - 2.0 * s.powi(2) + s) * td * m0[i]
                                + (-2.0 * s.powi(3) + 3.0 * s.powi(2)) * val(k + 1, c)[i]
                                + (s.powi(3) - s.powi(2)) * td * m1[i];
                        }
                    } else if c == 4 {
                        let q = Quat::from_slice(&val(k, c)).slerp(Quat::from_slice(&val(k + 1, c)), s);
                        want.copy_from_slice(&q.to_array());
                    } else {
                        for i in 0..c {
                            want[i] = val(k, c)[i] + (val(k + 1, c)[i] - val(k, c)[i]) * s;
                        }
                    }
                }
                if c == 4 {
                    let q = Quat::from_slice(&want).normalize();
                    want.copy_from_slice(&q.to_array());
                    let dot: f32 = got.iter().zip(&want).map(|(a, b)| a * b).sum();
                    assert!(dot.abs() > 1.0 - 1e-5, "{model} clip {ci} t={t}: {got:?} vs {want:?}");
                } else {
                    for i in 0..c {
                        assert!(
                            (got[i] - want[i]).abs() < 1e-4,
                            "{model} clip {ci} {path_name} t={t}: {got:?} vs {want:?}"
                        );
                    }
                }
                checked += 1;
            }
        }
    }
    assert!(checked >= 8, "{model}: only {checked} poses checked");
}

#[test]
fn interpolation_test_matches_its_file_for_every_clip() {
    check_model_against_its_file("InterpolationTest", "interpolation.bin");
}

#[test]
fn box_animated_matches_its_file_and_plays_both_channels_of_different_lengths() {
    check_model_against_its_file("BoxAnimated", "BoxAnimated0.bin");
    let path = data_file("gltf-ext/models/BoxAnimated/glTF/BoxAnimated.gltf");
    let (scene, _a) = scene_of(&path, None).unwrap();
    let clip = &scene.animators()[0].clips()[0];
    assert_eq!(clip.channels.len(), 2);
    let ends: Vec<f32> = clip.channels.iter().map(|c| c.keyframes.range().1).collect();
    assert!(ends[0] != ends[1], "{ends:?}");
    assert_eq!(clip.duration(), ends[0].max(ends[1]));
}

/// A model with one skinned, animated triangle, for the refusals to break one piece at a time.
fn skinned(b: &mut Builder, times: &[f32], outputs: usize, joint: u16, weights: [f32; 4]) -> Value {
    let pos = b.positions(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    let joints = b.accessor(&u16s(&[0, 0, 0, 0, joint, 0, 0, 0, 0, 0, 0, 0]), UNSIGNED_SHORT, 3, "VEC4", false);
    let mut w = vec![1.0, 0.0, 0.0, 0.0];
    w.extend(weights);
    w.extend([1.0, 0.0, 0.0, 0.0]);
    let wts = b.accessor(&f32s(&w), FLOAT, 3, "VEC4", false);
    let input = b.accessor(&f32s(times), FLOAT, times.len(), "SCALAR", false);
    let out: Vec<f32> = (0..outputs * 3).map(|i| i as f32).collect();
    let output = b.accessor(&f32s(&out), FLOAT, outputs, "VEC3", false);
    b.gltf(json!({
        "scenes": [{ "nodes": [0, 1] }],
        "nodes": [{ "mesh": 0, "skin": 0 }, { "name": "bone" }],
        "skins": [{ "joints": [1] }],
        "meshes": [{ "primitives": [{ "attributes": { "POSITION": pos, "JOINTS_0": joints, "WEIGHTS_0": wts } }] }],
        "animations": [{ "samplers": [{ "input": input, "output": output }],
            "channels": [{ "sampler": 0, "target": { "node": 1, "path": "translation" } }] }],
    }))
}

fn refusal(v: &Value) -> piazza::assets::gltf::GltfError {
    parse_gltf(&serde_json::to_vec(v).unwrap(), Path::new("bad.gltf")).unwrap_err()
}

#[test]
fn a_well_formed_skinned_animation_loads() {
    let mut b = Builder::default();
    let m = parse_gltf(
        &serde_json::to_vec(&skinned(&mut b, &[0.0, 1.0], 2, 0, [0.0, 2.0, 0.0, 0.0])).unwrap(),
        Path::new("ok.gltf"),
    )
    .unwrap();
    assert_eq!(m.animations.len(), 1);
    assert_eq!(m.skins[0].joints, [1]);
    let inf = m.meshes[0].deform.as_ref().unwrap().influences.as_ref().unwrap();
    assert_eq!(inf[1].weights[1], 1.0, "weights are normalised to sum 1");
}

#[test]
fn malformed_animation_data_is_refused_naming_its_json_path() {
    let cases: [(Value, &str, &str); 5] = [
        (
            skinned(&mut Builder::default(), &[0.0, 1.0, 1.0], 3, 0, [1.0, 0.0, 0.0, 0.0]),
            "animations[0].samplers[0].input",
            "strictly increasing",
        ),
        (
            skinned(&mut Builder::default(), &[0.0, 1.0], 3, 0, [1.0, 0.0, 0.0, 0.0]),
            "animations[0].samplers[0].output",
            "need 6",
        ),
        (
            skinned(&mut Builder::default(), &[0.0, 1.0], 2, 1, [1.0, 0.0, 0.0, 0.0]),
            "meshes[0].primitives",
            "joint index 1 is past skins[0]'s 1 joints",
        ),
        (
            skinned(&mut Builder::default(), &[0.0, 1.0], 2, 0, [0.0; 4]),
            "meshes[0].primitives[0].attributes.WEIGHTS_0",
            "vertex 1's joint weights sum to zero",
        ),
        (
            skinned(&mut Builder::default(), &[0.0, f32::NAN], 2, 0, [1.0, 0.0, 0.0, 0.0]),
            "animations[0].samplers[0].input",
            "not a finite number",
        ),
    ];
    for (model, path, message) in cases {
        let e = refusal(&model);
        assert_eq!(e.json_path.split(" (").next().unwrap(), path, "{e}");
        assert!(e.message.contains(message), "{e}");
    }
    // The cubic form needs three values per keyframe.
    let mut m = skinned(&mut Builder::default(), &[0.0, 1.0], 2, 0, [1.0, 0.0, 0.0, 0.0]);
    m["animations"][0]["samplers"][0]["interpolation"] = json!("CUBICSPLINE");
    let e = refusal(&m);
    assert!(e.message.contains("CubicSpline interpolation need 18"), "{e}");
    // A weights channel on a node whose mesh has no morph targets.
    let mut m = skinned(&mut Builder::default(), &[0.0, 1.0], 2, 0, [1.0, 0.0, 0.0, 0.0]);
    m["animations"][0]["channels"][0]["target"] = json!({ "node": 0, "path": "weights" });
    assert_eq!(refusal(&m).json_path, "animations[0].channels[0].target");
}

#[test]
fn channels_without_a_node_are_dropped_with_a_warning_and_the_rest_play() {
    let mut m = skinned(&mut Builder::default(), &[0.0, 1.0], 2, 0, [1.0, 0.0, 0.0, 0.0]);
    let channels = m["animations"][0]["channels"].as_array_mut().unwrap();
    channels.insert(0, json!({ "sampler": 0, "target": { "path": "pointer", "extensions": { "KHR_animation_pointer": { "pointer": "/nodes/1/translation" } } } }));
    let model = parse_gltf(&serde_json::to_vec(&m).unwrap(), Path::new("ptr.gltf")).unwrap();
    assert_eq!(model.animations[0].channels.len(), 1);
    assert!(model.warnings.iter().any(|w| w.contains("animations[0].channels[0]")), "{:?}", model.warnings);
}

#[test]
fn check_lists_clips_durations_skins_joints_and_morph_targets() {
    let r = piazza::scene::check_scene(&data_file("gltf-ext/models/MorphStressTest/glTF/MorphStressTest.gltf"));
    assert!(r.is_ok(), "{:?}", r.errors);
    assert!(r.summary.contains("3 clips") && r.summary.contains("clip 1 \"TheWave\": 1.967 s"), "{}", r.summary);
    assert!(r.summary.contains("8 morph targets"), "{}", r.summary);
    let r = piazza::scene::check_scene(&data_file("gltf-ext/models/RiggedSimple/glTF/RiggedSimple.gltf"));
    assert!(
        r.summary.contains("skin 0 \"Armature\": 2 joints") && r.summary.contains("skinned by skin 0"),
        "{}",
        r.summary
    );
}
