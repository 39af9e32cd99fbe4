//! HDR environments for image-based lighting: a Radiance `.hdr` (equirectangular) decoded with
//! the `image` crate, or a six-face folder converted to the same layout, plus the one CPU
//! definition of the equirectangular and cube-face mappings that `glsl/common/cube.glsl`
//! mirrors (and the tests use as their reference).

use super::texture::{load_cube_map, TextureData};
use glam::Vec3;
use std::f32::consts::PI;
use std::fmt;
use std::path::{Path, PathBuf};

/// Linear RGB radiance, row-major from the top-left; the top row looks up (+Y), the centre
/// column looks down -Z, +X is a quarter turn to the right of it.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvironmentImage {
    /// The file or folder it came from (or a generated name), for messages and debug names.
    pub name: String,
    pub width: u32,
    pub height: u32,
    /// RGBA (alpha 1), `width * height` texels.
    pub texels: Vec<[f32; 4]>,
}

/// Why an environment could not be read; `Display` names the file.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvironmentError {
    pub path: PathBuf,
    pub what: String,
}

impl fmt::Display for EnvironmentError {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "{}: {}", self.path.display(), self.what)
    }
}

impl std::error::Error for EnvironmentError {}

impl EnvironmentImage {
    /// An equirectangular image filled from `radiance(direction)` at each texel centre.
    pub fn from_fn(name: &str, width: u32, height: u32, radiance: impl Fn(Vec3) -> Vec3) -> EnvironmentImage {
        let mut texels = Vec::with_capacity((width * height) as usize);
        for y in 0..height {
            for x in 0..width {
                let u = (x as f32 + 0.5) / width as f32;
                let v = (y as f32 + 0.5) / height as f32;
                texels.push(radiance(equirect_direction(u, v)).extend(1.0).to_array());
            }
        }
        EnvironmentImage { name: name.to_string(), width, height, texels }
    }

    /// Bilinear lookup in `direction` (wrapping in u, clamped in v), as the GPU's linear filter.
    pub fn sample(&self, direction: Vec3) -> Vec3 {
        let (u, v) = direction_to_equirect(direction);
        let (fx, fy) =
            (u * self.width as f32 - 0.5, (v * self.height as f32 - 0.5).clamp(0.0, self.height as f32 - 1.0));
        let (x0, y0) = (fx.floor(), fy.floor());
        let (tx, ty) = (fx - x0, fy - y0);
        let at = |x: f32, y: f32| {
            let xi = (x as i64).rem_euclid(self.width as i64) as u32;
            let yi = (y as i64).clamp(0, self.height as i64 - 1) as u32;
            let t = self.texels[(yi * self.width + xi) as usize];
            Vec3::new(t[0], t[1], t[2])
        };
        let top = at(x0, y0).lerp(at(x0 + 1.0, y0), tx);
        let bottom = at(x0, y0 + 1.0).lerp(at(x0 + 1.0, y0 + 1.0), tx);
        top.lerp(bottom, ty)
    }
}

/// The direction of equirectangular coordinates `(u, v)` in 0..1 (v = 0 at the top, +Y).
pub fn equirect_direction(u: f32, v: f32) -> Vec3 {
    let phi = (u - 0.5) * 2.0 * PI;
    let theta = v * PI;
    Vec3::new(theta.sin() * phi.sin(), theta.cos(), -theta.sin() * phi.cos())
}

/// The inverse of [`equirect_direction`] for a unit `d`.
pub fn direction_to_equirect(d: Vec3) -> (f32, f32) {
    let u = 0.5 + d.x.atan2(-d.z) / (2.0 * PI);
    let v = d.y.clamp(-1.0, 1.0).acos() / PI;
    (u, v)
}

