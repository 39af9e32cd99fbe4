//! The viewer window: the winit 0.30 event loop. Window events (and input-script events, which
//! take the same paths) become input, actions and frames of the [`Session`]; a minimised window
//! sleeps in the event loop instead of spinning.

use super::keymap::{Button, Key};
use super::screenshot::ShotTarget;
use super::script::{parse_line, parse_script, ScriptEvent, ScriptLine, ScriptPlayer};
use super::session::Session;
use crate::vk::debug::ValidationCounts;
use anyhow::Context as _;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop, EventLoopProxy};
use winit::keyboard::{Key as WinitKey, NamedKey};
use winit::window::WindowId;

/// Pixels of a touchpad's scroll that count as one wheel step.
const PIXELS_PER_WHEEL_STEP: f32 = 40.0;

/// How many due shadow cascades the viewer re-renders a frame (`--shadow-budget`; see
/// `Renderer::set_shadow_budget`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShadowBudget {
    /// [`CPU_DEVICE_SHADOW_BUDGET`](super::session::CPU_DEVICE_SHADOW_BUDGET) on a CPU device,
    /// every one on a GPU.
    DeviceDefault,
    All,
    Cascades(u32),
}

#[derive(Clone, Debug)]
pub struct ViewerDesc {
    pub scene: PathBuf,
    pub validation: bool,
    pub gpu: Option<String>,
    pub vsync: bool,
    /// Initial window size in pixels.
    pub size: (u32, u32),
    /// Camera to start from (default: the scene's first).
    pub camera: Option<String>,
    /// KHR_materials_variants variant to start with (`--variant`; `None`: as the scene says).
    pub variant: Option<String>,
    /// Scene time to start at, seconds.
    pub time: f64,
    /// Start with scene time paused.
    pub paused: bool,
    /// Close after this many frames (tests under Xvfb); `None` runs until closed.
    pub max_frames: Option<u64>,
    /// Timed input events (see `script.rs`); `-` reads them from stdin as they arrive.
    pub input_script: Option<PathBuf>,
    /// Write a screenshot after this many frames...
    pub screenshot_at: Option<u64>,
    /// ...to this path (default: a timestamped name in the current folder).
    pub screenshot_path: Option<PathBuf>,
    /// The GLSL folder shader hot reload watches; `None`: no shader hot reload.
    pub shaders: Option<PathBuf>,
    /// Where frustum culling runs at start (the culling toggle switches it off and back).
    pub culling: crate::render::gpu_cull::CullingMode,
    /// Occlusion culling with GPU culling (`--occlusion`; on by default).
    pub occlusion: bool,
    /// Shadow maps kept while their view and casters stay still (`--shadow-cache`; on by default).
    pub shadow_cache: bool,
    /// Due shadow cascades re-rendered a frame (`--shadow-budget`).
    pub shadow_budget: ShadowBudget,
    /// The render size as a fraction of the output size (with TAA; 1 = native); where dynamic
    /// resolution is on, the scale it starts from.
    pub render_scale: f32,
    /// How the viewer anti-aliases (`--aa`; TAA by default, over the scene's FXAA); `None`: as
    /// the scene file says (`--aa scene`, what `render` draws).
    pub anti_aliasing: Option<crate::scene::AntiAliasing>,
    /// Dynamic resolution's frame rate (`--target-fps`): `None` picks one for the device (a CPU
    /// device such as lavapipe gets [`super::dynamic_resolution::CPU_DEVICE_TARGET_FPS`], a GPU
    /// none); `Some(0.0)` turns it off.
    pub target_fps: Option<f64>,
    /// Who filters textures anisotropically (`--anisotropy`).
    pub anisotropic_filter: crate::render::anisotropy::AnisotropicFilter,
}

