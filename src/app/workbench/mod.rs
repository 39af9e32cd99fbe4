//! The workbench: an egui panel over the viewer (F1) with every pass's GPU time and a frame-time
//! graph, the live parameters of the passes, a pixel probe and the scene's objects. It is egui
//! fed by `egui-winit` (window events) or by the input scripts (the same events built by hand),
//! drawn by the renderer's `panel` pass. Hidden, it runs nothing and records no pass.
//!
//! Input: pointer events go to egui when the pointer is over the panel or egui is dragging, and
//! to the camera otherwise. Keys go to egui only while one of its widgets has the keyboard focus
//! (so a slider being adjusted or a field being typed in never moves the camera); F1 opens the
//! panel with the focus on its first widget, Tab and Shift+Tab move it, the arrow keys change
//! values, Esc gives the keyboard back to the viewer (Tab switches the controller again).

mod animation_view;
mod graph_view;
mod headless_panel;
mod layout;
mod params;
mod passes;
mod probe_view;
mod save;
mod scene_view;
mod split_view;
#[cfg(test)]
mod test_ui;
mod variants_view;

pub use headless_panel::HeadlessPanel;
pub use layout::{layout, PanelInputs};
pub use params::{Params, Settings};
pub use passes::PassHistory;
pub use probe_view::{Probe, ProbeReading};
pub use scene_view::{pick, SceneSelection};
pub use split_view::{AbSplit, Side};

use crate::render::panel::PanelFrame;
use std::time::Instant;
use winit::event::WindowEvent;
use winit::window::Window;

/// The panel's width in points (physical pixels times the window's scale factor).
pub const PANEL_WIDTH: f32 = 260.0;

/// What the panel edits and shows, kept across frames (and across egui contexts: a scene
/// reload makes a new renderer, which needs egui's textures again, so a new context).
pub struct WorkbenchState {
    pub params: Params,
    pub history: PassHistory,
    pub probe: Probe,
    pub selection: SceneSelection,
    pub split: AbSplit,
    /// What the last save wrote (or why it failed).
    pub saved: Option<String>,
    /// A file was saved this frame (the scene watcher must not take it for an edit).
    pub just_saved: Option<std::path::PathBuf>,
    /// CPU milliseconds the panel's last frame took (egui's layout and tessellation).
    pub cpu_ms: f64,
    /// The first widget takes the keyboard focus this frame (F1 just opened the panel).
    pub focus_first: bool,
}

impl Default for WorkbenchState {
    /// Nothing edited, probed or selected; the split off.
    fn default() -> Self {
        WorkbenchState {
            params: Params::default(),
            history: PassHistory::default(),
            probe: Probe::default(),
            selection: SceneSelection::default(),
            split: AbSplit::default(),
            saved: None,
            just_saved: None,
            cpu_ms: 0.0,
            focus_first: false,
        }
    }
}

pub struct Workbench {
    ctx: egui::Context,
    winit: egui_winit::State,
    pub visible: bool,
    /// Focus the first widget on the next frame (F1 just opened the panel).
    focus_first: bool,
    /// The pointer in physical pixels, wherever it came from (window or script).
    pointer: Option<(f32, f32)>,
    /// Where the left button went down over the image (a click, when it comes up near it).
    press: Option<(f32, f32)>,
    /// Whether the window has the keyboard focus, once winit has said (egui ignores keys while
    /// it thinks not). Under Xvfb there is no window manager to give it: taken as focused.
    window_focused: Option<bool>,
    /// Shift as input scripts hold it (for Shift+Tab).
    script_shift: bool,
    /// Under an input script, egui's clock: seconds of panel frames at 1/60 s each (see
    /// [`Workbench::use_frame_clock`]); `None`: the wall clock, as egui-winit gives it.
    frame_clock: Option<f64>,
    pub state: WorkbenchState,
}

/// egui's time step per panel frame under an input script (the scene's fixed step).
const SCRIPT_FRAME_SECONDS: f64 = 1.0 / 60.0;

impl Workbench {
    pub fn new(window: &Window) -> Workbench {
        let ctx = egui::Context::default();
        let winit = new_winit_state(&ctx, window);
        Workbench {
            ctx,
            winit,
            visible: false,
            focus_first: false,
            pointer: None,
            press: None,
            script_shift: false,
            window_focused: None,
            frame_clock: None,
            state: WorkbenchState::default(),
        }
    }

