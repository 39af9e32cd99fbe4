//! The scene-wide sections: environment (sky, ambient, fog), tonemapping, the post chain and
//! renderer settings, as typed values with their defaults.

pub use super::palette::{NamedPalette, Palette, PaletteList};
use glam::Vec3;
use serde::Deserialize;
use std::path::PathBuf;

#[derive(Clone, Debug, PartialEq)]
pub struct Environment {
    /// Folder with `px nx py ny pz nz` images, resolved against the scene file.
    pub skybox: Option<PathBuf>,
    /// The HDR environment that lights the scene (image-based lighting): a Radiance `.hdr`
    /// (equirectangular) or a six-face folder, resolved against the scene file.
    pub map: Option<PathBuf>,
    /// Scales the map's radiance, for lighting and background alike.
    pub intensity: f32,
    /// Degrees the map is turned about +Y (counter-clockwise seen from above).
    pub rotation: f32,
    /// What shows where nothing is drawn when there is a map.
    pub background: Background,
    /// Roughness (0..1) of the prefiltered map shown when `background` is `blur`.
    pub background_blur: f32,
    /// What shows where nothing is drawn when there is no skybox (linear RGB).
    pub sky_color: Vec3,
    /// Ambient light colour x intensity is what the shader adds.
    pub ambient_color: Vec3,
    pub ambient_intensity: f32,
    pub fog: Option<Fog>,
}

impl Default for Environment {
    fn default() -> Self {
        Environment {
            skybox: None,
            map: None,
            intensity: 1.0,
            rotation: 0.0,
            background: Background::Map,
            background_blur: 0.5,
            sky_color: Vec3::new(0.05, 0.06, 0.08),
            ambient_color: Vec3::ONE,
            ambient_intensity: 0.1,
            fog: None,
        }
    }
}

