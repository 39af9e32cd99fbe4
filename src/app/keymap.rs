//! The viewer's controls as one table: every key and mouse gesture, the action it triggers and
//! what it does. Input dispatch, the help text (H) and the README's controls table are all read
//! from [`BINDINGS`], so they cannot drift apart (a test compares the README with it).
//!
//! Keys are named here, not by the windowing library, so the table, the input scripts of the
//! tests and the camera maths stay free of winit types.

use super::toggles::Toggle;
use crate::scene::animation::controls::AnimationCommand;

/// A key the viewer reacts to, independent of the windowing library.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Key {
    /// A printable key, lower case (`'w'`, `'c'`).
    Char(char),
    Tab,
    Space,
    Escape,
    Shift,
    Enter,
    /// The arrow keys (they adjust the workbench panel's focused widget).
    Left,
    Right,
    Up,
    Down,
    /// A function key, `F(5)` is F5.
    F(u8),
}

impl Key {
    /// How the help text and the README spell the key.
    pub fn label(self) -> String {
        match self {
            Key::Char(c) => c.to_uppercase().collect(),
            Key::Tab => "Tab".into(),
            Key::Space => "Space".into(),
            Key::Escape => "Esc".into(),
            Key::Shift => "Shift".into(),
            Key::Enter => "Enter".into(),
            Key::Left => "Left".into(),
            Key::Right => "Right".into(),
            Key::Up => "Up".into(),
            Key::Down => "Down".into(),
            Key::F(n) => format!("F{n}"),
        }
    }

    /// A key by name as input scripts write it: `w`, `tab`, `space`, `esc`, `shift`, `enter`,
    /// `left`/`right`/`up`/`down`, `f12`.
    pub fn parse(name: &str) -> Option<Key> {
        let lower = name.to_ascii_lowercase();
        match lower.as_str() {
            "tab" => Some(Key::Tab),
            "space" => Some(Key::Space),
            "esc" | "escape" => Some(Key::Escape),
            "shift" => Some(Key::Shift),
            "enter" | "return" => Some(Key::Enter),
            "left" => Some(Key::Left),
            "right" => Some(Key::Right),
            "up" => Some(Key::Up),
            "down" => Some(Key::Down),
            _ => {
                let mut chars = lower.chars();
                match (chars.next(), chars.next()) {
                    (Some(c), None) if c.is_ascii_graphic() => Some(Key::Char(c)),
                    (Some('f'), Some(_)) => lower[1..].parse().ok().filter(|n| (1..=24).contains(n)).map(Key::F),
                    _ => None,
                }
            }
        }
    }
}

/// A mouse button.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Button {
    Left,
    Middle,
    Right,
}

impl Button {
    pub fn label(self) -> &'static str {
        match self {
            Button::Left => "left",
            Button::Middle => "middle",
            Button::Right => "right",
        }
    }

    pub fn parse(name: &str) -> Option<Button> {
        match name.to_ascii_lowercase().as_str() {
            "left" => Some(Button::Left),
            "middle" => Some(Button::Middle),
            "right" => Some(Button::Right),
            _ => None,
        }
    }
}

/// What the user does to trigger an action.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Input {
    Key(Key),
    /// Moving the mouse with the button held.
    Drag(Button),
    /// Moving the mouse with the button and Shift held.
    ShiftDrag(Button),
    Wheel,
}

impl Input {
    pub fn label(self) -> String {
        match self {
            Input::Key(k) => k.label(),
            Input::Drag(b) => format!("{}-drag", capitalised(b.label())),
            Input::ShiftDrag(b) => format!("Shift + {}-drag", b.label()),
            Input::Wheel => "Wheel".into(),
        }
    }
}

fn capitalised(s: &str) -> String {
    let mut c = s.chars();
    c.next().map(|f| f.to_uppercase().chain(c).collect()).unwrap_or_default()
}

/// Everything the controls can do. Held actions last while their key is down; the others
/// happen once per press.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Action {
    MoveForward,
    MoveBack,
    MoveLeft,
    MoveRight,
    MoveDown,
    MoveUp,
    Faster,
    Look,
    Orbit,
    Pan,
    SpeedOrZoom,
    SwitchController,
    CycleCamera,
    FrameScene,
    PauseTime,
    Reload,
    Screenshot,
    /// A RenderDoc capture of the next frame (under RenderDoc).
    CaptureFrame,
    Help,
    Hud,
    /// The workbench panel (egui) on / off.
    Panel,
    Quit,
    /// Turn one part of the frame off or on again, for comparison.
    Toggle(Toggle),
    /// The next full-screen debug view (albedo, normal, ..., cascades, then the shaded image).
    CycleDebugView,
    /// Keep culling against the camera as it is now, while the camera moves on.
    FreezeCulling,
    /// glTF animation: play / pause, speed, scrub, clip.
    Animation(AnimationCommand),
}

