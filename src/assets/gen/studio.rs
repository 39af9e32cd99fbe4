//! A photographer's studio as an HDR environment (equirectangular, linear radiance): a grey
//! cyclorama that brightens towards the ceiling, a dark floor, and four softboxes (a large one
//! overhead, a warm key to the left of the default view, a cool fill to its right, a strip light
//! behind), the kind of light box that shows off metals: broad highlights with soft edges.

use crate::assets::environment::EnvironmentImage;
use glam::Vec3;

/// Texels around and top to bottom.
pub const WIDTH: u32 = 512;
pub const HEIGHT: u32 = 256;

fn smoothstep(e0: f32, e1: f32, x: f32) -> f32 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// A softbox: a patch of `radiance` centred on (azimuth, elevation) in degrees, `half` degrees
/// wide and high, with a soft edge a few degrees wide.
struct Softbox {
    azimuth: f32,
    elevation: f32,
    half: (f32, f32),
    radiance: Vec3,
}

const SOFTBOXES: [Softbox; 4] = [
    Softbox { azimuth: 0.0, elevation: 70.0, half: (40.0, 12.0), radiance: Vec3::new(6.0, 6.0, 6.0) },
    Softbox { azimuth: -60.0, elevation: 20.0, half: (12.0, 18.0), radiance: Vec3::new(14.0, 12.0, 9.5) },
    Softbox { azimuth: 65.0, elevation: 15.0, half: (14.0, 14.0), radiance: Vec3::new(3.0, 3.6, 4.5) },
    Softbox { azimuth: 180.0, elevation: 25.0, half: (30.0, 4.0), radiance: Vec3::new(8.0, 8.0, 8.0) },
];

/// The studio's radiance towards `d` (unit). Azimuth 0 is -Z, positive towards +X.
pub fn radiance(d: Vec3) -> Vec3 {
    let elevation = d.y.clamp(-1.0, 1.0).asin().to_degrees();
    let azimuth = d.x.atan2(-d.z).to_degrees();
    // Cyclorama: a dark floor, walls that brighten upwards, a seamless curve at the horizon.
    let floor = Vec3::new(0.05, 0.045, 0.04);
    let wall = Vec3::new(0.18, 0.18, 0.19);
    let ceiling = Vec3::new(0.35, 0.35, 0.36);
    let mut c = if elevation < 0.0 {
        floor.lerp(wall, smoothstep(-8.0, 0.0, elevation))
    } else {
        wall.lerp(ceiling, smoothstep(0.0, 90.0, elevation))
    };
    for b in &SOFTBOXES {
        let mut da = (azimuth - b.azimuth).abs() % 360.0;
        if da > 180.0 {
            da = 360.0 - da;
        }
        let de = (elevation - b.elevation).abs();
        let inside =
            (1.0 - smoothstep(b.half.0 - 3.0, b.half.0, da)) * (1.0 - smoothstep(b.half.1 - 3.0, b.half.1, de));
        c = c.lerp(b.radiance, inside);
    }
    c
}

/// The studio at WIDTH x HEIGHT.
pub fn image() -> EnvironmentImage {
    EnvironmentImage::from_fn("studio", WIDTH, HEIGHT, radiance)
}