/// The direction through `(s, t)` (0..1, t down the face's rows) of cube face `face` in Vulkan's
/// order +X, -X, +Y, -Y, +Z, -Z (the spec's face-selection table, inverted); not normalised.
pub fn cube_face_direction(face: usize, s: f32, t: f32) -> Vec3 {
    let (a, b) = (2.0 * s - 1.0, 2.0 * t - 1.0);
    match face {
        0 => Vec3::new(1.0, -b, -a),
        1 => Vec3::new(-1.0, -b, a),
        2 => Vec3::new(a, 1.0, b),
        3 => Vec3::new(a, -1.0, -b),
        4 => Vec3::new(a, -b, 1.0),
        _ => Vec3::new(-a, -b, -1.0),
    }
}

/// The face and `(s, t)` a direction samples, as the GPU selects it (the largest component).
pub fn direction_to_cube_face(d: Vec3) -> (usize, f32, f32) {
    let (ax, ay, az) = (d.x.abs(), d.y.abs(), d.z.abs());
    let (face, sc, tc, ma) = if ax >= ay && ax >= az {
        if d.x > 0.0 {
            (0, -d.z, -d.y, ax)
        } else {
            (1, d.z, -d.y, ax)
        }
    } else if ay >= az {
        if d.y > 0.0 {
            (2, d.x, d.z, ay)
        } else {
            (3, d.x, -d.z, ay)
        }
    } else if d.z > 0.0 {
        (4, d.x, -d.y, az)
    } else {
        (5, -d.x, -d.y, az)
    };
    (face, 0.5 * (sc / ma + 1.0), 0.5 * (tc / ma + 1.0))
}

/// Reads an environment: a Radiance `.hdr` file, or a folder of six faces (`px nx py ny pz nz`,
/// sRGB images, as `skybox` takes them) resampled to an equirectangular image 4 x 2 faces wide.
pub fn load_environment(path: &Path) -> Result<EnvironmentImage, EnvironmentError> {
    let fail = |what: String| EnvironmentError { path: path.to_path_buf(), what };
    if path.is_dir() {
        let faces = load_cube_map(path).map_err(fail)?;
        return Ok(faces_to_equirect(&faces));
    }
    let bytes = std::fs::read(path).map_err(|e| fail(format!("cannot read: {e}")))?;
    decode_hdr(&bytes, &path.display().to_string()).map_err(fail)
}

/// Decodes Radiance RGBE bytes; the error says what is wrong (empty, not Radiance, truncated).
pub fn decode_hdr(bytes: &[u8], name: &str) -> Result<EnvironmentImage, String> {
    use image::ImageDecoder;
    if bytes.is_empty() {
        return Err("size 0: the file is empty, expected a Radiance .hdr image".into());
    }
    if !bytes.starts_with(b"#?") {
        return Err("not a Radiance .hdr file (it does not start with \"#?RADIANCE\")".into());
    }
    let decoder = image::codecs::hdr::HdrDecoder::new(std::io::Cursor::new(bytes))
        .map_err(|e| format!("not a readable Radiance header: {e}"))?;
    let (width, height) = decoder.dimensions();
    if width == 0 || height == 0 {
        return Err(format!("size 0: the header says {width} x {height}"));
    }
    let mut rgb = vec![0f32; width as usize * height as usize * 3];
    decoder
        .read_image(bytemuck::cast_slice_mut(&mut rgb))
        .map_err(|e| format!("truncated or corrupt pixel data ({width} x {height} expected): {e}"))?;
    let texels = rgb.chunks_exact(3).map(|c| [c[0], c[1], c[2], 1.0]).collect();
    Ok(EnvironmentImage { name: name.to_string(), width, height, texels })
}

/// Encodes `image` as Radiance RGBE (for generated assets and tests).
pub fn encode_hdr(image: &EnvironmentImage) -> Result<Vec<u8>, String> {
    let mut out = Vec::new();
    let rgb: Vec<image::Rgb<f32>> = image.texels.iter().map(|t| image::Rgb([t[0], t[1], t[2]])).collect();
    image::codecs::hdr::HdrEncoder::new(&mut out)
        .encode(&rgb, image.width as usize, image.height as usize)
        .map_err(|e| e.to_string())?;
    Ok(out)
}