impl Action {
    /// Held while the key is down (movement, Shift), rather than triggered once per press.
    pub fn is_held(self) -> bool {
        matches!(
            self,
            Action::MoveForward
                | Action::MoveBack
                | Action::MoveLeft
                | Action::MoveRight
                | Action::MoveDown
                | Action::MoveUp
                | Action::Faster
        )
    }
}

/// One row of the controls table.
#[derive(Clone, Copy, Debug)]
pub struct Binding {
    pub input: Input,
    pub action: Action,
    pub description: &'static str,
}

const fn bind(input: Input, action: Action, description: &'static str) -> Binding {
    Binding { input, action, description }
}

/// The controls, in the order the help and the README list them.
pub const BINDINGS: &[Binding] = &[
    bind(Input::Key(Key::Char('w')), Action::MoveForward, "fly: move forward"),
    bind(Input::Key(Key::Char('s')), Action::MoveBack, "fly: move back"),
    bind(Input::Key(Key::Char('a')), Action::MoveLeft, "fly: move left"),
    bind(Input::Key(Key::Char('d')), Action::MoveRight, "fly: move right"),
    bind(Input::Key(Key::Char('q')), Action::MoveDown, "fly: move down"),
    bind(Input::Key(Key::Char('e')), Action::MoveUp, "fly: move up"),
    bind(Input::Key(Key::Shift), Action::Faster, "fly: move 4x faster while held"),
    bind(Input::Drag(Button::Right), Action::Look, "fly: look around"),
    bind(Input::Drag(Button::Left), Action::Orbit, "orbit: turn around the pivot"),
    bind(Input::Drag(Button::Middle), Action::Pan, "pan the camera and its pivot"),
    bind(Input::ShiftDrag(Button::Left), Action::Pan, "pan the camera and its pivot"),
    bind(Input::Wheel, Action::SpeedOrZoom, "fly: change the speed; orbit: zoom"),
    bind(Input::Key(Key::Tab), Action::SwitchController, "switch between the fly and orbit controllers"),
    bind(Input::Key(Key::Char('c')), Action::CycleCamera, "next camera of the scene"),
    bind(Input::Key(Key::Char('f')), Action::FrameScene, "frame the whole scene"),
    bind(Input::Key(Key::Char('p')), Action::PauseTime, "pause or resume scene time"),
    bind(Input::Key(Key::Space), Action::Animation(AnimationCommand::TogglePlay), "glTF animation: pause / play"),
    bind(Input::Key(Key::Char(']')), Action::Animation(AnimationCommand::Faster), "glTF animation: twice as fast"),
    bind(Input::Key(Key::Char('[')), Action::Animation(AnimationCommand::Slower), "glTF animation: half as fast"),
    bind(
        Input::Key(Key::Char('.')),
        Action::Animation(AnimationCommand::Scrub(1)),
        "glTF animation: pause and step 0.1 s forward",
    ),
    bind(
        Input::Key(Key::Char(',')),
        Action::Animation(AnimationCommand::Scrub(-1)),
        "glTF animation: pause and step 0.1 s back",
    ),
    bind(
        Input::Key(Key::Char('m')),
        Action::Animation(AnimationCommand::NextClip),
        "glTF animation: next clip (all, each clip, none)",
    ),
    bind(Input::Key(Key::Char('r')), Action::Reload, "reload the scene and its materials"),
    bind(Input::Key(Key::F(11)), Action::Screenshot, "save a screenshot (piazza-YYYYMMDD-HHMMSS.png here)"),
    bind(
        Input::Key(Key::F(12)),
        Action::CaptureFrame,
        "RenderDoc: capture the next frame (run under `renderdoccmd capture -w -d . piazza`)",
    ),
    bind(Input::Key(Key::Char('1')), Action::Toggle(Toggle::Ssao), "SSAO off / on"),
    bind(Input::Key(Key::Char('2')), Action::Toggle(Toggle::Shadows), "shadows off / on"),
    bind(
        Input::Key(Key::Char('3')),
        Action::Toggle(Toggle::Post),
        "the post chain (sharpen, edges, ASCII, FXAA, bloom) off / on",
    ),
    bind(Input::Key(Key::Char('4')), Action::Toggle(Toggle::Fog), "fog off / on"),
    bind(Input::Key(Key::Char('5')), Action::Toggle(Toggle::Culling), "frustum culling off / on"),
    bind(
        Input::Key(Key::Char('o')),
        Action::Toggle(Toggle::Occlusion),
        "occlusion culling off / on (with GPU culling; the image is the same)",
    ),
    bind(Input::Key(Key::Char('6')), Action::Toggle(Toggle::Effect(0)), "sharpen off / on (when the scene has it)"),
    bind(Input::Key(Key::Char('7')), Action::Toggle(Toggle::Effect(1)), "edges off / on (when the scene has it)"),
    bind(Input::Key(Key::Char('8')), Action::Toggle(Toggle::Effect(2)), "ASCII art off / on (when the scene has it)"),
    bind(Input::Key(Key::Char('9')), Action::Toggle(Toggle::Effect(3)), "FXAA off / on (when the scene has it)"),
    bind(Input::Key(Key::Char('0')), Action::Toggle(Toggle::Effect(4)), "bloom off / on (when the scene has it)"),
    bind(
        Input::Key(Key::Char('v')),
        Action::CycleDebugView,
        "next debug view (G-buffer, depth, AO, shadows, cascades)",
    ),
    bind(Input::Key(Key::Char('g')), Action::Toggle(Toggle::Wireframe), "wireframe overlay on / off"),
    bind(Input::Key(Key::Char('b')), Action::Toggle(Toggle::Bounds), "world bounding boxes (the culler's) on / off"),
    bind(Input::Key(Key::Char('x')), Action::Toggle(Toggle::Axes), "object axes on / off"),
    bind(Input::Key(Key::Char('l')), Action::Toggle(Toggle::Gizmos), "light gizmos on / off"),
    bind(Input::Key(Key::Char('k')), Action::FreezeCulling, "freeze culling at this camera (drawn) / unfreeze"),
    bind(Input::Key(Key::Char('h')), Action::Help, "show (and print) this help over the image"),
    bind(Input::Key(Key::Char('u')), Action::Hud, "HUD on / off: frame times, per-pass GPU times, counters"),
    bind(
        Input::Key(Key::F(1)),
        Action::Panel,
        "workbench panel on / off: pass times and graph, live parameters, pixel probe, scene objects",
    ),
    bind(Input::Key(Key::Escape), Action::Quit, "quit"),
];