impl ViewerDesc {
    /// The viewer on `scene` with every option at its default.
    pub fn new(scene: PathBuf) -> ViewerDesc {
        ViewerDesc {
            scene,
            validation: false,
            gpu: None,
            vsync: true,
            size: (1280, 720),
            camera: None,
            variant: None,
            time: 0.0,
            paused: false,
            max_frames: None,
            input_script: None,
            screenshot_at: None,
            screenshot_path: None,
            shaders: crate::shaders::reload::checkout_dir(),
            culling: crate::render::gpu_cull::CullingMode::Gpu,
            occlusion: true,
            shadow_cache: true,
            shadow_budget: ShadowBudget::DeviceDefault,
            render_scale: 1.0,
            anti_aliasing: Some(crate::scene::AntiAliasing::Taa),
            target_fps: None,
            anisotropic_filter: crate::render::anisotropy::AnisotropicFilter::Auto,
        }
    }
}

/// Wakes the event loop when a script line arrives on stdin.
#[derive(Debug)]
struct ScriptArrived(ScriptLine);

/// Runs the viewer until the window closes (one winit event loop per process). Returns the
/// validation counts when the layer was on, read after the instance is destroyed.
pub fn run_viewer(desc: ViewerDesc) -> anyhow::Result<Option<Arc<ValidationCounts>>> {
    let event_loop =
        EventLoop::<ScriptArrived>::with_user_event().build().context("opening a window (is there a display?)")?;
    let script = match &desc.input_script {
        Some(path) if path.as_os_str() == "-" => {
            read_script_from_stdin(event_loop.create_proxy());
            ScriptPlayer::default()
        }
        Some(path) => {
            let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
            ScriptPlayer::new(parse_script(&text, &path.display().to_string()).map_err(anyhow::Error::msg)?)
        }
        None => ScriptPlayer::default(),
    };
    let mut app = ViewerApp { desc, session: None, error: None, counts: None, script, cursor: None };
    event_loop.run_app(&mut app).context("running the event loop")?;
    drop(app.session.take());
    match app.error {
        Some(e) => Err(e),
        None => Ok(app.counts),
    }
}

/// Parses stdin line by line on a thread and hands each event to the event loop.
fn read_script_from_stdin(proxy: EventLoopProxy<ScriptArrived>) {
    std::thread::spawn(move || {
        for (i, line) in std::io::stdin().lines().map_while(Result::ok).enumerate() {
            match parse_line(&line) {
                Ok(Some(parsed)) => {
                    if proxy.send_event(ScriptArrived(parsed)).is_err() {
                        return; // the event loop has ended
                    }
                }
                Ok(None) => {}
                Err(e) => eprintln!("stdin:{}: {e}", i + 1),
            }
        }
    });
}

struct ViewerApp {
    desc: ViewerDesc,
    session: Option<Session>,
    error: Option<anyhow::Error>,
    counts: Option<Arc<ValidationCounts>>,
    script: ScriptPlayer,
    /// Last cursor position, to turn positions into motion.
    cursor: Option<(f64, f64)>,
}

impl ViewerApp {
    fn fail(&mut self, event_loop: &ActiveEventLoop, e: anyhow::Error) {
        self.error = Some(e);
        self.quit(event_loop);
    }

    fn quit(&mut self, event_loop: &ActiveEventLoop) {
        if let Some(line) = self.session.as_ref().and_then(|s| s.dynamic_resolution_summary()) {
            println!("{line}");
        }
        self.session = None;
        event_loop.exit();
    }

    fn key(&mut self, event_loop: &ActiveEventLoop, key: Key, pressed: bool, repeat: bool) {
        let Some(session) = self.session.as_mut() else { return };
        if let Some(action) = session.input.key(key, pressed, repeat) {
            if !session.act(action) {
                self.quit(event_loop);
            }
        }
    }