    /// Input scripts count in frames, so egui must too: egui decides what a press and release
    /// are (a click only if released within 0.8 s, a double click within 0.3 s, a drag once held
    /// that long) by its clock, and on a loaded machine a few frames take seconds, so a scripted
    /// click on a checkbox became a long press, the checkbox stayed off and the drag meant for
    /// its split line turned the camera. With this, every panel frame advances egui by 1/60 s,
    /// whatever the wall clock did.
    pub fn use_frame_clock(&mut self) {
        self.frame_clock = Some(0.0);
    }

    /// The renderer was replaced (scene reload): egui must send its textures again.
    pub fn renderer_replaced(&mut self, window: &Window) {
        self.ctx = egui::Context::default();
        self.winit = new_winit_state(&self.ctx, window);
    }

    /// F1: shows (with the keyboard focus on the first widget) or hides the panel.
    pub fn toggle(&mut self) -> bool {
        self.visible = !self.visible;
        self.focus_first = self.visible;
        self.window_focused = Some(true); // F1 was just pressed in it
        if !self.visible {
            self.ctx.memory_mut(|m| m.stop_text_input());
        }
        self.visible
    }

    /// Whether egui has the keyboard (a widget of the visible panel has the focus).
    pub fn wants_keyboard(&self) -> bool {
        self.visible && self.ctx.wants_keyboard_input()
    }

    /// Whether the pointer belongs to egui (over the panel, or dragging one of its widgets).
    pub fn wants_pointer(&self) -> bool {
        self.visible && (self.ctx.wants_pointer_input() || self.over_panel())
    }

    fn over_panel(&self) -> bool {
        let ppp = self.ctx.pixels_per_point();
        let screen = self.ctx.screen_rect();
        self.pointer.is_some_and(|(x, _)| x / ppp >= screen.max.x - PANEL_WIDTH - 8.0)
    }

    /// The pointer in physical pixels, wherever it is.
    pub fn pointer(&self) -> Option<(f32, f32)> {
        self.pointer
    }

    /// The pointer in physical pixels over the image (not over the panel), if any.
    pub fn pointer_over_image(&self) -> Option<(f32, f32)> {
        self.pointer.filter(|_| !self.wants_pointer())
    }

    /// A window event; returns true when egui took it (the viewer must not act on it).
    pub fn on_window_event(&mut self, window: &Window, event: &WindowEvent) -> bool {
        match event {
            WindowEvent::CursorMoved { position, .. } => self.pointer = Some((position.x as f32, position.y as f32)),
            WindowEvent::CursorLeft { .. } => self.pointer = None,
            WindowEvent::Focused(focused) => self.window_focused = Some(*focused),
            // Keys arrive only at a window with the keyboard focus, whatever was said before.
            WindowEvent::KeyboardInput { .. } => self.window_focused = Some(true),
            _ => {}
        }
        if !self.visible {
            return false;
        }
        match event {
            WindowEvent::KeyboardInput { event: key, .. } => {
                let f1 = key.logical_key == winit::keyboard::Key::Named(winit::keyboard::NamedKey::F1);
                if f1 || !self.ctx.wants_keyboard_input() {
                    return false;
                }
                let _ = self.winit.on_window_event(window, event);
                true
            }
            WindowEvent::MouseInput { state, .. } => {
                let wants = self.wants_pointer();
                let _ = self.winit.on_window_event(window, event);
                // Releases reach the camera too, so a drag that began on the image ends.
                wants && *state == winit::event::ElementState::Pressed
            }
            WindowEvent::MouseWheel { .. } => {
                let wants = self.wants_pointer();
                let _ = self.winit.on_window_event(window, event);
                wants
            }
            _ => {
                let _ = self.winit.on_window_event(window, event);
                false
            }
        }
    }

    /// An input-script event for egui (scripts cannot make winit events): queued for the next
    /// panel frame.
    pub fn push_event(&mut self, event: egui::Event) {
        // A script types into the window as if it had the focus (Xvfb has no window manager
        // to give it one, and winit may report it unfocused).
        self.window_focused = Some(true);
        self.winit.egui_input_mut().events.push(event);
    }

