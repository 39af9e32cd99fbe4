//! Shrinking a render the way the Render-Fidelity thumbnails were made (sharp's Lanczos3 on
//! premultiplied alpha, in sRGB values), so a supersampled render lines up with a golden.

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

#[cfg(test)]
mod tests {
    use super::*;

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