    /// Fires every script event that is due, through the same paths as real input.
    fn run_script(&mut self, event_loop: &ActiveEventLoop) {
        loop {
            let Some(frames) = self.session.as_ref().map(|s| s.frames) else { return };
            let Some(event) = self.script.next_due(frames, Instant::now()) else { return };
            let Some(session) = self.session.as_mut() else { return };
            // While a panel widget has the keyboard focus, keys (but F1) go to egui instead.
            let to_panel = |s: &Session, key: Key| key != Key::F(1) && s.workbench.wants_keyboard();
            match event {
                ScriptEvent::Key { key, pressed: Some(p) } if to_panel(session, key) => {
                    session.workbench.script_key(key, p)
                }
                ScriptEvent::Key { key, pressed: None } if to_panel(session, key) => {
                    session.workbench.script_key(key, true);
                    session.workbench.script_key(key, false);
                }
                ScriptEvent::Key { key, pressed: Some(p) } => self.key(event_loop, key, p, false),
                ScriptEvent::Key { key, pressed: None } => {
                    self.key(event_loop, key, true, false);
                    self.key(event_loop, key, false, false);
                }
                ScriptEvent::Button { button, pressed } => {
                    let over_panel = session.workbench.wants_pointer();
                    if session.workbench.visible && button == Button::Left {
                        session.workbench.script_button(pressed);
                    }
                    if !over_panel || !pressed {
                        session.input.button(button, pressed);
                    }
                    if !over_panel && button == Button::Left && session.workbench.visible {
                        if let Some(at) = session.workbench.image_button(pressed) {
                            session.image_click(at);
                        }
                    }
                }
                ScriptEvent::MouseMove(dx, dy) => session.input.motion(glam::Vec2::new(dx, dy)),
                ScriptEvent::MouseAt(x, y) => {
                    if let Some((px, py)) = session.workbench.pointer() {
                        session.input.motion(glam::Vec2::new(x - px, y - py));
                    }
                    session.workbench.script_pointer(x, y);
                }
                // Over the panel the wheel scrolls it (as a real wheel does), else it zooms.
                ScriptEvent::Wheel(steps) if session.workbench.wants_pointer() => session.workbench.script_wheel(steps),
                ScriptEvent::Wheel(steps) => session.input.wheel(steps),
                ScriptEvent::Resize(0, _) | ScriptEvent::Resize(_, 0) => {
                    // Xvfb has no window manager to minimise with: deliver what a minimise
                    // delivers on other systems, a 0x0 size.
                    session.resized(0, 0);
                    println!("script: minimised (simulated 0x0) at frame {}", session.frames);
                }
                ScriptEvent::Resize(w, h) => {
                    if session.minimised {
                        // Restore first (the real window never changed size), then resize.
                        let size = session.window.inner_size();
                        session.resized(size.width, size.height);
                    }
                    let _ = session.window.request_inner_size(winit::dpi::PhysicalSize::new(w, h));
                }
                ScriptEvent::Screenshot(path) => session.request_screenshot(ShotTarget::Path(path)),
                ScriptEvent::Capture => session.request_capture(),
                ScriptEvent::Fault(point) => session.inject_fault(point),
                ScriptEvent::Drop(path) => session.open(&path),
                ScriptEvent::Variant(name) => session.choose_variant(&name),
                ScriptEvent::Quit => self.quit(event_loop),
            }
        }
    }
}

