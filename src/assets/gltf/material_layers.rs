//! The PBR extensions of a glTF material, read from its raw `extensions` JSON (the `gltf` crate
//! parses only a few of them): every factor with the spec's default and range, every texture
//! with its UV set and KHR_texture_transform. A malformed value is a warning naming the file
//! and JSON path, and the spec's default is used; nothing here fails the load.

use super::error::At;
use super::materials::{TextureRef, UvTransform};
use crate::assets::material_layers::{
    Anisotropy, Clearcoat, Iridescence, LayerFactors, LayerMap, MaterialLayers, Sheen, Specular, Volume,
};
use glam::{Vec2, Vec3};
use serde_json::{Map, Value};

/// The extensions this module reads (the loader's `SUPPORTED_EXTENSIONS` lists them too).
pub const LAYER_EXTENSIONS: &[&str] = &[
    "KHR_materials_clearcoat",
    "KHR_materials_sheen",
    "KHR_materials_specular",
    "KHR_materials_ior",
    "KHR_materials_transmission",
    "KHR_materials_volume",
    "KHR_materials_iridescence",
    "KHR_materials_anisotropy",
    "KHR_materials_dispersion",
];

/// Reads one material's extension objects; `here` is its JSON path (`materials[i]`),
/// `textures` the file's texture count (an index past it is dropped with a warning).
pub struct LayerReader<'a> {
    at: At<'a>,
    here: String,
    textures: usize,
    warnings: &'a mut Vec<String>,
}

