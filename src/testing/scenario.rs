//! A Render-Fidelity scenario rendered as its references are made: supersampled, then shrunk
//! with Lanczos3 on premultiplied alpha (`scripts/fidelity.py`), for the tests that score
//! piazza against the Sample Renderer's images.

use super::GpuTest;
use crate::app::scenario;
use crate::assets::Assets;
use crate::compare::{resize::resize_premultiplied, RgbaImage};
use crate::render::scene_upload::SceneGpu;
use crate::scene::scenario::Scenario;
use crate::scene::Scene;

/// `scene` framed by `scenario` at `width` x `height`, rendered `supersample` times larger on
/// `gpu` and shrunk to that size; sRGB RGBA, alpha the coverage.
pub fn render_scenario(
    gpu: &GpuTest,
    scenario: &Scenario,
    scene: &Scene,
    assets: &Assets,
    (width, height): (u32, u32),
    supersample: u32,
) -> RgbaImage {
    let (big_w, big_h) = (width * supersample, height * supersample);
    let mut frame = gpu.render(big_w, big_h, |renderer| {
        let uploaded = SceneGpu::upload(renderer, assets, scene)?;
        let mut frame = uploaded.frame(scene, assets);
        scenario::apply(scenario, scene, assets, (big_w, big_h), &mut frame);
        Ok(frame)
    });
    let pixels = frame.pixels("output");
    let big = RgbaImage::new(pixels.width, pixels.height, pixels.to_srgb8()).expect("a whole RGBA image");
    resize_premultiplied(&big, width, height)
}
