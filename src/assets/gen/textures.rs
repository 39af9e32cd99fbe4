//! Procedural, tileable material textures: albedo (sRGB), tangent-space normal (+Y green up),
//! roughness and metallic (linear, red channel). Every value comes from an integer hash of its
//! seed and lattice point, so a texture is the same on every run and every machine.

use image::{GrayImage, Luma, Rgb, RgbImage};

/// Texture size (square, tileable).
pub const SIZE: u32 = 256;

/// The four maps of one material.
pub struct MaterialMaps {
    pub albedo: RgbImage,
    pub normal: RgbImage,
    pub roughness: GrayImage,
    pub metallic: GrayImage,
}

/// A 32-bit integer hash (lowbias32): no floating point, so identical everywhere.
pub fn hash(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb_352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846c_a68b);
    x ^= x >> 16;
    x
}

/// A hash of a seed and a lattice point, in [0, 1).
pub fn rand2(seed: u32, x: i32, y: i32) -> f32 {
    let h = hash(seed ^ hash((x as u32).wrapping_mul(0x9e37_79b9) ^ hash(y as u32)));
    (h >> 8) as f32 / (1u32 << 24) as f32
}

/// Tileable value noise with `period` cells across the texture, at texture coordinates in [0, 1).
fn value_noise(seed: u32, u: f32, v: f32, period: i32) -> f32 {
    let (x, y) = (u * period as f32, v * period as f32);
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (x - x0, y - y0);
    let (sx, sy) = (fx * fx * (3.0 - 2.0 * fx), fy * fy * (3.0 - 2.0 * fy));
    let (xi, yi) = (x0 as i32, y0 as i32);
    let at = |dx: i32, dy: i32| rand2(seed, (xi + dx).rem_euclid(period), (yi + dy).rem_euclid(period));
    let top = at(0, 0) + (at(1, 0) - at(0, 0)) * sx;
    let bottom = at(0, 1) + (at(1, 1) - at(0, 1)) * sx;
    top + (bottom - top) * sy
}

/// Fractal value noise in [0, 1): `octaves` doublings from `period` cells.
pub fn fbm(seed: u32, u: f32, v: f32, period: i32, octaves: u32) -> f32 {
    let (mut sum, mut amp, mut norm, mut p) = (0.0, 0.5, 0.0, period);
    for o in 0..octaves {
        sum += amp * value_noise(seed.wrapping_add(o * 1013), u, v, p);
        norm += amp;
        amp *= 0.5;
        p *= 2;
    }
    sum / norm
}

/// Linear [0, 1] to an sRGB byte.
pub fn srgb_byte(linear: f32) -> u8 {
    let c = linear.clamp(0.0, 1.0);
    let s = if c <= 0.003_130_8 { c * 12.92 } else { 1.055 * c.powf(1.0 / 2.4) - 0.055 };
    (s * 255.0 + 0.5) as u8
}

