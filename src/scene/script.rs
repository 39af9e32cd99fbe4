//! Scene scripts: Rust code a scene names by `"script"`, with `start` once and `update(dt)` each
//! fixed step (the seed's start/update scene subclasses). Registered by name in a registry.

use super::scene::Scene;
use glam::Vec3;
use std::collections::BTreeMap;

/// A scene's own code. It may move objects through `scene.hierarchy_mut()`.
pub trait SceneScript {
    fn start(&mut self, _scene: &mut Scene) {}
    /// One fixed step of `dt` seconds (always [`STEP`](super::clock::STEP)).
    fn update(&mut self, scene: &mut Scene, dt: f32);
}

pub type ScriptFactory = fn() -> Box<dyn SceneScript>;

/// Scripts by name.
#[derive(Clone, Default)]
pub struct ScriptRegistry {
    factories: BTreeMap<String, ScriptFactory>,
}

impl ScriptRegistry {
    /// An empty registry.
    pub fn new() -> ScriptRegistry {
        ScriptRegistry::default()
    }

    /// The scripts piazza ships.
    pub fn builtin() -> ScriptRegistry {
        let mut r = ScriptRegistry::new();
        r.register("turntable", || Box::new(Turntable { degrees_per_second: 10.0 }));
        r.register("piazza", || Box::new(PiazzaClock { nodes: None }));
        r
    }

    pub fn register(&mut self, name: &str, factory: ScriptFactory) {
        self.factories.insert(name.to_string(), factory);
    }

    pub fn create(&self, name: &str) -> Option<Box<dyn SceneScript>> {
        self.factories.get(name).map(|f| f())
    }

    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.factories.keys().map(String::as_str)
    }
}

/// `turntable`: the active camera circles the world's Y axis, looking at the origin.
pub struct Turntable {
    pub degrees_per_second: f32,
}

impl SceneScript for Turntable {
    fn update(&mut self, scene: &mut Scene, dt: f32) {
        let Some(camera) = scene.active_camera_node() else { return };
        let h = scene.hierarchy_mut();
        let turn = glam::Quat::from_rotation_y((self.degrees_per_second * dt).to_radians());
        let p = h.position(camera);
        h.set_position(camera, turn * p);
        h.look_at(camera, Vec3::ZERO, Vec3::Y);
    }
}

/// `piazza`: the demo's clockwork. The flag's strips swing in a travelling wave, the train
/// crosses the horizon and comes round again, the sun sinks and rises a few degrees, and the
/// camera drifts on a slow arc around the statue. Everything is a function of the scene time,
/// so any `--time` renders the same frame however it is reached.
pub struct PiazzaClock {
    nodes: Option<PiazzaNodes>,
}

struct PiazzaNodes {
    flag: Vec<super::hierarchy::NodeId>,
    train: Option<(super::hierarchy::NodeId, Vec3)>,
    sun: Option<(super::hierarchy::NodeId, glam::Quat)>,
    camera: Option<(super::hierarchy::NodeId, Vec3)>,
    focus: Vec3,
}

/// Names the demo's script looks for (any of them may be missing).
pub mod piazza_names {
    pub const FLAG_PREFIX: &str = "flag_";
    pub const TRAIN: &str = "train";
    pub const SUN: &str = "sun";
    pub const CAMERA: &str = "camera";
    pub const FOCUS: &str = "focus";
}

impl PiazzaClock {
    /// Train speed along +X (m/s) and the length of its loop (m).
    const TRAIN_SPEED: f32 = 2.5;
    const TRAIN_LOOP: f32 = 150.0;
    /// Period of the sun's swing and of the camera's arc, seconds.
    const SUN_PERIOD: f32 = 120.0;
    const CAMERA_PERIOD: f32 = 90.0;
    /// Half-angle of the camera's arc, degrees.
    const CAMERA_ARC: f32 = 14.0;
}

impl SceneScript for PiazzaClock {
    fn start(&mut self, scene: &mut Scene) {
        use piazza_names::*;
        let mut flag = Vec::new();
        while let Some(n) = scene.find(&format!("{FLAG_PREFIX}{}", flag.len() + 1)) {
            flag.push(n);
        }
        let h = scene.hierarchy();
        let train = scene.find(TRAIN).map(|n| (n, h.local(n).position));
        let sun = scene.find(SUN).map(|n| (n, h.local(n).rotation));
        let camera = scene.active_camera_node().map(|n| (n, h.position(n)));
        let focus = scene.find(FOCUS).map(|n| h.position(n)).unwrap_or(Vec3::ZERO);
        self.nodes = Some(PiazzaNodes { flag, train, sun, camera, focus });
    }

    fn update(&mut self, scene: &mut Scene, _dt: f32) {
        let Some(nodes) = &self.nodes else { return };
        let t = scene.time() as f32;
        let h = scene.hierarchy_mut();
        for (i, &strip) in nodes.flag.iter().enumerate() {
            // Each strip turns relative to the one before: a wave running out from the pole,
            // growing towards the free end.
            let k = i as f32;
            let swing = (18.0 + 4.0 * k) * (3.1 * t - 0.9 * k).sin() + 6.0 * (1.7 * t - 0.5 * k).sin();
            h.set_local_rotation(strip, glam::Quat::from_rotation_y(swing.to_radians() * 0.5));
        }
        if let Some((train, rest)) = nodes.train {
            let x = (t * Self::TRAIN_SPEED).rem_euclid(Self::TRAIN_LOOP);
            h.set_local_position(train, rest + Vec3::X * x);
        }
        if let Some((sun, rest)) = nodes.sun {
            let tau = std::f32::consts::TAU;
            let dip = 3.0 * (1.0 - (tau * t / Self::SUN_PERIOD).cos());
            h.set_local_rotation(sun, rest * glam::Quat::from_rotation_x(dip.to_radians()));
        }
        if let Some((camera, rest)) = nodes.camera {
            let tau = std::f32::consts::TAU;
            let a = Self::CAMERA_ARC.to_radians() * (tau * t / Self::CAMERA_PERIOD).sin();
            let offset = rest - nodes.focus;
            let p = nodes.focus + glam::Quat::from_rotation_y(a) * offset;
            h.set_position(camera, p);
            h.look_at(camera, nodes.focus + Vec3::Y * 2.5, Vec3::Y);
        }
    }
}
