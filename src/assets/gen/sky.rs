//! The night-falling sky as a cube map: a de Chirico gradient (a green-gold glow on the horizon,
//! deepening to blue-black overhead) with stars that grow denser and brighter with altitude, so
//! they seem to emerge as the eye climbs. Faces follow Vulkan's cube-map layout.

use super::textures::{hash, srgb_byte};
use glam::Vec3;
use image::{Rgb, RgbImage};

/// Face size in pixels.
pub const FACE: u32 = 512;

/// The direction through the centre of pixel (u, v) in [0, 1]^2 of face `face` (px nx py ny pz
/// nz), as the Vulkan specification's cube-map face selection maps it back.
pub fn face_direction(face: usize, u: f32, v: f32) -> Vec3 {
    let (s, t) = (2.0 * u - 1.0, 2.0 * v - 1.0);
    match face {
        0 => Vec3::new(1.0, -t, -s),
        1 => Vec3::new(-1.0, -t, s),
        2 => Vec3::new(s, 1.0, t),
        3 => Vec3::new(s, -1.0, -t),
        4 => Vec3::new(s, -t, 1.0),
        _ => Vec3::new(-s, -t, -1.0),
    }
    .normalize()
}

fn smoothstep(e0: f32, e1: f32, x: f32) -> f32 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// The sky's linear colour towards `d` (no stars).
pub fn sky_color(d: Vec3) -> Vec3 {
    let e = d.y;
    let horizon = Vec3::new(0.52, 0.5, 0.26);
    let low = Vec3::new(0.1, 0.2, 0.17);
    let mid = Vec3::new(0.012, 0.035, 0.06);
    let zenith = Vec3::new(0.002, 0.004, 0.014);
    if e < 0.0 {
        return horizon.lerp(Vec3::new(0.04, 0.035, 0.03), smoothstep(0.0, 0.2, -e));
    }
    let c = horizon.lerp(low, smoothstep(0.0, 0.12, e));
    let c = c.lerp(mid, smoothstep(0.08, 0.45, e));
    c.lerp(zenith, smoothstep(0.4, 1.0, e))
}

/// How visible stars are towards `d`: none in the glow, all of them high up.
fn star_visibility(d: Vec3) -> f32 {
    smoothstep(0.12, 0.55, d.y)
}

fn unit(h: u32) -> f32 {
    (h >> 8) as f32 / (1u32 << 24) as f32
}

/// The six faces, px nx py ny pz nz.
pub fn faces(seed: u32) -> Vec<(&'static str, RgbImage)> {
    let names = ["px", "nx", "py", "ny", "pz", "nz"];
    let n = FACE as usize;
    names
        .iter()
        .enumerate()
        .map(|(f, name)| {
            let mut linear = vec![Vec3::ZERO; n * n];
            for y in 0..n {
                for x in 0..n {
                    let d = face_direction(f, (x as f32 + 0.5) / n as f32, (y as f32 + 0.5) / n as f32);
                    linear[y * n + x] = sky_color(d);
                }
            }
            // Stars: a power-law of brightnesses splatted as small Gaussians, dimmed by altitude.
            let face_seed = hash(seed ^ (f as u32 + 1).wrapping_mul(0x51ed_270b));
            for k in 0..6000u32 {
                let h = |i: u32| hash(face_seed ^ hash(k * 4 + i));
                let (sx, sy) = (unit(h(0)) * n as f32, unit(h(1)) * n as f32);
                let d = face_direction(f, sx / n as f32, sy / n as f32);
                let vis = star_visibility(d);
                if vis <= 0.0 {
                    continue;
                }
                let brightness = 0.012 * (1.0 / unit(h(2)).max(1e-3)).min(50.0);
                let warm = unit(h(3));
                let tint = Vec3::new(0.8, 0.85, 1.0).lerp(Vec3::new(1.0, 0.85, 0.65), warm);
                let radius = 0.4 + 0.25 * brightness.min(1.0);
                let (cx, cy) = (sx.floor() as i32, sy.floor() as i32);
                for py in cy - 2..=cy + 2 {
                    for px in cx - 2..=cx + 2 {
                        if px < 0 || py < 0 || px >= n as i32 || py >= n as i32 {
                            continue;
                        }
                        let (dx, dy) = (px as f32 + 0.5 - sx, py as f32 + 0.5 - sy);
                        let g = (-(dx * dx + dy * dy) / (2.0 * radius * radius)).exp();
                        linear[py as usize * n + px as usize] += tint * (brightness * vis * g);
                    }
                }
            }
            let mut img = RgbImage::new(FACE, FACE);
            for (i, c) in linear.iter().enumerate() {
                img.put_pixel((i % n) as u32, (i / n) as u32, Rgb([c.x, c.y, c.z].map(srgb_byte)));
            }
            (*name, img)
        })
        .collect()
}