/// A six-face sRGB cube map resampled (bilinear within each face) to equirectangular, linear.
fn faces_to_equirect(faces: &TextureData) -> EnvironmentImage {
    let size = faces.width.max(1);
    let level = &faces.mips[0].data;
    let texel = |face: usize, x: u32, y: u32| {
        let i = ((face as u32 * size * size + y * size + x) * 4) as usize;
        Vec3::new(srgb(level[i]), srgb(level[i + 1]), srgb(level[i + 2]))
    };
    EnvironmentImage::from_fn(&faces.name, 4 * size, 2 * size, |d| {
        let (face, s, t) = direction_to_cube_face(d);
        let clamp = |c: f32| c.clamp(0.0, size as f32 - 1.0);
        let (fx, fy) = (clamp(s * size as f32 - 0.5), clamp(t * size as f32 - 0.5));
        let (x0, y0) = (fx.floor() as u32, fy.floor() as u32);
        let (x1, y1) = ((x0 + 1).min(size - 1), (y0 + 1).min(size - 1));
        let (tx, ty) = (fx - x0 as f32, fy - y0 as f32);
        let top = texel(face, x0, y0).lerp(texel(face, x1, y0), tx);
        top.lerp(texel(face, x0, y1).lerp(texel(face, x1, y1), tx), ty)
    })
}

fn srgb(c: u8) -> f32 {
    let c = f32::from(c) / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equirect_mapping_round_trips_and_centres_on_minus_z() {
        assert!(equirect_direction(0.5, 0.5).distance(Vec3::NEG_Z) < 1e-6);
        assert!(equirect_direction(0.75, 0.5).distance(Vec3::X) < 1e-6);
        assert!(equirect_direction(0.3, 0.0).distance(Vec3::Y) < 1e-6);
        for d in [Vec3::new(0.3, 0.5, -0.8), Vec3::new(-0.9, -0.1, 0.4), Vec3::new(0.1, 0.9, 0.2)] {
            let d = d.normalize();
            let (u, v) = direction_to_equirect(d);
            assert!(equirect_direction(u, v).distance(d) < 1e-5, "{d}");
        }
    }

    #[test]
    fn cube_faces_round_trip_through_face_selection() {
        for face in 0..6 {
            for (s, t) in [(0.1, 0.2), (0.5, 0.5), (0.8, 0.35)] {
                let d = cube_face_direction(face, s, t).normalize();
                let (f, s2, t2) = direction_to_cube_face(d);
                assert_eq!(f, face);
                assert!((s - s2).abs() < 1e-5 && (t - t2).abs() < 1e-5, "face {face} ({s}, {t}) -> ({s2}, {t2})");
            }
        }
    }

    #[test]
    fn hdr_round_trips_through_the_encoder() {
        let image = EnvironmentImage::from_fn("t", 16, 8, |d| Vec3::new(d.x.abs() * 4.0, 0.5, d.y.max(0.0)));
        let bytes = encode_hdr(&image).unwrap();
        let back = decode_hdr(&bytes, "t").unwrap();
        assert_eq!((back.width, back.height), (16, 8));
        for (a, b) in image.texels.iter().zip(&back.texels) {
            for c in 0..3 {
                // RGBE keeps 8 bits of mantissa per channel, relative to the largest channel.
                assert!((a[c] - b[c]).abs() <= 0.02 * a[0].max(a[1]).max(a[2]) + 1e-6, "{a:?} vs {b:?}");
            }
        }
    }

    #[test]
    fn malformed_hdr_says_what_is_wrong() {
        assert!(decode_hdr(b"", "x").unwrap_err().contains("size 0"));
        assert!(decode_hdr(b"\x89PNG\r\n\x1a\n....", "x").unwrap_err().contains("not a Radiance"));
        let image = EnvironmentImage::from_fn("t", 16, 8, |_| Vec3::ONE);
        let bytes = encode_hdr(&image).unwrap();
        let cut = &bytes[..bytes.len() - 40];
        assert!(decode_hdr(cut, "x").unwrap_err().contains("truncated"), "{:?}", decode_hdr(cut, "x"));
        let header_only = b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n";
        assert!(decode_hdr(header_only, "x").is_err());
    }
}