impl<'a> LayerReader<'a> {
    pub fn new(at: At<'a>, here: String, textures: usize, warnings: &'a mut Vec<String>) -> LayerReader<'a> {
        LayerReader { at, here, textures, warnings }
    }

    fn warn(&mut self, path: &str, what: String) {
        self.warnings.push(format!("{}: {}.{path}: {what}", self.at.0.display(), self.here));
    }

    /// A number in `[min, max]` at `ext.key`, else `default` (with a warning if present but bad).
    fn number(&mut self, ext: &str, obj: &Map<String, Value>, key: &str, default: f32, min: f32, max: f32) -> f32 {
        let Some(v) = obj.get(key) else { return default };
        match v.as_f64() {
            Some(x) if x.is_finite() && (min as f64..=max as f64).contains(&x) => x as f32,
            Some(x) if x.is_finite() => {
                self.warn(&format!("extensions.{ext}.{key}"), format!("{x} is outside [{min}, {max}]; clamped"));
                (x as f32).clamp(min, max)
            }
            _ => {
                self.warn(&format!("extensions.{ext}.{key}"), format!("{v} is not a number; using {default}"));
                default
            }
        }
    }

    /// An RGB factor at `ext.key` with components in `[0, max]`.
    fn color(&mut self, ext: &str, obj: &Map<String, Value>, key: &str, default: Vec3, max: f32) -> Vec3 {
        let Some(v) = obj.get(key) else { return default };
        let parsed = v.as_array().filter(|a| a.len() == 3).and_then(|a| {
            let c: Option<Vec<f32>> =
                a.iter().map(|c| c.as_f64().filter(|x| x.is_finite()).map(|x| x as f32)).collect();
            c.map(|c| Vec3::new(c[0], c[1], c[2]))
        });
        match parsed {
            Some(c) => c.clamp(Vec3::ZERO, Vec3::splat(max)),
            None => {
                self.warn(&format!("extensions.{ext}.{key}"), format!("{v} is not 3 numbers; using {default}"));
                default
            }
        }
    }

    /// A texture info at `ext.key`: index, texCoord, and its own KHR_texture_transform.
    fn texture(&mut self, ext: &str, obj: &Map<String, Value>, key: &str) -> Option<(TextureRef, f32)> {
        let v = obj.get(key)?;
        let path = format!("extensions.{ext}.{key}");
        let Some(info) = v.as_object() else {
            self.warn(&path, "is not an object; ignored".into());
            return None;
        };
        let index = info.get("index").and_then(Value::as_u64).map(|i| i as usize);
        let Some(texture) = index.filter(|&i| i < self.textures) else {
            let found = info.get("index").map_or_else(|| "none".to_string(), |i| i.to_string());
            self.warn(
                &format!("{path}.index"),
                format!("{found} names no texture (the file has {}); ignored", self.textures),
            );
            return None;
        };
        let mut tex_coord = info.get("texCoord").and_then(Value::as_u64).unwrap_or(0) as u32;
        let transform = info.get("extensions").and_then(|e| e.get("KHR_texture_transform")).and_then(Value::as_object);
        let transform = transform.map(|t| {
            let pair = |k: &str, d: Vec2| {
                t.get(k)
                    .and_then(Value::as_array)
                    .filter(|a| a.len() == 2)
                    .and_then(|a| Some(Vec2::new(a[0].as_f64()? as f32, a[1].as_f64()? as f32)))
                    .unwrap_or(d)
            };
            if let Some(tc) = t.get("texCoord").and_then(Value::as_u64) {
                tex_coord = tc as u32;
            }
            UvTransform {
                offset: pair("offset", Vec2::ZERO),
                rotation: t.get("rotation").and_then(Value::as_f64).unwrap_or(0.0) as f32,
                scale: pair("scale", Vec2::ONE),
            }
        });
        if tex_coord > 1 {
            self.warn(&format!("{path}.texCoord"), format!("{tex_coord} is not supported (0 and 1 are); using 0"));
            tex_coord = 0;
        }
        let scale = info.get("scale").and_then(Value::as_f64).unwrap_or(1.0) as f32;
        Some((TextureRef { texture, tex_coord, transform }, scale))
    }

    /// Every layer extension of `extensions` (the material's `extensions` object).
    pub fn read(mut self, extensions: Option<&Map<String, Value>>) -> MaterialLayers<TextureRef> {
        let mut layers = MaterialLayers::<TextureRef>::default();
        let Some(extensions) = extensions else { return layers };
        let mut f = LayerFactors::default();
        let get = |name: &str| extensions.get(name).and_then(Value::as_object);
        let put = |layers: &mut MaterialLayers<TextureRef>, which: LayerMap, r: Option<(TextureRef, f32)>| {
            layers.maps[which.index()] = r.map(|(r, _)| r);
            r.map_or(1.0, |(_, scale)| scale)
        };
        if let Some(e) = get("KHR_materials_clearcoat") {
            let x = "KHR_materials_clearcoat";
            let factor = self.number(x, e, "clearcoatFactor", 0.0, 0.0, 1.0);
            let roughness = self.number(x, e, "clearcoatRoughnessFactor", 0.0, 0.0, 1.0);
            let t = self.texture(x, e, "clearcoatTexture");
            put(&mut layers, LayerMap::Clearcoat, t);
            let t = self.texture(x, e, "clearcoatRoughnessTexture");
            put(&mut layers, LayerMap::ClearcoatRoughness, t);
            let t = self.texture(x, e, "clearcoatNormalTexture");
            let normal_scale = put(&mut layers, LayerMap::ClearcoatNormal, t);
            f.clearcoat = Some(Clearcoat { factor, roughness, normal_scale });
        }
        if let Some(e) = get("KHR_materials_sheen") {
            let x = "KHR_materials_sheen";
            let color = self.color(x, e, "sheenColorFactor", Vec3::ZERO, 1.0);
            let roughness = self.number(x, e, "sheenRoughnessFactor", 0.0, 0.0, 1.0);
            let t = self.texture(x, e, "sheenColorTexture");
            put(&mut layers, LayerMap::SheenColor, t);
            let t = self.texture(x, e, "sheenRoughnessTexture");
            put(&mut layers, LayerMap::SheenRoughness, t);
            f.sheen = Some(Sheen { color, roughness });
        }
        if let Some(e) = get("KHR_materials_specular") {
            let x = "KHR_materials_specular";
            let factor = self.number(x, e, "specularFactor", 1.0, 0.0, 1.0);
            let color = self.color(x, e, "specularColorFactor", Vec3::ONE, f32::MAX);
            let t = self.texture(x, e, "specularTexture");
            put(&mut layers, LayerMap::Specular, t);
            let t = self.texture(x, e, "specularColorTexture");
            put(&mut layers, LayerMap::SpecularColor, t);
            f.specular = Some(Specular { factor, color });
        }
        if let Some(e) = get("KHR_materials_ior") {
            // 0 is the spec's "perfect mirror" special case; else at least 1.
            let ior = self.number("KHR_materials_ior", e, "ior", 1.5, 0.0, f32::MAX);
            f.ior = Some(if ior > 0.0 && ior < 1.0 { 1.0 } else { ior });
        }
        if let Some(e) = get("KHR_materials_transmission") {
            let x = "KHR_materials_transmission";
            f.transmission = Some(self.number(x, e, "transmissionFactor", 0.0, 0.0, 1.0));
            let t = self.texture(x, e, "transmissionTexture");
            put(&mut layers, LayerMap::Transmission, t);
        }
        if let Some(e) = get("KHR_materials_volume") {
            let x = "KHR_materials_volume";
            let thickness = self.number(x, e, "thicknessFactor", 0.0, 0.0, f32::MAX);
            let attenuation_distance = self.number(x, e, "attenuationDistance", f32::INFINITY, 1e-30, f32::INFINITY);
            let attenuation_color = self.color(x, e, "attenuationColor", Vec3::ONE, 1.0);
            let t = self.texture(x, e, "thicknessTexture");
            put(&mut layers, LayerMap::Thickness, t);
            f.volume = Some(Volume { thickness, attenuation_distance, attenuation_color });
        }
        if let Some(e) = get("KHR_materials_iridescence") {
            let x = "KHR_materials_iridescence";
            let factor = self.number(x, e, "iridescenceFactor", 0.0, 0.0, 1.0);
            let ior = self.number(x, e, "iridescenceIor", 1.3, 1.0, f32::MAX);
            let thickness_min = self.number(x, e, "iridescenceThicknessMinimum", 100.0, 0.0, f32::MAX);
            let thickness_max = self.number(x, e, "iridescenceThicknessMaximum", 400.0, 0.0, f32::MAX);
            let t = self.texture(x, e, "iridescenceTexture");
            put(&mut layers, LayerMap::Iridescence, t);
            let t = self.texture(x, e, "iridescenceThicknessTexture");
            put(&mut layers, LayerMap::IridescenceThickness, t);
            f.iridescence = Some(Iridescence { factor, ior, thickness_min, thickness_max });
        }
        if let Some(e) = get("KHR_materials_anisotropy") {
            let x = "KHR_materials_anisotropy";
            let strength = self.number(x, e, "anisotropyStrength", 0.0, 0.0, 1.0);
            let rotation = self.number(x, e, "anisotropyRotation", 0.0, f32::MIN, f32::MAX);
            let t = self.texture(x, e, "anisotropyTexture");
            put(&mut layers, LayerMap::Anisotropy, t);
            f.anisotropy = Some(Anisotropy { strength, rotation });
        }
        if let Some(e) = get("KHR_materials_dispersion") {
            f.dispersion = Some(self.number("KHR_materials_dispersion", e, "dispersion", 0.0, 0.0, f32::MAX));
        }
        layers.factors = f;
        layers
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn read(json: &str, textures: usize) -> (MaterialLayers<TextureRef>, Vec<String>) {
        let v: Value = serde_json::from_str(json).unwrap();
        let mut warnings = Vec::new();
        let layers = LayerReader::new(At(Path::new("m.gltf")), "materials[0]".into(), textures, &mut warnings)
            .read(v.as_object());
        (layers, warnings)
    }

    #[test]
    fn every_field_and_texture_of_every_extension_is_read() {
        let tex = |i: u32| format!(r#"{{"index": {i}, "texCoord": 1}}"#);
        let json = format!(
            r#"{{
            "KHR_materials_clearcoat": {{"clearcoatFactor": 0.5, "clearcoatRoughnessFactor": 0.25,
                "clearcoatTexture": {}, "clearcoatRoughnessTexture": {}, "clearcoatNormalTexture": {{"index": 2, "scale": 0.7}}}},
            "KHR_materials_sheen": {{"sheenColorFactor": [0.1, 0.2, 0.3], "sheenRoughnessFactor": 0.4,
                "sheenColorTexture": {}, "sheenRoughnessTexture": {}}},
            "KHR_materials_specular": {{"specularFactor": 0.6, "specularColorFactor": [2.0, 1.0, 0.5],
                "specularTexture": {}, "specularColorTexture": {}}},
            "KHR_materials_ior": {{"ior": 1.8}},
            "KHR_materials_transmission": {{"transmissionFactor": 0.9, "transmissionTexture": {}}},
            "KHR_materials_volume": {{"thicknessFactor": 2.0, "attenuationDistance": 0.5,
                "attenuationColor": [0.9, 0.5, 0.1], "thicknessTexture": {}}},
            "KHR_materials_iridescence": {{"iridescenceFactor": 1.0, "iridescenceIor": 1.6,
                "iridescenceThicknessMinimum": 200, "iridescenceThicknessMaximum": 800,
                "iridescenceTexture": {}, "iridescenceThicknessTexture": {}}},
            "KHR_materials_anisotropy": {{"anisotropyStrength": 0.8, "anisotropyRotation": 1.2,
                "anisotropyTexture": {{"index": 11, "extensions": {{"KHR_texture_transform": {{"scale": [2, 3], "texCoord": 0}}}}}}}},
            "KHR_materials_dispersion": {{"dispersion": 0.3}}
        }}"#,
            tex(0),
            tex(1),
            tex(3),
            tex(4),
            tex(5),
            tex(6),
            tex(7),
            tex(8),
            tex(9),
            tex(10)
        );
        let (l, warnings) = read(&json, 12);
        assert!(warnings.is_empty(), "{warnings:?}");
        let f = l.factors;
        assert_eq!(f.clearcoat, Some(Clearcoat { factor: 0.5, roughness: 0.25, normal_scale: 0.7 }));
        assert_eq!(f.sheen, Some(Sheen { color: Vec3::new(0.1, 0.2, 0.3), roughness: 0.4 }));
        assert_eq!(f.specular, Some(Specular { factor: 0.6, color: Vec3::new(2.0, 1.0, 0.5) }));
        assert_eq!(f.ior, Some(1.8));
        assert_eq!(f.transmission, Some(0.9));
        assert_eq!(
            f.volume,
            Some(Volume { thickness: 2.0, attenuation_distance: 0.5, attenuation_color: Vec3::new(0.9, 0.5, 0.1) })
        );
        assert_eq!(
            f.iridescence,
            Some(Iridescence { factor: 1.0, ior: 1.6, thickness_min: 200.0, thickness_max: 800.0 })
        );
        assert_eq!(f.anisotropy, Some(Anisotropy { strength: 0.8, rotation: 1.2 }));
        assert_eq!(f.dispersion, Some(0.3));
        for (i, m) in LayerMap::ALL.iter().enumerate() {
            let r = l.map(*m).unwrap_or_else(|| panic!("{m:?} was not read"));
            assert_eq!(r.texture, i, "{m:?}");
            let expect_uv1 = !matches!(m, LayerMap::ClearcoatNormal | LayerMap::Anisotropy);
            assert_eq!(r.tex_coord == 1, expect_uv1, "{m:?}");
        }
        let t = l.map(LayerMap::Anisotropy).and_then(|r| r.transform).expect("the anisotropy map's transform");
        assert_eq!(t.scale, Vec2::new(2.0, 3.0));
    }

    #[test]
    fn absent_fields_take_the_specs_defaults() {
        let (l, warnings) = read(
            r#"{"KHR_materials_clearcoat": {}, "KHR_materials_sheen": {}, "KHR_materials_specular": {},
                "KHR_materials_ior": {}, "KHR_materials_volume": {}, "KHR_materials_iridescence": {},
                "KHR_materials_anisotropy": {}, "KHR_materials_transmission": {}}"#,
            0,
        );
        assert!(warnings.is_empty(), "{warnings:?}");
        let f = l.factors;
        assert_eq!(f.clearcoat, Some(Clearcoat { factor: 0.0, roughness: 0.0, normal_scale: 1.0 }));
        assert_eq!(f.sheen, Some(Sheen { color: Vec3::ZERO, roughness: 0.0 }));
        assert_eq!(f.specular, Some(Specular { factor: 1.0, color: Vec3::ONE }));
        assert_eq!(f.ior, Some(1.5));
        assert_eq!(f.transmission, Some(0.0));
        let v = f.volume.unwrap();
        assert_eq!((v.thickness, v.attenuation_distance, v.attenuation_color), (0.0, f32::INFINITY, Vec3::ONE));
        assert_eq!(
            f.iridescence,
            Some(Iridescence { factor: 0.0, ior: 1.3, thickness_min: 100.0, thickness_max: 400.0 })
        );
        assert_eq!(f.anisotropy, Some(Anisotropy { strength: 0.0, rotation: 0.0 }));
        assert_eq!(l.present_maps(), 0);
    }

    #[test]
    fn bad_values_warn_with_their_json_path_and_fall_back() {
        let (l, warnings) = read(
            r#"{"KHR_materials_clearcoat": {"clearcoatFactor": "lots", "clearcoatTexture": {"index": 9}},
                "KHR_materials_sheen": {"sheenColorFactor": [1, 2], "sheenRoughnessFactor": 3.0}}"#,
            2,
        );
        assert_eq!(l.factors.clearcoat.map(|c| c.factor), Some(0.0));
        assert_eq!(l.map(LayerMap::Clearcoat), None);
        assert_eq!(l.factors.sheen.map(|s| (s.color, s.roughness)), Some((Vec3::ZERO, 1.0)));
        let all = warnings.join("\n");
        for needle in [
            "m.gltf: materials[0].extensions.KHR_materials_clearcoat.clearcoatFactor: \"lots\" is not a number",
            "clearcoatTexture.index: 9 names no texture (the file has 2)",
            "sheenColorFactor: [1,2] is not 3 numbers",
            "sheenRoughnessFactor: 3 is outside [0, 1]; clamped",
        ] {
            assert!(all.contains(needle), "no warning containing {needle:?} in:\n{all}");
        }
    }
}
