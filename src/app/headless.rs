//! Headless rendering: a scene at a size and time, to pixels, with per-pass GPU timings. What
//! `piazza render`, `piazza profile` and `view` on a machine without a display run.

use crate::render::demo::demo_scene;
use crate::render::{FrameReport, Pixels, Renderer, RendererDesc};
use crate::vk::debug::ValidationCounts;
use crate::vk::{Context, ContextDesc};
use anyhow::Context as _;
use ash::vk;
use std::path::PathBuf;
use std::sync::Arc;

#[derive(Clone, Debug)]
pub struct HeadlessDesc {
    pub scene: Option<PathBuf>,
    pub size: (u32, u32),
    /// Scene time in seconds.
    pub time: f32,
    pub camera: Option<String>,
    pub validation: bool,
    pub gpu: Option<String>,
    /// Frames to render before the ones that are kept: the first includes shader compilation
    /// (on lavapipe ~100x a steady frame).
    pub warmup_frames: usize,
    /// Frames whose timings are kept (at least 1); the image is the last one.
    pub frames: usize,
}

pub struct HeadlessRender {
    pub image: Pixels,
    pub reports: Vec<FrameReport>,
    pub device_name: String,
    /// The instance's validation counts, alive after the instance is gone (its destruction
    /// messages are counted too).
    pub validation: Option<Arc<ValidationCounts>>,
}

pub fn render_headless(desc: &HeadlessDesc) -> anyhow::Result<HeadlessRender> {
    if let Some(scene) = &desc.scene {
        log::warn!(
            "{}: scene files are not read yet (the scene format lands with the scenes work); rendering the built-in demo scene",
            scene.display()
        );
    }
    if let Some(camera) = &desc.camera {
        log::warn!("--camera {camera}: the built-in demo scene has one camera; ignored");
    }
    let ctx =
        Context::new(&ContextDesc { validation: desc.validation, gpu: desc.gpu.clone(), surface_extensions: vec![] })?;
    let validation = desc.validation.then(|| ctx.instance.validation_counts());
    let device_name = ctx.device.info.name.clone();
    let (image, reports) = {
        let extent = vk::Extent2D { width: desc.size.0, height: desc.size.1 };
        let mut renderer = Renderer::new(&ctx.device, &RendererDesc { extent, frames_in_flight: 1 })?;
        let scene = demo_scene(&mut renderer, desc.time).context("building the demo scene")?;
        for _ in 0..desc.warmup_frames {
            renderer.render_and_wait(&scene)?;
        }
        let reports =
            (0..desc.frames.max(1)).map(|_| renderer.render_and_wait(&scene)).collect::<Result<Vec<_>, _>>()?;
        (renderer.read_target("output")?, reports)
    };
    drop(ctx);
    Ok(HeadlessRender { image, reports, device_name, validation })
}