    /// A script's key for egui (when it has the keyboard): the key, and the character it types.
    pub fn script_key(&mut self, key: crate::app::keymap::Key, pressed: bool) {
        if key == crate::app::keymap::Key::Shift {
            self.script_shift = pressed;
        }
        let Some(egui_key) = egui_key(key) else { return };
        let modifiers = if self.script_shift { egui::Modifiers::SHIFT } else { egui::Modifiers::NONE };
        self.push_event(egui::Event::Key { key: egui_key, physical_key: None, pressed, repeat: false, modifiers });
        if let (crate::app::keymap::Key::Char(c), true) = (key, pressed) {
            self.push_event(egui::Event::Text(c.to_string()));
        }
    }

    /// A script's absolute pointer position, in physical pixels.
    pub fn script_pointer(&mut self, x: f32, y: f32) {
        self.pointer = Some((x, y));
        if self.visible {
            let ppp = self.ctx.pixels_per_point();
            self.push_event(egui::Event::PointerMoved(egui::pos2(x / ppp, y / ppp)));
        }
    }

    /// A script's wheel steps (+ away from the user) over the panel, for egui: the panel
    /// scrolls as it does under a real wheel (a line is egui's line, 40 points here).
    pub fn script_wheel(&mut self, steps: f32) {
        self.push_event(egui::Event::MouseWheel {
            unit: egui::MouseWheelUnit::Line,
            delta: egui::vec2(0.0, steps),
            modifiers: egui::Modifiers::NONE,
        });
    }

    /// A script's left button press or release at the pointer, for egui.
    pub fn script_button(&mut self, pressed: bool) {
        let Some((x, y)) = self.pointer else { return };
        let ppp = self.ctx.pixels_per_point();
        self.push_event(egui::Event::PointerButton {
            pos: egui::pos2(x / ppp, y / ppp),
            button: egui::PointerButton::Primary,
            pressed,
            modifiers: egui::Modifiers::NONE,
        });
    }

    /// Tracks left presses over the image; returns the pixel of a click (released within a few
    /// pixels of where it went down), which freezes the probe and selects an object.
    pub fn image_button(&mut self, pressed: bool) -> Option<(f32, f32)> {
        let at = self.pointer?;
        if pressed {
            self.press = Some(at);
            return None;
        }
        let down = self.press.take()?;
        ((down.0 - at.0).abs() <= 3.0 && (down.1 - at.1).abs() <= 3.0).then_some(at)
    }

    /// Runs the panel for this frame: lays it out with `body` and tessellates it. `None` while
    /// hidden (the renderer then records no panel pass).
    pub fn run(
        &mut self,
        window: &Window,
        mut body: impl FnMut(&egui::Context, &mut WorkbenchState),
    ) -> Option<PanelFrame> {
        if !self.visible {
            return None;
        }
        let started = Instant::now();
        let mut input = self.winit.take_egui_input(window);
        input.focused = self.window_focused.unwrap_or(true);
        if let Some(clock) = &mut self.frame_clock {
            *clock += SCRIPT_FRAME_SECONDS;
            input.time = Some(*clock);
            input.predicted_dt = SCRIPT_FRAME_SECONDS as f32;
        }
        self.state.focus_first = std::mem::take(&mut self.focus_first);
        let state = &mut self.state;
        let output = self.ctx.run(input, |ctx| body(ctx, state));
        self.winit.handle_platform_output(window, output.platform_output);
        let primitives = self.ctx.tessellate(output.shapes, output.pixels_per_point);
        self.state.cpu_ms = started.elapsed().as_secs_f64() * 1e3;
        Some(PanelFrame { primitives, textures: output.textures_delta, pixels_per_point: output.pixels_per_point })
    }
}

fn new_winit_state(ctx: &egui::Context, window: &Window) -> egui_winit::State {
    egui_winit::State::new(
        ctx.clone(),
        egui::ViewportId::ROOT,
        window,
        Some(window.scale_factor() as f32),
        None,
        Some(8192),
    )
}

/// The egui key for a viewer key, for input scripts.
pub fn egui_key(key: crate::app::keymap::Key) -> Option<egui::Key> {
    use crate::app::keymap::Key;
    Some(match key {
        Key::Tab => egui::Key::Tab,
        Key::Space => egui::Key::Space,
        Key::Escape => egui::Key::Escape,
        Key::Enter => egui::Key::Enter,
        Key::Left => egui::Key::ArrowLeft,
        Key::Right => egui::Key::ArrowRight,
        Key::Up => egui::Key::ArrowUp,
        Key::Down => egui::Key::ArrowDown,
        Key::Char(c) => egui::Key::from_name(&c.to_string())?,
        Key::F(_) | Key::Shift => return None,
    })
}