/// What the background shows where nothing is drawn, when the environment has a `map`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Background {
    /// The map itself.
    #[default]
    Map,
    /// The prefiltered map at `background_blur` roughness.
    Blur,
    /// `sky_color`'s gradient, as without a map.
    Color,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FogModeName {
    Linear,
    Exponential,
    ExponentialSquared,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FogMode {
    /// None before `start`, full at `end` (view distance).
    Linear { start: f32, end: f32 },
    /// `1 - exp(-density * d)`.
    Exponential { density: f32 },
    /// `1 - exp(-(density * d)^2)`.
    ExponentialSquared { density: f32 },
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fog {
    pub mode: FogMode,
    /// Linear RGB.
    pub color: Vec3,
    /// Extra fog that thickens towards the ground, on top of `mode`.
    pub height: Option<HeightFog>,
}

/// Exponential height fog: density `density * exp(-falloff * (y - base))`, integrated exactly
/// along each view ray, so low ground fills and high ground clears.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeightFog {
    /// Height (world y) where the density is `density`.
    pub base: f32,
    /// How fast the fog thins with height, per unit; > 0.
    pub falloff: f32,
    pub density: f32,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TonemapOperator {
    /// Clamp to [0, 1].
    None,
    Reinhard,
    #[default]
    Aces,
    Agx,
    Uncharted2,
    KhronosNeutral,
    /// Stephen Hill's fit of the ACES RRT + ODT, display-encoded with gamma 2.2 as the glTF
    /// Sample Viewer does (its `TONEMAP_ACES_HILL`).
    AcesHill,
    /// [`TonemapOperator::AcesHill`] after dividing the input by 0.6 (the Sample Viewer's
    /// `TONEMAP_ACES_HILL_EXPOSURE_BOOST`, which the glTF Render-Fidelity goldens use).
    AcesHillExposureBoost,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tonemap {
    pub operator: TonemapOperator,
    /// Linear multiplier before the operator.
    pub exposure: f32,
}

impl Default for Tonemap {
    fn default() -> Self {
        Tonemap { operator: TonemapOperator::Aces, exposure: 1.0 }
    }
}

/// How the frame is anti-aliased: `"anti_aliasing"` in a scene's settings, `--aa`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AntiAliasing {
    /// Temporal: jittered frames blended into a history (`render::passes::taa`).
    Taa,
    /// FXAA in the post chain, where the post list puts it (appended when it has none).
    Fxaa,
    None,
}

impl AntiAliasing {
    pub fn name(self) -> &'static str {
        match self {
            AntiAliasing::Taa => "taa",
            AntiAliasing::Fxaa => "fxaa",
            AntiAliasing::None => "none",
        }
    }
}

impl std::str::FromStr for AntiAliasing {
    type Err = String;
    fn from_str(s: &str) -> Result<AntiAliasing, String> {
        match s {
            "taa" => Ok(AntiAliasing::Taa),
            "fxaa" => Ok(AntiAliasing::Fxaa),
            "none" => Ok(AntiAliasing::None),
            other => Err(format!("expected taa, fxaa or none, found {other:?}")),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PostEffectName {
    Sharpen,
    Edges,
    Ascii,
    Fxaa,
    Bloom,
}

/// One step of the post chain. Bloom runs in HDR before tonemapping wherever it is listed; the
/// others are LDR effects applied in file order after it.
// `Ascii` carries its palette by value (see `Palette`), so it is the large variant.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PostEffect {
    /// Contrast-adaptive sharpening, `strength` 0..1.
    Sharpen {
        strength: f32,
    },
    /// Outlines from the normal and depth buffers.
    Edges {
        threshold: f32,
        color: Vec3,
    },
    /// Text-mode art on `cell` x `cell` pixel cells.
    Ascii(AsciiSettings),
    Fxaa,
    /// HDR bloom (Jimenez 2014): the image becomes `mix(image, blurred, intensity)`.
    Bloom {
        /// 0..1: how much of the image the blurred image replaces.
        intensity: f32,
        /// Spread of each upsampling tent, in texels of the level it reads (0..4].
        radius: f32,
    },
}

/// How the ASCII effect colours a cell.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AsciiMode {
    /// Foreground glyphs on the background colour (both drawn with the palette).
    Classic,
    /// Each cell's own (mean) colour, drawn as glyph ink split between the two palette colours
    /// that bracket it, on the background.
    #[default]
    Color,
}

/// The ASCII-art effect's parameters (`docs/scene-format.md`, "ascii").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AsciiSettings {
    /// Cell size in pixels (4..=64).
    pub cell: u32,
    /// The colours it draws with (`levels` per channel, a named palette or a list).
    pub palette: Palette,
    /// Multiplier on each cell's mean luminance before the power curve.
    pub exposure: f32,
    /// Power curve on that luminance (`(exposure * l)^gamma`): above 1 darkens the midtones.
    pub gamma: f32,
    /// The share of a cell's pixels (0..1) that must agree on one direction for an edge glyph.
    pub edge_threshold: f32,
    pub mode: AsciiMode,
    /// Glyph colour in classic mode (linear RGB).
    pub foreground: Vec3,
    /// The paper (as its nearest palette colour) and what depth fades toward (linear RGB).
    pub background: Vec3,
    /// View distances (start, end) over which cells fade to the background; `None`: no fade.
    pub depth_fade: Option<(f32, f32)>,
}

impl Default for AsciiSettings {
    fn default() -> Self {
        AsciiSettings {
            cell: DEFAULT_ASCII_CELL,
            palette: Palette::Levels(6),
            exposure: 1.0,
            gamma: 1.0,
            edge_threshold: 0.125,
            mode: AsciiMode::Color,
            foreground: Vec3::ONE,
            background: Vec3::ZERO,
            depth_fade: None,
        }
    }
}

pub const DEFAULT_SHARPEN: f32 = 0.5;
pub const DEFAULT_EDGE_THRESHOLD: f32 = 0.1;
pub const DEFAULT_ASCII_CELL: u32 = 8;
pub const DEFAULT_BLOOM_INTENSITY: f32 = 0.04;
pub const DEFAULT_BLOOM_RADIUS: f32 = 1.0;
/// The largest bloom `radius`: wider tents leave gaps between their taps.
pub const MAX_BLOOM_RADIUS: f32 = 4.0;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ssao {
    pub enabled: bool,
    pub samples: u32,
    /// World-space hemisphere radius.
    pub radius: f32,
    /// Sample at half resolution (blurred back to full).
    pub half_res: bool,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// Texels per side of each shadow map (a power of two, 256..8192).
    pub shadow_map_size: u32,
    /// Directional-light cascades, 1..4.
    pub cascades: u32,
    /// PCF kernel: a tent of half-width `shadow_filter + 1` texels (0: one bilinear footprint,
    /// 2: the default, 6x6 texels), for lights without `soft`.
    pub shadow_filter: u32,
    /// How far from the camera directional-light cascades reach.
    pub shadow_distance: f32,
    pub ssao: Ssao,
    /// Upper limit for anisotropic filtering (1 disables it; the device may allow less).
    pub max_anisotropy: u32,
    /// `None`: as the post list says (FXAA where it lists `fxaa`).
    pub anti_aliasing: Option<AntiAliasing>,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            shadow_map_size: 2048,
            cascades: 4,
            shadow_filter: 2,
            shadow_distance: 100.0,
            ssao: Ssao { enabled: true, samples: 16, radius: 0.5, half_res: false },
            max_anisotropy: 16,
            anti_aliasing: None,
        }
    }
}
