//! `GpuTest`: one Vulkan instance with validation per test, GPU tests one at a time, and a
//! failure on any validation error that the test did not expect.

use super::pixels::LinearImage;
use crate::render::targets::TARGET_NAMES;
use crate::render::{FrameReport, Pixels, RenderScene, Renderer, RendererDesc};
use crate::vk::debug::ValidationCounts;
use crate::vk::{Context, ContextDesc, VkResult};
use std::mem::ManuallyDrop;
use std::sync::{Arc, Mutex, MutexGuard};

/// Serialises GPU tests inside one test binary (cargo runs test binaries one after another).
static GPU: Mutex<()> = Mutex::new(());

/// The device golden images were blessed on (a part of its name, as `--gpu` takes it).
pub const GOLDEN_DEVICE: &str = "llvmpipe";
/// lavapipe's vector width when the goldens were blessed (it changes how floats round).
pub const GOLDEN_VECTOR_WIDTH: (&str, &str) = ("LP_NATIVE_VECTOR_WIDTH", "256");

pub struct GpuTest {
    /// Destroyed in `drop` before the last validation check, so objects left undestroyed at
    /// `vkDestroyDevice` fail the test too; before the lock is released (fields drop in order).
    pub ctx: ManuallyDrop<Context>,
    counts: Arc<ValidationCounts>,
    expected_errors: u32,
    _lock: MutexGuard<'static, ()>,
}

impl GpuTest {
    /// A validated instance and device, or a failed test saying what to install.
    #[allow(clippy::new_without_default, reason = "creating a device that panics without one is no default")]
    pub fn new() -> GpuTest {
        match GpuTest::try_new() {
            Ok(t) => t,
            Err(e) => panic!("GPU tests need a Vulkan 1.3 device and the Khronos validation layer:\n{e}"),
        }
    }

    pub fn try_new() -> VkResult<GpuTest> {
        GpuTest::on(std::env::var("PIAZZA_GPU").ok())
    }

    /// For golden-image comparisons: the device the goldens were blessed on, lavapipe (Mesa's
    /// CPU driver), whatever else the machine has, at the pinned vector width. Behaviour tests
    /// use [`GpuTest::new`] (the default device, or `PIAZZA_GPU`) and tolerances that hold on
    /// any conformant driver; a golden only holds where it was blessed. Fails, saying what to
    /// install, where lavapipe is absent.
    pub fn for_goldens() -> GpuTest {
        if std::env::var(GOLDEN_VECTOR_WIDTH.0).ok().as_deref() != Some(GOLDEN_VECTOR_WIDTH.1) {
            panic!(
                "golden images are compared on lavapipe with {}={} (the Makefile sets it; so does `make test`)",
                GOLDEN_VECTOR_WIDTH.0, GOLDEN_VECTOR_WIDTH.1
            );
        }
        match GpuTest::on(Some(GOLDEN_DEVICE.to_string())) {
            Ok(t) => t,
            Err(e) => panic!(
                "golden images are compared on lavapipe, the device they were blessed on; install \
                 Mesa's CPU driver (Debian: mesa-vulkan-drivers, or scripts/setup.sh):\n{e}"
            ),
        }
    }

    /// Like [`GpuTest::new`], using the device at Vulkan `max_api` at most: `API_VERSION_1_2`
    /// runs the 1.3 parts through their extensions on a 1.3 driver.
    pub fn at_api(max_api: u32) -> GpuTest {
        match GpuTest::on_device(std::env::var("PIAZZA_GPU").ok(), Some(max_api)) {
            Ok(t) => t,
            Err(e) => panic!("GPU tests need a Vulkan device and the Khronos validation layer:\n{e}"),
        }
    }

    fn on(gpu: Option<String>) -> VkResult<GpuTest> {
        GpuTest::on_device(gpu, None)
    }

    fn on_device(gpu: Option<String>, max_api: Option<u32>) -> VkResult<GpuTest> {
        let lock = GPU.lock().unwrap_or_else(|e| e.into_inner());
        let ctx = Context::new(&ContextDesc { validation: true, gpu, surface_extensions: vec![], max_api })?;
        let counts = ctx.instance.validation_counts();
        Ok(GpuTest { ctx: ManuallyDrop::new(ctx), counts, expected_errors: 0, _lock: lock })
    }

