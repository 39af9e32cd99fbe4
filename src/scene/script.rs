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
