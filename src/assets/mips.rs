//! CPU mip chains: each level a 2x2 box filter of the one above (odd edges clamp), averaged in
//! linear light for sRGB data and renormalised for normal maps, so small mips keep their
//! brightness and their normals stay unit length.

use super::texture::{MipLevel, TextureUsage};
use std::sync::OnceLock;

fn srgb_to_linear_table() -> &'static [f32; 256] {
    static TABLE: OnceLock<[f32; 256]> = OnceLock::new();
    TABLE.get_or_init(|| std::array::from_fn(|i| srgb_to_linear(i as f32 / 255.0)))
}

pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

pub fn linear_to_srgb(c: f32) -> f32 {
    if c <= 0.0031308 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// Level 0 (`pixels`, `layers` images of `width` x `height`) and every level below it to 1x1.
pub fn mip_chain(width: u32, height: u32, layers: u32, pixels: Vec<u8>, usage: TextureUsage) -> Vec<MipLevel> {
    let mut levels = vec![MipLevel { width, height, data: pixels }];
    loop {
        let top = &levels[levels.len() - 1];
        if top.width == 1 && top.height == 1 {
            return levels;
        }
        let next = downsample(top, layers, usage);
        levels.push(next);
    }
}

fn downsample(src: &MipLevel, layers: u32, usage: TextureUsage) -> MipLevel {
    let (sw, sh) = (src.width as usize, src.height as usize);
    let (w, h) = ((sw / 2).max(1), (sh / 2).max(1));
    let lut = srgb_to_linear_table();
    let mut data = Vec::with_capacity(w * h * 4 * layers as usize);
    for layer in 0..layers as usize {
        let base = layer * sw * sh * 4;
        let at = |x: usize, y: usize| base + (y.min(sh - 1) * sw + x.min(sw - 1)) * 4;
        for y in 0..h {
            for x in 0..w {
                let taps = [at(2 * x, 2 * y), at(2 * x + 1, 2 * y), at(2 * x, 2 * y + 1), at(2 * x + 1, 2 * y + 1)];
                let mut sum = [0.0f32; 4];
                for &t in &taps {
                    for (c, sum) in sum.iter_mut().enumerate() {
                        let v = src.data[t + c];
                        *sum += if usage == TextureUsage::Color && c < 3 { lut[v as usize] } else { v as f32 / 255.0 };
                    }
                }
                let mut avg = sum.map(|s| s / 4.0);
                match usage {
                    TextureUsage::Color => (0..3).for_each(|c| avg[c] = linear_to_srgb(avg[c])),
                    TextureUsage::Normal => renormalise(&mut avg),
                    TextureUsage::Data => {}
                }
                data.extend(avg.map(|v| (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8));
            }
        }
    }
    MipLevel { width: w as u32, height: h as u32, data }
}

/// Re-encodes the averaged normal `[0,1]^3` as a unit vector (flat if it averaged to nothing).
fn renormalise(n: &mut [f32; 4]) {
    let v = glam::Vec3::new(n[0], n[1], n[2]) * 2.0 - 1.0;
    let v = v.try_normalize().unwrap_or(glam::Vec3::Z);
    let e = v * 0.5 + 0.5;
    n[..3].copy_from_slice(&e.to_array());
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chain_runs_down_to_one_by_one_with_odd_sizes() {
        let levels = mip_chain(5, 3, 1, vec![255; 5 * 3 * 4], TextureUsage::Data);
        let sizes: Vec<(u32, u32)> = levels.iter().map(|l| (l.width, l.height)).collect();
        assert_eq!(sizes, [(5, 3), (2, 1), (1, 1)]);
        assert!(levels.iter().all(|l| l.data.len() == (l.width * l.height * 4) as usize));
        assert!(levels[2].data.iter().all(|&v| v == 255));
    }

    #[test]
    fn srgb_mips_average_in_linear_light() {
        // Black and white halves average to linear 0.5, which is sRGB ~188, not 128.
        let pixels = [[0u8, 0, 0, 255], [255, 255, 255, 255]].iter().flatten().copied().collect();
        let levels = mip_chain(2, 1, 1, pixels, TextureUsage::Color);
        assert!((186..=189).contains(&levels[1].data[0]), "{}", levels[1].data[0]);
        let data = mip_chain(2, 1, 1, vec![0, 0, 0, 255, 255, 255, 255, 255], TextureUsage::Data);
        assert_eq!(data[1].data[0], 128);
    }

    #[test]
    fn normal_mips_stay_unit_length() {
        // +X and +Z normals average to a 45-degree normal of length 1, not 0.707.
        let pixels = vec![255, 128, 128, 255, 128, 128, 255, 255];
        let levels = mip_chain(2, 1, 1, pixels, TextureUsage::Normal);
        let n = glam::Vec3::from_slice(
            &levels[1].data[..3].iter().map(|&v| v as f32 / 255.0 * 2.0 - 1.0).collect::<Vec<_>>(),
        );
        assert!((n.length() - 1.0).abs() < 0.02, "{n}");
    }

    #[test]
    fn layers_are_filtered_separately() {
        let mut pixels = vec![0u8; 2 * 2 * 4];
        pixels.extend(vec![255u8; 2 * 2 * 4]);
        let levels = mip_chain(2, 2, 2, pixels, TextureUsage::Data);
        assert_eq!(levels[1].data, [0, 0, 0, 0, 255, 255, 255, 255]);
    }
}