/// The action a key triggers.
pub fn action_for_key(key: Key) -> Option<Action> {
    BINDINGS.iter().find(|b| b.input == Input::Key(key)).map(|b| b.action)
}

/// The action of moving the mouse with `button` held (Shift-drags first when Shift is down).
pub fn action_for_drag(button: Button, shift: bool) -> Option<Action> {
    let shifted = shift.then(|| BINDINGS.iter().find(|b| b.input == Input::ShiftDrag(button))).flatten();
    shifted.or_else(|| BINDINGS.iter().find(|b| b.input == Input::Drag(button))).map(|b| b.action)
}

/// The help text H prints: one line per binding.
pub fn help_text() -> String {
    let width = BINDINGS.iter().map(|b| b.input.label().len()).max().unwrap_or(0);
    let mut out = String::from("piazza viewer controls:\n");
    for b in BINDINGS {
        out.push_str(&format!("  {:width$}  {}\n", b.input.label(), b.description));
    }
    out
}

/// The README's controls table (Markdown), generated from [`BINDINGS`].
pub fn markdown_table() -> String {
    let mut out = String::from("| input | does |\n| --- | --- |\n");
    for b in BINDINGS {
        out.push_str(&format!("| {} | {} |\n", b.input.label(), b.description));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_input_is_bound_twice() {
        for (i, a) in BINDINGS.iter().enumerate() {
            for b in &BINDINGS[i + 1..] {
                assert_ne!(a.input, b.input, "{} is bound to {:?} and {:?}", a.input.label(), a.action, b.action);
            }
        }
    }

    #[test]
    fn every_key_name_a_script_can_write_parses_back() {
        for b in BINDINGS {
            if let Input::Key(k) = b.input {
                assert_eq!(Key::parse(&k.label()), Some(k), "{}", k.label());
            }
        }
        assert_eq!(Key::parse("f12"), Some(Key::F(12)));
        assert_eq!(Key::parse("fx"), None);
        assert_eq!(Key::parse(""), None);
    }

    #[test]
    fn shift_turns_a_left_drag_from_orbit_into_pan() {
        assert_eq!(action_for_drag(Button::Left, false), Some(Action::Orbit));
        assert_eq!(action_for_drag(Button::Left, true), Some(Action::Pan));
        assert_eq!(action_for_drag(Button::Right, true), Some(Action::Look));
        assert_eq!(action_for_drag(Button::Middle, false), Some(Action::Pan));
    }

    #[test]
    fn help_and_table_list_every_binding() {
        let (help, table) = (help_text(), markdown_table());
        for b in BINDINGS {
            assert!(help.contains(b.description) && table.contains(b.description), "{:?}", b.action);
        }
        assert_eq!(table.lines().count(), BINDINGS.len() + 2);
        assert_eq!(action_for_key(Key::Char('c')), Some(Action::CycleCamera));
        assert_eq!(action_for_key(Key::Char('z')), None);
    }
}
