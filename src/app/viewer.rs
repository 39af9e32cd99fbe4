//! The viewer window: winit 0.30 event loop, a swapchain, and the renderer presenting into it.
//! This is the first cut (open, resize, minimise, close, timings in the title); camera controls,
//! hotkeys and the HUD come with the viewer work.

use super::headless::load_scene;
use crate::assets::Assets;
use crate::render::present::PresentTarget;
use crate::render::scene_upload::SceneGpu;
use crate::render::{Renderer, RendererDesc};
use crate::scene::Scene;
use crate::vk::debug::ValidationCounts;
use crate::vk::swapchain::{Surface, Swapchain};
use crate::vk::{Context, ContextDesc, VkResult};
use anyhow::Context as _;
use ash::vk;
use raw_window_handle::{HasDisplayHandle, HasWindowHandle};
use std::sync::Arc;
use std::time::{Duration, Instant};
use winit::application::ApplicationHandler;
use winit::event::{ElementState, KeyEvent, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{Key, NamedKey};
use winit::window::{Window, WindowId};

#[derive(Clone, Debug)]
pub struct ViewerDesc {
    pub scene: std::path::PathBuf,
    pub validation: bool,
    pub gpu: Option<String>,
    pub vsync: bool,
    /// Close after this many frames (smoke tests under Xvfb); `None` runs until closed.
    pub max_frames: Option<u64>,
}

/// Runs the viewer until the window closes (one winit event loop per process). Returns the
/// validation counts when the layer was on, read after the instance is destroyed.
pub fn run_viewer(desc: ViewerDesc) -> anyhow::Result<Option<Arc<ValidationCounts>>> {
    let event_loop = EventLoop::new().context("opening a window (is there a display?)")?;
    let mut app = ViewerApp { desc, state: None, error: None, counts: None };
    event_loop.run_app(&mut app).context("running the event loop")?;
    drop(app.state.take());
    match app.error {
        Some(e) => Err(e),
        None => Ok(app.counts),
    }
}

struct ViewerApp {
    desc: ViewerDesc,
    state: Option<ViewerState>,
    error: Option<anyhow::Error>,
    counts: Option<Arc<ValidationCounts>>,
}

/// Teardown order: renderer, swapchain, surface, context, then the window the surface used.
struct ViewerState {
    renderer: Renderer,
    swapchain: Option<Swapchain>,
    surface: Arc<Surface>,
    ctx: Context,
    window: Arc<Window>,
    scene: Scene,
    assets: Assets,
    gpu_scene: SceneGpu,
    started: Instant,
    frames: u64,
    last_title: Instant,
    needs_resize: bool,
    minimised: bool,
}

impl ViewerApp {
    fn fail(&mut self, event_loop: &ActiveEventLoop, e: anyhow::Error) {
        self.error = Some(e);
        self.state = None;
        event_loop.exit();
    }
}

impl ApplicationHandler for ViewerApp {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.state.is_some() {
            return;
        }
        match ViewerState::new(event_loop, &self.desc) {
            Ok(state) => {
                self.counts = self.desc.validation.then(|| state.ctx.instance.validation_counts());
                self.state = Some(state);
            }
            Err(e) => self.fail(event_loop, e),
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(state) = self.state.as_mut() else { return };
        match event {
            WindowEvent::CloseRequested
            | WindowEvent::KeyboardInput {
                event: KeyEvent { logical_key: Key::Named(NamedKey::Escape), state: ElementState::Pressed, .. },
                ..
            } => {
                self.state = None;
                event_loop.exit();
            }
            WindowEvent::Resized(size) => {
                state.minimised = size.width == 0 || size.height == 0;
                state.needs_resize = true;
            }
            WindowEvent::RedrawRequested => {
                if state.minimised {
                    return; // nothing to draw into; no redraw is requested until it returns
                }
                match state.draw() {
                    Ok(()) => {}
                    Err(e) => return self.fail(event_loop, e.into()),
                }
                if self.desc.max_frames.is_some_and(|n| state.frames >= n) {
                    self.state = None;
                    event_loop.exit();
                }
            }
            _ => {}
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        match &self.state {
            Some(state) if !state.minimised => {
                event_loop.set_control_flow(ControlFlow::Poll);
                state.window.request_redraw();
            }
            // Minimised: sleep until the next event instead of spinning.
            _ => event_loop.set_control_flow(ControlFlow::Wait),
        }
    }
}

impl ViewerState {
    fn new(event_loop: &ActiveEventLoop, desc: &ViewerDesc) -> anyhow::Result<ViewerState> {
        let (scene, assets) = load_scene(&desc.scene, None, 0.0)?;
        let attributes = Window::default_attributes()
            .with_title("piazza")
            .with_inner_size(winit::dpi::LogicalSize::new(1280.0, 720.0));
        let window = Arc::new(event_loop.create_window(attributes).context("creating the window")?);
        let display = event_loop.display_handle().context("display handle")?.as_raw();
        let surface_extensions = ash_window::enumerate_required_extensions(display)
            .context("surface extensions")?
            .iter()
            // SAFETY: ash-window returns pointers to static extension-name strings.
            .map(|&p| unsafe { std::ffi::CStr::from_ptr(p) })
            .collect();
        let ctx =
            Context::new(&ContextDesc { validation: desc.validation, gpu: desc.gpu.clone(), surface_extensions })?;
        let handle = window.window_handle().context("window handle")?.as_raw();
        let surface = Surface::new(&ctx.instance, display, handle)?;
        let size = window.inner_size();
        let extent = vk::Extent2D { width: size.width.max(1), height: size.height.max(1) };
        let swapchain = Swapchain::new(&ctx.device, &surface, extent, desc.vsync, None)?;
        let renderer_desc = RendererDesc {
            extent: swapchain.extent,
            frames_in_flight: 2,
            pipeline_cache: crate::vk::pipeline_cache::default_cache_path(),
        };
        let mut renderer = Renderer::new(&ctx.device, &renderer_desc)?;
        let gpu_scene = SceneGpu::upload(&mut renderer, &assets, &scene)?;
        let now = Instant::now();
        Ok(ViewerState {
            renderer,
            swapchain: Some(swapchain),
            surface,
            ctx,
            window,
            scene,
            assets,
            gpu_scene,
            started: now,
            frames: 0,
            last_title: now,
            needs_resize: false,
            minimised: false,
        })
    }

    /// Recreates the swapchain and, with it, every screen-sized target.
    fn recreate(&mut self) -> VkResult<()> {
        let size = self.window.inner_size();
        let extent = vk::Extent2D { width: size.width.max(1), height: size.height.max(1) };
        let old = self.swapchain.take();
        let swapchain = Swapchain::new(
            &self.ctx.device,
            &self.surface,
            extent,
            old.as_ref().is_some_and(|s| s.present_mode == vk::PresentModeKHR::FIFO),
            old,
        )?;
        self.renderer.resize(swapchain.extent)?;
        self.swapchain = Some(swapchain);
        self.needs_resize = false;
        Ok(())
    }

    fn draw(&mut self) -> VkResult<()> {
        if self.needs_resize || self.swapchain.is_none() {
            self.recreate()?;
        }
        self.scene.advance_to(self.started.elapsed().as_secs_f64());
        let scene = self.gpu_scene.frame(&self.scene, &self.assets);
        let acquire = self.renderer.begin_frame()?;
        let Some(swapchain) = self.swapchain.as_ref() else { return Ok(()) };
        let Some(index) = swapchain.acquire(acquire)? else {
            self.needs_resize = true;
            return Ok(());
        };
        let target = PresentTarget {
            image: swapchain.images[index as usize],
            extent: swapchain.extent,
            render_finished: swapchain.render_finished[index as usize].raw,
        };
        self.renderer.render_and_present(&scene, target)?;
        if !swapchain.present(index)? {
            self.needs_resize = true;
        }
        self.frames += 1;
        if self.last_title.elapsed() > Duration::from_millis(500) {
            self.last_title = Instant::now();
            let gpu: f64 = self.renderer.last_report().passes.iter().filter(|p| p.depth == 0).map(|p| p.ms).sum();
            self.window.set_title(&format!("piazza - GPU {gpu:.2} ms - {}", self.ctx.device.info.name));
        }
        Ok(())
    }
}
