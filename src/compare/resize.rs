//! Shrinking a supersampled render: the way the Render-Fidelity thumbnails were made (sharp's
//! Lanczos3 on premultiplied alpha, in sRGB values), so a render lines up with a golden; or as
//! the supersampled pixel itself is, the mean of its samples in linear light, the reference an
//! anti-aliased frame is measured against (averaging sRGB values darkens thin bright-on-dark and
//! dark-on-bright detail, and Lanczos rings at edges).

use super::RgbaImage;
use image::imageops::{resize, FilterType};
use image::{ImageBuffer, Rgba};

/// `img` resized to `width` x `height` by Lanczos3 over premultiplied alpha: transparent
/// pixels' colour does not bleed into the edge, and alpha becomes coverage.
pub fn resize_premultiplied(img: &RgbaImage, width: u32, height: u32) -> RgbaImage {
    if (img.width, img.height) == (width, height) {
        return img.clone();
    }
    let premultiplied: ImageBuffer<Rgba<f32>, Vec<f32>> = ImageBuffer::from_fn(img.width, img.height, |x, y| {
        let [r, g, b, a] = img.pixel(x, y).map(|c| c as f32 / 255.0);
        Rgba([r * a, g * a, b * a, a])
    });
    let small = resize(&premultiplied, width, height, FilterType::Lanczos3);
    let mut data = Vec::with_capacity(width as usize * height as usize * 4);
    for p in small.pixels() {
        let a = p[3].clamp(0.0, 1.0);
        let colour = |c: f32| if a > 0.0 { (c / a).clamp(0.0, 1.0) } else { 0.0 };
        let byte = |v: f32| (v * 255.0).round() as u8;
        data.extend([byte(colour(p[0])), byte(colour(p[1])), byte(colour(p[2])), byte(a)]);
    }
    RgbaImage { width, height, data }
}

/// `img` shrunk by `factor` per axis, each pixel the mean of its `factor` x `factor` block in
/// linear light over premultiplied alpha: what `factor`^2 samples on a regular grid resolve to.
/// `img`'s size is a multiple of `factor` (the remainder, if any, is cropped).
pub fn box_resolve_linear(img: &RgbaImage, factor: u32) -> RgbaImage {
    let factor = factor.max(1);
    let (width, height) = (img.width / factor, img.height / factor);
    let to_linear: Vec<f32> = (0..=255u8).map(|b| srgb_to_linear(b as f32 / 255.0)).collect();
    let n = (factor * factor) as f32;
    let mut data = Vec::with_capacity(width as usize * height as usize * 4);
    for y in 0..height {
        for x in 0..width {
            let mut sum = [0.0f32; 4];
            for sy in 0..factor {
                for sx in 0..factor {
                    let [r, g, b, a] = img.pixel(x * factor + sx, y * factor + sy);
                    let alpha = a as f32 / 255.0;
                    sum[0] += to_linear[r as usize] * alpha;
                    sum[1] += to_linear[g as usize] * alpha;
                    sum[2] += to_linear[b as usize] * alpha;
                    sum[3] += alpha;
                }
            }
            let a = sum[3] / n;
            let colour = |c: f32| if a > 0.0 { linear_to_srgb((c / n / a).clamp(0.0, 1.0)) } else { 0.0 };
            let byte = |v: f32| (v * 255.0).round() as u8;
            data.extend([byte(colour(sum[0])), byte(colour(sum[1])), byte(colour(sum[2])), byte(a)]);
        }
    }
    RgbaImage { width, height, data }
}

fn srgb_to_linear(v: f32) -> f32 {
    if v <= 0.04045 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

fn linear_to_srgb(v: f32) -> f32 {
    if v <= 0.003_130_8 {
        v * 12.92
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_box_resolve_averages_light_not_srgb_values() {
        // Black and white in a 2x1 block: half the light of white, which is sRGB 188, not the
        // 128 that averaging the encoded values would give.
        let img = RgbaImage { width: 2, height: 1, data: vec![0, 0, 0, 255, 255, 255, 255, 255] };
        let img = RgbaImage { width: 2, height: 2, data: [img.data.clone(), img.data].concat() };
        let out = box_resolve_linear(&img, 2);
        assert_eq!((out.width, out.height), (1, 1));
        let expected = (linear_to_srgb(0.5) * 255.0).round() as u8;
        assert_eq!(expected, 188);
        assert_eq!(out.data, vec![expected, expected, expected, 255]);
    }

    #[test]
    fn a_box_resolve_keeps_transparent_colour_out_of_the_edge() {
        // Red opaque beside transparent green: red at half coverage, no green in it.
        let img = RgbaImage { width: 2, height: 2, data: [[255, 0, 0, 255, 0, 255, 0, 0]; 2].concat() };
        let out = box_resolve_linear(&img, 2);
        assert_eq!(out.data, vec![255, 0, 0, 128]);
    }

    #[test]
    fn a_half_covered_block_becomes_half_alpha_without_darkening() {
        // 2x2 -> 1x1 is a box-like average at the centre: two opaque red pixels, two
        // transparent black ones. Premultiplied, the result is red at about half alpha.
        let red = [255u8, 0, 0, 255];
        let clear = [0u8, 0, 0, 0];
        let img = RgbaImage::new(4, 4, [red, red, clear, clear].repeat(4).concat()).unwrap();
        let small = resize_premultiplied(&img, 1, 1);
        let [r, g, b, a] = small.pixel(0, 0);
        assert_eq!((r, g, b), (255, 0, 0), "the colour stays red (no black bleeding in)");
        assert!((120..=135).contains(&a), "alpha {a} is about half");
    }
}