impl ApplicationHandler<ScriptArrived> for ViewerApp {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.session.is_some() {
            return;
        }
        match Session::new(event_loop, &self.desc) {
            Ok(session) => {
                self.counts = self.desc.validation.then(|| session.ctx.instance.validation_counts());
                self.session = Some(session);
            }
            Err(e) => self.fail(event_loop, e),
        }
    }

    fn user_event(&mut self, event_loop: &ActiveEventLoop, event: ScriptArrived) {
        self.script.push(event.0);
        self.run_script(event_loop);
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(session) = self.session.as_mut() else { return };
        let window = session.window.clone();
        if session.workbench.on_window_event(&window, &event) {
            return; // the panel's (a press on it, a key for its focused widget)
        }
        match event {
            WindowEvent::CloseRequested => self.quit(event_loop),
            WindowEvent::KeyboardInput { event, .. } => {
                if let Some(key) = key_of(&event.logical_key) {
                    self.key(event_loop, key, event.state == ElementState::Pressed, event.repeat);
                }
            }
            WindowEvent::ModifiersChanged(m) => session.input.set_shift(m.state().shift_key()),
            WindowEvent::Focused(false) => session.input.release_all(),
            WindowEvent::MouseInput { state, button, .. } => {
                let button = match button {
                    MouseButton::Left => Button::Left,
                    MouseButton::Middle => Button::Middle,
                    MouseButton::Right => Button::Right,
                    _ => return,
                };
                let pressed = state == ElementState::Pressed;
                session.input.button(button, pressed);
                if button == Button::Left && session.workbench.visible {
                    if let Some(at) = session.workbench.image_button(pressed) {
                        session.image_click(at);
                    }
                }
            }
            WindowEvent::CursorMoved { position, .. } => {
                if let Some((x, y)) = self.cursor.replace((position.x, position.y)) {
                    session.input.motion(glam::Vec2::new((position.x - x) as f32, (position.y - y) as f32));
                }
            }
            WindowEvent::CursorLeft { .. } => self.cursor = None,
            WindowEvent::MouseWheel { delta, .. } => session.input.wheel(match delta {
                MouseScrollDelta::LineDelta(_, y) => y,
                MouseScrollDelta::PixelDelta(p) => p.y as f32 / PIXELS_PER_WHEEL_STEP,
            }),
            WindowEvent::Resized(size) => session.resized(size.width, size.height),
            // A scene or model file dropped on the window opens in place of the scene.
            WindowEvent::DroppedFile(path) => session.open(&path),
            WindowEvent::RedrawRequested => {
                if session.minimised {
                    return; // nothing to draw into; no redraw is requested until it returns
                }
                if let Err(e) = session.draw() {
                    return self.fail(event_loop, e);
                }
                if self.desc.max_frames.is_some_and(|n| session.frames >= n) {
                    self.quit(event_loop);
                }
            }
            _ => {}
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        self.run_script(event_loop);
        match self.session.as_mut() {
            Some(session) if !session.minimised => {
                session.poll_files();
                event_loop.set_control_flow(ControlFlow::Poll);
                session.window.request_redraw();
            }
            // Minimised: sleep until the next event (or the script's next timed event) instead
            // of spinning.
            _ => event_loop.set_control_flow(match self.script.deadline() {
                Some(deadline) => ControlFlow::WaitUntil(deadline),
                None => ControlFlow::Wait,
            }),
        }
    }
}

/// The viewer's name for a winit key (letters by the character they type, lower case).
fn key_of(key: &WinitKey) -> Option<Key> {
    match key {
        WinitKey::Character(s) => {
            let mut chars = s.chars().flat_map(char::to_lowercase);
            match (chars.next(), chars.next()) {
                (Some(c), None) => Some(Key::Char(c)),
                _ => None,
            }
        }
        WinitKey::Named(named) => match named {
            NamedKey::Tab => Some(Key::Tab),
            NamedKey::Space => Some(Key::Space),
            NamedKey::Escape => Some(Key::Escape),
            NamedKey::Shift => Some(Key::Shift),
            NamedKey::Enter => Some(Key::Enter),
            NamedKey::ArrowLeft => Some(Key::Left),
            NamedKey::ArrowRight => Some(Key::Right),
            NamedKey::ArrowUp => Some(Key::Up),
            NamedKey::ArrowDown => Some(Key::Down),
            NamedKey::F1 => Some(Key::F(1)),
            NamedKey::F5 => Some(Key::F(5)),
            NamedKey::F11 => Some(Key::F(11)),
            NamedKey::F12 => Some(Key::F(12)),
            _ => None,
        },
        _ => None,
    }
}
