//! The scene-wide sections as serde reads them: environment, tonemap, post, settings.

use super::values::{NonNegative, Num, Positive, Rgb, Unit, V2};
use crate::scene::environment::{AsciiMode, Background, FogModeName, NamedPalette, PostEffectName, TonemapOperator};
use serde::Deserialize;

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields, expecting = "an environment (an object)")]
pub struct RawEnvironment {
    pub skybox: Option<String>,
    pub map: Option<String>,
    pub intensity: Option<NonNegative>,
    pub rotation: Option<Num>,
    pub background: Option<Background>,
    pub background_blur: Option<Unit>,
    pub sky_color: Option<Rgb>,
    pub ambient: Option<RawAmbient>,
    pub fog: Option<RawFog>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields, expecting = "an ambient light (an object)")]
pub struct RawAmbient {
    pub color: Option<Rgb>,
    pub intensity: Option<NonNegative>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields, expecting = "a fog (an object with a mode)")]
pub struct RawFog {
    pub mode: FogModeName,
    pub color: Option<Rgb>,
    pub density: Option<NonNegative>,
    pub start: Option<NonNegative>,
    pub end: Option<Positive>,
    pub height: Option<RawHeightFog>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields, expecting = "height fog (an object)")]
pub struct RawHeightFog {
    pub base: Option<Num>,
    pub falloff: Option<Positive>,
    pub density: Option<NonNegative>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields, expecting = "a tonemap (an object)")]
pub struct RawTonemap {
    pub operator: Option<TonemapOperator>,
    pub exposure: Option<Positive>,
}

/// One post effect: all fields of all effects, checked against `effect` after reading (so a
/// misplaced field is reported at its own key).
#[derive(Deserialize)]
#[serde(deny_unknown_fields, expecting = "a post effect (an object with an effect)")]
pub struct RawPost {
    pub effect: PostEffectName,
    pub strength: Option<Unit>,
    pub threshold: Option<NonNegative>,
    pub color: Option<RawPostColor>,
    pub cell: Option<u32>,
    pub levels: Option<u32>,
    pub exposure: Option<Positive>,
    pub gamma: Option<Positive>,
    pub edge_threshold: Option<Unit>,
    pub mode: Option<AsciiMode>,
    pub foreground: Option<Rgb>,
    pub background: Option<Rgb>,
    pub depth_fade: Option<V2>,
    pub intensity: Option<Unit>,
    pub radius: Option<Positive>,
    pub palette: Option<RawPalette>,
}

/// `palette`: a name (`"pico8"`) or a list of linear RGB colours.
pub enum RawPalette {
    Named(NamedPalette),
    List(Vec<Rgb>),
}

impl<'de> Deserialize<'de> for RawPalette {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = RawPalette;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a palette name (cga, ega, pico8, gameboy) or a list of RGB colours")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<RawPalette, E> {
                use serde::de::IntoDeserializer;
                NamedPalette::deserialize(v.into_deserializer()).map(RawPalette::Named)
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, seq: A) -> Result<RawPalette, A::Error> {
                Vec::<Rgb>::deserialize(serde::de::value::SeqAccessDeserializer::new(seq)).map(RawPalette::List)
            }
        }
        d.deserialize_any(V)
    }
}

/// `color` means an RGB colour for `edges` and a switch for `ascii`.
pub enum RawPostColor {
    Switch(bool),
    Rgb(Rgb),
}

impl<'de> Deserialize<'de> for RawPostColor {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = RawPostColor;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("an RGB colour (edges) or true/false (ascii)")
            }
            fn visit_bool<E: serde::de::Error>(self, v: bool) -> Result<RawPostColor, E> {
                Ok(RawPostColor::Switch(v))
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, seq: A) -> Result<RawPostColor, A::Error> {
                Rgb::deserialize(serde::de::value::SeqAccessDeserializer::new(seq)).map(RawPostColor::Rgb)
            }
        }
        d.deserialize_any(V)
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields, expecting = "settings (an object)")]
pub struct RawSettings {
    pub shadow_map_size: Option<u32>,
    pub cascades: Option<u32>,
    pub shadow_filter: Option<u32>,
    pub shadow_distance: Option<Positive>,
    pub ssao: Option<RawSsao>,
    pub max_anisotropy: Option<u32>,
    pub anti_aliasing: Option<crate::scene::environment::AntiAliasing>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields, expecting = "ssao settings (an object)")]
pub struct RawSsao {
    pub enabled: Option<bool>,
    pub samples: Option<u32>,
    pub radius: Option<Positive>,
    pub half_res: Option<bool>,
}
