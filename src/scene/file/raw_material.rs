//! Materials as written, inline in a scene or in their own JSON file, and their conversion to
//! [`MaterialDesc`] with paths resolved against the file that named them.

use super::values::{NonNegative, Rgb, Rgba, Unit, V2};
use crate::assets::material::{Cull, MaterialDesc, Shader};
use serde::de::{self, MapAccess, Visitor};
use serde::{Deserialize, Deserializer};
use std::fmt;
use std::path::Path;

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields, expecting = "a material (an object)")]
pub struct RawMaterial {
    pub shader: Option<Shader>,
    pub albedo: Option<Rgba>,
    pub albedo_map: Option<String>,
    pub normal_map: Option<String>,
    pub normal_scale: Option<NonNegative>,
    pub roughness: Option<Unit>,
    pub roughness_map: Option<String>,
    pub metallic: Option<Unit>,
    pub metallic_map: Option<String>,
    pub ao_map: Option<String>,
    pub emissive: Option<Rgb>,
    pub emissive_map: Option<String>,
    pub uv_scale: Option<V2>,
    pub uv_offset: Option<V2>,
    pub alpha_cutoff: Option<Unit>,
    pub cull: Option<Cull>,
    pub wireframe: Option<bool>,
}

impl RawMaterial {
    /// The material `name` with every unset field at its default; texture paths are relative
    /// to `dir` (the folder of `source`, the file this material was written in).
    pub fn to_desc(&self, name: &str, source: &Path, dir: &Path) -> MaterialDesc {
        let mut d = MaterialDesc::new(name, source);
        let path = |p: &Option<String>| p.as_ref().map(|p| crate::assets::paths::resolve(dir, p));
        d.shader = self.shader.unwrap_or_default();
        if let Some(a) = self.albedo {
            d.albedo = a.0;
        }
        d.albedo_map = path(&self.albedo_map);
        d.normal_map = path(&self.normal_map);
        d.normal_scale = self.normal_scale.map_or(d.normal_scale, |v| v.0);
        d.roughness = self.roughness.map_or(d.roughness, |v| v.0);
        d.roughness_map = path(&self.roughness_map);
        d.metallic = self.metallic.map_or(d.metallic, |v| v.0);
        d.metallic_map = path(&self.metallic_map);
        d.ao_map = path(&self.ao_map);
        d.emissive = self.emissive.map_or(d.emissive, |v| v.0);
        d.emissive_map = path(&self.emissive_map);
        if d.emissive_map.is_some() && self.emissive.is_none() {
            d.emissive = glam::Vec3::ONE; // a map alone means "as the map says"
        }
        d.uv_scale = self.uv_scale.map_or(d.uv_scale, |v| v.0);
        d.uv_offset = self.uv_offset.map_or(d.uv_offset, |v| v.0);
        d.alpha_cutoff = self.alpha_cutoff.map(|v| v.0);
        d.cull = self.cull.unwrap_or_default();
        d.wireframe = self.wireframe.unwrap_or(false);
        d
    }
}

/// A `materials` entry: a path to a material file, or the material itself.
pub enum RawMaterialRef {
    File(String),
    Inline(Box<RawMaterial>),
}

impl<'de> Deserialize<'de> for RawMaterialRef {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = RawMaterialRef;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a material file path or a material object")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<RawMaterialRef, E> {
                Ok(RawMaterialRef::File(v.to_string()))
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<RawMaterialRef, A::Error> {
                let m = RawMaterial::deserialize(de::value::MapAccessDeserializer::new(map))?;
                Ok(RawMaterialRef::Inline(Box::new(m)))
            }
        }
        d.deserialize_any(V)
    }
}
