//! The demo's sky as an HDR environment: the night-falling star sky of `sky.rs` (its six faces,
//! resampled to equirectangular, linear) with the low sun that lights the piazza added in HDR
//! (a bright core and a wide warm halo), so the sun's direction matches `scenes/piazza.jsonc`
//! and metals and wet-looking surfaces catch it.

use super::sky;
use crate::assets::environment::{direction_to_cube_face, EnvironmentImage};
use glam::Vec3;

pub const WIDTH: u32 = 1024;
pub const HEIGHT: u32 = 512;
/// Where the sun is: the opposite of the demo's `sun` light (rotation [-14, 125, 0]).
pub const SUN_AZIMUTH_DEGREES: f32 = 55.0;
pub const SUN_ELEVATION_DEGREES: f32 = 14.0;

fn srgb_to_linear(c: u8) -> f32 {
    let c = f32::from(c) / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// The unit direction towards the sun.
pub fn sun_direction() -> Vec3 {
    let (az, el) = (SUN_AZIMUTH_DEGREES.to_radians(), SUN_ELEVATION_DEGREES.to_radians());
    Vec3::new(el.cos() * az.sin(), el.sin(), -el.cos() * az.cos())
}

/// The dusk environment at WIDTH x HEIGHT.
pub fn image() -> EnvironmentImage {
    let faces = sky::faces(2024);
    let size = sky::FACE;
    let sun = sun_direction();
    let sun_color = Vec3::new(1.0, 0.76, 0.48);
    EnvironmentImage::from_fn("dusk", WIDTH, HEIGHT, |d| {
        let (face, s, t) = direction_to_cube_face(d);
        let x = ((s * size as f32) as u32).min(size - 1);
        let y = ((t * size as f32) as u32).min(size - 1);
        let p = faces[face].1.get_pixel(x, y).0;
        let sky = Vec3::new(srgb_to_linear(p[0]), srgb_to_linear(p[1]), srgb_to_linear(p[2]));
        let angle = d.dot(sun).clamp(-1.0, 1.0).acos().to_degrees();
        let glow = 40.0 * (-(angle / 1.5).powi(2)).exp() + 1.2 * (-(angle / 14.0).powi(2)).exp();
        sky + sun_color * glow
    })
}
