//! What the user is holding and has moved since the last frame, gathered from window events (or
//! an input script) and handed to the camera once per frame as a [`FrameInput`].

use super::keymap::{action_for_drag, action_for_key, Action, Button, Key};
use super::rig::FrameInput;
use glam::{Vec2, Vec3};
use std::collections::HashSet;

#[derive(Default)]
pub struct InputState {
    held: HashSet<Action>,
    /// Buttons down, in the order they went down (the first one decides the drag).
    buttons: Vec<Button>,
    shift: bool,
    motion: Vec2,
    wheel: f32,
}

impl InputState {
    /// A key went down or up. Returns the one-shot action a press triggers (not a held one, and
    /// not for key repeats).
    pub fn key(&mut self, key: Key, pressed: bool, repeat: bool) -> Option<Action> {
        if key == Key::Shift {
            self.shift = pressed;
        }
        let action = action_for_key(key)?;
        if action.is_held() {
            if pressed {
                self.held.insert(action);
            } else {
                self.held.remove(&action);
            }
            None
        } else {
            (pressed && !repeat).then_some(action)
        }
    }

    /// Shift as the window reports its modifiers (covers Shift released outside the window).
    pub fn set_shift(&mut self, shift: bool) {
        self.shift = shift;
        if !shift {
            self.held.remove(&Action::Faster);
        }
    }

    pub fn button(&mut self, button: Button, pressed: bool) {
        self.buttons.retain(|&b| b != button);
        if pressed {
            self.buttons.push(button);
        }
    }

    /// Mouse motion in pixels (+x right, +y down).
    pub fn motion(&mut self, delta: Vec2) {
        self.motion += delta;
    }

    /// Wheel steps (+ away from the user).
    pub fn wheel(&mut self, steps: f32) {
        self.wheel += steps;
    }

    /// Forgets everything held (the window lost focus: its key releases go elsewhere).
    pub fn release_all(&mut self) {
        self.held.clear();
        self.buttons.clear();
        self.shift = false;
    }

    /// This frame's input; motion and wheel are consumed.
    pub fn take_frame(&mut self, dt: f32, viewport_height: f32) -> FrameInput {
        let axis = |plus: Action, minus: Action| {
            f32::from(u8::from(self.held.contains(&plus))) - f32::from(u8::from(self.held.contains(&minus)))
        };
        let axes = Vec3::new(
            axis(Action::MoveRight, Action::MoveLeft),
            axis(Action::MoveUp, Action::MoveDown),
            axis(Action::MoveForward, Action::MoveBack),
        );
        let motion = std::mem::take(&mut self.motion);
        let drag = self.buttons.first().and_then(|&b| action_for_drag(b, self.shift)).map(|a| (a, motion));
        FrameInput {
            dt,
            axes,
            fast: self.held.contains(&Action::Faster) || self.shift,
            drag,
            wheel: std::mem::take(&mut self.wheel),
            viewport_height,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn held_keys_move_until_released_and_opposite_keys_cancel() {
        let mut input = InputState::default();
        assert_eq!(input.key(Key::Char('w'), true, false), None);
        assert_eq!(input.take_frame(0.1, 100.0).axes, Vec3::Z);
        assert_eq!(input.take_frame(0.1, 100.0).axes, Vec3::Z, "still held next frame");
        input.key(Key::Char('s'), true, false);
        assert_eq!(input.take_frame(0.1, 100.0).axes, Vec3::ZERO);
        input.key(Key::Char('w'), false, false);
        input.key(Key::Char('s'), false, false);
        assert_eq!(input.take_frame(0.1, 100.0).axes, Vec3::ZERO);
    }

    #[test]
    fn a_press_triggers_once_and_repeats_do_not() {
        let mut input = InputState::default();
        assert_eq!(input.key(Key::F(11), true, false), Some(Action::Screenshot));
        assert_eq!(input.key(Key::F(11), true, true), None);
        assert_eq!(input.key(Key::F(11), false, false), None);
    }

    #[test]
    fn motion_is_a_drag_only_while_a_button_is_held_and_is_consumed() {
        let mut input = InputState::default();
        input.motion(Vec2::new(5.0, 0.0));
        assert_eq!(input.take_frame(0.1, 100.0).drag, None);
        input.button(Button::Right, true);
        input.motion(Vec2::new(3.0, 4.0));
        assert_eq!(input.take_frame(0.1, 100.0).drag, Some((Action::Look, Vec2::new(3.0, 4.0))));
        assert_eq!(input.take_frame(0.1, 100.0).drag, Some((Action::Look, Vec2::ZERO)));
        input.key(Key::Shift, true, false);
        input.button(Button::Right, false);
        input.button(Button::Left, true);
        assert!(matches!(input.take_frame(0.1, 100.0).drag, Some((Action::Pan, _))));
        input.release_all();
        assert_eq!(input.take_frame(0.1, 100.0).drag, None);
    }
}