fn unorm(x: f32) -> u8 {
    (x.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
}

/// What a material's generator says about one texel.
struct Texel {
    albedo: [f32; 3],
    height: f32,
    roughness: f32,
    metallic: f32,
}

/// Builds the four maps from a per-texel function of (u, v); the normal map comes from the
/// height field's wrapped central differences, `bump` texels of height per unit slope.
fn build(f: impl Fn(f32, f32) -> Texel, bump: f32) -> MaterialMaps {
    let n = SIZE as usize;
    let texels: Vec<Texel> =
        (0..n * n).map(|i| f(((i % n) as f32 + 0.5) / n as f32, ((i / n) as f32 + 0.5) / n as f32)).collect();
    let h = |x: usize, y: usize| texels[(y % n) * n + (x % n)].height;
    let mut maps = MaterialMaps {
        albedo: RgbImage::new(SIZE, SIZE),
        normal: RgbImage::new(SIZE, SIZE),
        roughness: GrayImage::new(SIZE, SIZE),
        metallic: GrayImage::new(SIZE, SIZE),
    };
    for y in 0..n {
        for x in 0..n {
            let t = &texels[y * n + x];
            let dx = (h(x + 1, y) - h(x + n - 1, y)) * 0.5 * bump;
            let dy = (h(x, y + 1) - h(x, y + n - 1)) * 0.5 * bump;
            // Green up: +Y in the map points to the image's top, i.e. against increasing rows.
            let len = (dx * dx + dy * dy + 1.0).sqrt();
            let normal = [-dx / len, dy / len, 1.0 / len];
            let (xu, yu) = (x as u32, y as u32);
            maps.albedo.put_pixel(xu, yu, Rgb(t.albedo.map(srgb_byte)));
            maps.normal.put_pixel(xu, yu, Rgb(normal.map(|c| unorm(c * 0.5 + 0.5))));
            maps.roughness.put_pixel(xu, yu, Luma([unorm(t.roughness)]));
            maps.metallic.put_pixel(xu, yu, Luma([unorm(t.metallic)]));
        }
    }
    maps
}

fn mix3(a: [f32; 3], b: [f32; 3], t: f32) -> [f32; 3] {
    [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t, a[2] + (b[2] - a[2]) * t]
}

fn scale3(a: [f32; 3], s: f32) -> [f32; 3] {
    a.map(|c| c * s)
}

fn smoothstep(e0: f32, e1: f32, x: f32) -> f32 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// Distance in texels to the nearest edge of a cell `w` x `h` texels at (x, y) in it.
fn edge_distance(fx: f32, fy: f32, w: f32, h: f32) -> f32 {
    (fx * w).min((1.0 - fx) * w).min((fy * h).min((1.0 - fy) * h))
}

/// Running-bond brick: 4 bricks across, 8 courses down, soft mortar joints, each brick its own
/// shade of fired clay.
pub fn brick(seed: u32) -> MaterialMaps {
    build(
        |u, v| {
            let course = (v * 8.0).floor();
            let shift = if course as i32 % 2 == 0 { 0.0 } else { 0.5 };
            let bu = u * 4.0 + shift;
            let col = bu.floor();
            let (fx, fy) = (bu - col, v * 8.0 - course);
            let id = (col as i32).rem_euclid(4);
            let e = edge_distance(fx, fy, SIZE as f32 / 4.0, SIZE as f32 / 8.0);
            let brickness = smoothstep(1.2, 3.2, e);
            let r = rand2(seed, id, course as i32);
            let grain = fbm(seed + 7, u, v, 32, 3);
            let clay = mix3([0.42, 0.12, 0.06], [0.55, 0.22, 0.1], r);
            let clay = scale3(clay, 0.8 + 0.4 * grain);
            let mortar = scale3([0.5, 0.47, 0.42], 0.85 + 0.3 * grain);
            Texel {
                albedo: mix3(mortar, clay, brickness),
                height: brickness * (0.8 + 0.2 * grain) + 0.3 * fbm(seed + 3, u, v, 64, 2),
                roughness: 0.95 - 0.15 * brickness * r,
                metallic: 0.0,
            }
        },
        2.5,
    )
}

/// Plaster over masonry: warm ochre with blotches of damp and wear, and a faint trowel relief.
pub fn plaster(seed: u32) -> MaterialMaps {
    build(
        |u, v| {
            let blotch = fbm(seed, u, v, 4, 5);
            let fine = fbm(seed + 11, u, v, 48, 3);
            let base = mix3([0.62, 0.38, 0.2], [0.78, 0.55, 0.32], smoothstep(0.3, 0.7, blotch));
            Texel {
                albedo: scale3(base, 0.9 + 0.15 * fine),
                height: blotch * 0.6 + fine * 0.4,
                roughness: 0.75 + 0.2 * fine,
                metallic: 0.0,
            }
        },
        3.0,
    )
}

/// Square paving stones, 4 x 4 per texture, each a slightly different travertine, bevelled into
/// dark grout.
pub fn tiles(seed: u32) -> MaterialMaps {
    build(
        |u, v| {
            let (tx, ty) = ((u * 4.0).floor(), (v * 4.0).floor());
            let (fx, fy) = (u * 4.0 - tx, v * 4.0 - ty);
            let e = edge_distance(fx, fy, SIZE as f32 / 4.0, SIZE as f32 / 4.0);
            let stone = smoothstep(0.3, 2.5, e);
            let r = rand2(seed, tx as i32, ty as i32);
            let grain = fbm(seed + 5, u, v, 16, 4);
            let tone = mix3([0.52, 0.46, 0.38], [0.66, 0.6, 0.5], r);
            let tone = scale3(tone, 0.85 + 0.25 * grain);
            Texel {
                albedo: mix3([0.3, 0.27, 0.23], tone, stone),
                height: stone * (0.85 + 0.15 * grain),
                roughness: 0.9 - 0.25 * stone * (0.5 + 0.5 * grain),
                metallic: 0.0,
            }
        },
        2.0,
    )
}

/// Pale marble with soft grey veins (the statue, plinth and columns).
pub fn stone(seed: u32) -> MaterialMaps {
    build(
        |u, v| {
            let warp = fbm(seed, u, v, 4, 5);
            let vein = ((u * 2.0 + v) * std::f32::consts::TAU + warp * 9.0).sin().abs();
            let vein = 1.0 - smoothstep(0.0, 0.12, vein);
            let fine = fbm(seed + 9, u, v, 64, 2);
            let base = scale3([0.82, 0.8, 0.76], 0.92 + 0.1 * fine);
            Texel {
                albedo: mix3(base, [0.45, 0.45, 0.47], vein * 0.7),
                height: fine * 0.3 - vein * 0.2,
                roughness: 0.35 + 0.2 * fine + 0.15 * vein,
                metallic: 0.0,
            }
        },
        1.5,
    )
}

/// Brushed steel: streaks along u, slightly rougher scratches, fully metallic.
pub fn metal(seed: u32) -> MaterialMaps {
    build(
        |u, v| {
            // Noise stretched 64:1 along u reads as brushing.
            let streak = fbm(seed, u, v * 64.0 % 1.0, 2, 3) * 0.5 + fbm(seed + 1, u, v, 4, 5) * 0.5;
            let scratch = rand2(seed + 2, (u * 4.0) as i32, (v * SIZE as f32) as i32);
            Texel {
                albedo: scale3([0.62, 0.63, 0.65], 0.85 + 0.2 * streak),
                height: streak * 0.5 + 0.1 * scratch,
                roughness: 0.28 + 0.2 * streak + 0.08 * scratch,
                metallic: 1.0,
            }
        },
        1.0,
    )
}

/// Every material by its file stem, with its seed.
pub fn all() -> Vec<(&'static str, MaterialMaps)> {
    vec![
        ("brick", brick(11)),
        ("plaster", plaster(23)),
        ("tiles", tiles(37)),
        ("stone", stone(41)),
        ("metal", metal(53)),
    ]
}