    pub fn validation(&self) -> &ValidationCounts {
        &self.counts
    }

    /// Renders the scene `build` makes at `width` x `height`: one warm-up frame, then the
    /// measured one.
    pub fn render(
        &self,
        width: u32,
        height: u32,
        build: impl FnOnce(&mut Renderer) -> VkResult<RenderScene>,
    ) -> Rendered {
        self.render_with(&RendererDesc::headless(width, height), build)
    }

    /// Like [`GpuTest::render`], with a renderer made from `desc`.
    pub fn render_with(
        &self,
        desc: &RendererDesc,
        build: impl FnOnce(&mut Renderer) -> VkResult<RenderScene>,
    ) -> Rendered {
        let attempt = || -> VkResult<Rendered> {
            let mut renderer = Renderer::new(&self.ctx.device, desc)?;
            // Tests read targets back after the frame, so these are kept (no later pass's
            // target shares their memory); the rest still share theirs. tests/gpu_aliasing.rs
            // renders with nothing kept.
            for name in TARGET_NAMES.iter().chain(&["ldr_a"]) {
                renderer.keep_target(name)?;
            }
            let scene = build(&mut renderer)?;
            renderer.render_and_wait(&scene)?;
            let report = renderer.render_and_wait(&scene)?;
            Ok(Rendered { renderer, scene, report })
        };
        let rendered = attempt().unwrap_or_else(|e| panic!("rendering failed: {e}"));
        self.assert_no_validation_errors();
        rendered
    }

    /// Fails the test if the validation layer has reported an error it did not expect.
    pub fn assert_no_validation_errors(&self) {
        let errors = self.counts.errors();
        assert!(
            errors <= self.expected_errors,
            "{} unexpected validation error(s):\n{}",
            errors - self.expected_errors,
            self.counts.error_report()
        );
    }

    /// Asserts that the layer has reported an error whose id contains `id` since the last
    /// expected one, and accepts every error so far as expected.
    pub fn expect_validation_error(&mut self, id: &str) {
        let messages = self.counts.messages();
        let seen = messages
            .iter()
            .filter(|m| m.severity.contains(ash::vk::DebugUtilsMessageSeverityFlagsEXT::ERROR))
            .skip(self.expected_errors as usize)
            .any(|m| m.id.contains(id) || m.text.contains(id));
        assert!(seen, "expected a validation error {id:?}; the layer reported:\n{}", self.counts.error_report());
        self.expected_errors = self.counts.errors();
    }
}

impl Drop for GpuTest {
    fn drop(&mut self) {
        // SAFETY: `ctx` is not used again; this is its only drop.
        unsafe { ManuallyDrop::drop(&mut self.ctx) };
        if !std::thread::panicking() {
            self.assert_no_validation_errors();
        }
    }
}

/// A rendered frame: the renderer (to read any target), the scene and the frame's timings.
pub struct Rendered {
    pub renderer: Renderer,
    pub scene: RenderScene,
    pub report: FrameReport,
}

impl Rendered {
    pub fn pixels(&mut self, target: &str) -> Pixels {
        self.renderer.read_target(target).unwrap_or_else(|e| panic!("reading back {target}: {e}"))
    }

    /// Writes a target as a PNG (for looking at what a test saw).
    pub fn save_png(&mut self, target: &str, path: &std::path::Path) {
        let p = self.pixels(target);
        let rgba = p.to_srgb8();
        if let Err(e) = image::save_buffer_with_format(
            path,
            &rgba,
            p.width,
            p.height,
            image::ExtendedColorType::Rgba8,
            image::ImageFormat::Png,
        ) {
            eprintln!("{}: {e}", path.display());
        }
    }

    /// A target in linear light (sRGB decoded).
    pub fn linear(&mut self, target: &str) -> LinearImage {
        LinearImage::from(&self.pixels(target))
    }

    /// Where the world point `p` lands on screen, in pixels from the top-left.
    pub fn project(&self, p: glam::Vec3) -> (f32, f32) {
        let e = self.renderer.extent();
        let clip = self.scene.camera.view_projection(e.width as f32 / e.height as f32) * p.extend(1.0);
        let ndc = clip.truncate() / clip.w;
        ((ndc.x * 0.5 + 0.5) * e.width as f32, (0.5 - ndc.y * 0.5) * e.height as f32)
    }
}
