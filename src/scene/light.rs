//! Lights as the scene describes them; they shine down their object's local -Z.

use glam::Vec3;
use serde::Deserialize;

/// The `type` of a light.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LightType {
    Point,
    Spot,
    Directional,
}

/// The shape-specific part of a light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightKind {
    /// Falls off as I/d^2, windowed to zero at `range`.
    Point { range: f32 },
    /// A point light limited to a cone: full inside `inner_angle`, zero outside `outer_angle`
    /// (half-angles from the axis, radians).
    Spot { range: f32, inner_angle: f32, outer_angle: f32 },
    /// Parallel rays along the object's -Z, no falloff.
    Directional,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    pub kind: LightKind,
    /// Linear RGB.
    pub color: Vec3,
    /// A plain multiplier on `color`.
    pub intensity: f32,
    pub shadows: bool,
    /// Receiver offset towards the light, in shadow-map texels (world size of a texel of the
    /// map read, at the receiver).
    pub shadow_bias: f32,
    /// Receiver offset along its normal, in shadow-map texels, times the sine of the angle
    /// between the normal and the light.
    pub shadow_normal_bias: f32,
    /// Contact-hardening soft shadows (PCSS); `None`: the fixed `shadow_filter` kernel.
    pub soft: Option<SoftShadows>,
}

/// Receiver offsets (texels) that keep lit floors lit at every cascade down to a 20-degree sun,
/// with the receiver-plane depth comparison doing the rest (tests/gpu_shadow_quality.rs).
pub const DEFAULT_SHADOW_BIAS: f32 = 0.5;
pub const DEFAULT_SHADOW_NORMAL_BIAS: f32 = 1.0;

/// The light's size for soft shadows (`"soft": { "size": ... }`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SoftShadows {
    /// Point and spot lights: the emitter's diameter in world units. Directional lights: the
    /// angular diameter, in radians (degrees in the scene file).
    pub size: f32,
}

impl Light {
    pub fn light_type(&self) -> LightType {
        match self.kind {
            LightKind::Point { .. } => LightType::Point,
            LightKind::Spot { .. } => LightType::Spot,
            LightKind::Directional => LightType::Directional,
        }
    }
}

/// Defaults (docs/scene-format.md lists them).
pub const DEFAULT_RANGE: f32 = 10.0;
pub const DEFAULT_INNER_ANGLE_DEGREES: f32 = 20.0;
pub const DEFAULT_OUTER_ANGLE_DEGREES: f32 = 30.0;
