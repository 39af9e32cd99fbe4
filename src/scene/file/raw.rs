//! The scene file as serde reads it: every field optional where the format has a default,
//! unknown fields refused. `load.rs` checks what serde cannot and builds the [`Scene`].
//!
//! [`Scene`]: crate::scene::Scene

use super::raw_env::{RawEnvironment, RawPost, RawSettings, RawTonemap};
use super::raw_material::RawMaterialRef;
use super::values::{NonNegative, Num, Positive, Rgb, Rotation, Scale, V3};
use crate::scene::light::LightType;
use serde::de::{self, MapAccess, Visitor};
use serde::{Deserialize, Deserializer};
use std::fmt;

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields, expecting = "a scene (an object)")]
pub struct RawScene {
    pub name: Option<String>,
    pub environment: Option<RawEnvironment>,
    pub tonemap: Option<RawTonemap>,
    #[serde(default)]
    pub post: Vec<RawPost>,
    pub settings: Option<RawSettings>,
    #[serde(default)]
    pub materials: OrderedMap<RawMaterialRef>,
    pub script: Option<String>,
    #[serde(default)]
    pub objects: Vec<RawObject>,
}

#[derive(Deserialize, Default)]
#[serde(
    deny_unknown_fields,
    expecting = "an object (with name, position, mesh, gltf, animation, light, camera, children...)"
)]
pub struct RawObject {
    pub name: Option<String>,
    pub position: Option<V3>,
    pub rotation: Option<Rotation>,
    pub scale: Option<Scale>,
    pub look_at: Option<V3>,
    pub mesh: Option<String>,
    /// A glTF file whose default scene becomes this object's children.
    pub gltf: Option<String>,
    /// How the glTF's clips play (only with `gltf`).
    pub animation: Option<RawAnimation>,
    /// The glTF's KHR_materials_variants variant to draw (only with `gltf`).
    pub variant: Option<String>,
    pub material: Option<String>,
    pub cast_shadows: Option<bool>,
    pub light: Option<RawLight>,
    pub camera: Option<RawCamera>,
    #[serde(default)]
    pub behaviours: Vec<RawBehaviour>,
    #[serde(default)]
    pub children: Vec<RawObject>,
}

impl Drop for RawObject {
    /// Frees the children iteratively: a hierarchy thousands of levels deep would otherwise
    /// recurse once per level in the generated drop glue and overflow the stack.
    fn drop(&mut self) {
        let mut stack = std::mem::take(&mut self.children);
        while let Some(mut o) = stack.pop() {
            stack.append(&mut o.children);
        }
    }
}

/// `"animation": { "clip": "Walk", "speed": 1.5, "loop": true }` on a glTF object; `clip` is a
/// name, an index, `"all"` (the default) or `"none"`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields, expecting = "an animation (an object with clip, speed, loop)")]
pub struct RawAnimation {
    pub clip: Option<RawClip>,
    pub speed: Option<f32>,
    #[serde(rename = "loop")]
    pub looping: Option<bool>,
}

/// A clip by name or index.
#[derive(Deserialize)]
#[serde(untagged, expecting = "a clip name or index")]
pub enum RawClip {
    Index(usize),
    Name(String),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields, expecting = "a light (an object with a type)")]
pub struct RawLight {
    #[serde(rename = "type")]
    pub kind: LightType,
    pub color: Option<Rgb>,
    pub intensity: Option<NonNegative>,
    pub shadows: Option<bool>,
    pub shadow_bias: Option<NonNegative>,
    pub shadow_normal_bias: Option<NonNegative>,
    pub soft: Option<RawSoft>,
    pub range: Option<Positive>,
    pub inner_angle: Option<NonNegative>,
    pub outer_angle: Option<Positive>,
}

/// `"soft": { "size": 0.3 }`: contact-hardening shadows from a light this big.
#[derive(Deserialize)]
#[serde(deny_unknown_fields, expecting = "soft shadows (an object with a size)")]
pub struct RawSoft {
    pub size: Positive,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ProjectionName {
    Perspective,
    Orthographic,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields, expecting = "a camera (an object)")]
pub struct RawCamera {
    pub projection: Option<ProjectionName>,
    pub fov: Option<Positive>,
    pub height: Option<Positive>,
    pub near: Option<Positive>,
    pub far: Option<Positive>,
}

#[derive(Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields, expecting = "a behaviour (spin, orbit, bob, look_at_target)")]
pub enum RawBehaviour {
    Spin(RawSpin),
    Orbit(RawOrbit),
    Bob(RawBob),
    LookAtTarget(RawLookAtTarget),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields, expecting = "a spin (an object)")]
pub struct RawSpin {
    pub axis: Option<V3>,
    pub speed: Option<Num>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields, expecting = "an orbit (an object)")]
pub struct RawOrbit {
    pub center: Option<V3>,
    pub axis: Option<V3>,
    pub speed: Option<Num>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields, expecting = "a bob (an object)")]
pub struct RawBob {
    pub axis: Option<V3>,
    pub amplitude: Option<Num>,
    pub speed: Option<Num>,
    pub phase: Option<Num>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields, expecting = "a look_at_target (an object)")]
pub struct RawLookAtTarget {
    pub target: String,
    pub up: Option<V3>,
}

/// A JSON object read in file order, refusing duplicate keys (serde's maps keep the last).
pub struct OrderedMap<T>(pub Vec<(String, T)>);

impl<T> Default for OrderedMap<T> {
    fn default() -> Self {
        OrderedMap(Vec::new())
    }
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for OrderedMap<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<T>(std::marker::PhantomData<T>);
        impl<'de, T: Deserialize<'de>> Visitor<'de> for V<T> {
            type Value = OrderedMap<T>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("an object of named entries")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
                let mut out: Vec<(String, T)> = Vec::new();
                while let Some(key) = map.next_key::<String>()? {
                    if out.iter().any(|(k, _)| *k == key) {
                        return Err(de::Error::custom(format!("duplicate entry \"{key}\"")));
                    }
                    let value = map.next_value()?;
                    out.push((key, value));
                }
                Ok(OrderedMap(out))
            }
        }
        d.deserialize_map(V(std::marker::PhantomData))
    }
}
