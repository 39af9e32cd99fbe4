//! The viewer's animation controls (keys and the workbench's Animation section): play and
//! pause, speed, scrub and clip choice, on every glTF object of a scene at once, or on one
//! object from the panel. Each re-anchors the animation clock ([`Playback`]) at the scene's
//! current time, so changing one never makes the pose jump.

use super::player::{ClipChoice, GltfAnimator};
use crate::scene::Scene;

/// The speeds the speed keys step through are powers of two within these.
pub const MIN_SPEED: f32 = 1.0 / 16.0;
pub const MAX_SPEED: f32 = 16.0;
/// How far one scrub key press moves the animation (paused first): a tenth of a second, so the
/// sample models' clips (1.7 to 9.4 s) take 17 to 94 presses end to end.
pub const SCRUB_STEP: f64 = 0.1;

/// One control, as a key triggers it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum AnimationCommand {
    /// Pause if any animation plays, else play them all.
    TogglePlay,
    /// Double (or halve) the speed, within [`MIN_SPEED`] to [`MAX_SPEED`].
    Faster,
    Slower,
    /// Pause and move by this many [`SCRUB_STEP`]s of animation time (never before 0).
    Scrub(i32),
    /// The next clip choice: all, then each clip, then none, then all again.
    NextClip,
}

/// The clip choice after `c` for a file of `clips` clips.
pub fn next_choice(c: ClipChoice, clips: usize) -> ClipChoice {
    match c {
        ClipChoice::All if clips > 0 => ClipChoice::One(0),
        ClipChoice::All => ClipChoice::None,
        ClipChoice::One(i) if i + 1 < clips => ClipChoice::One(i + 1),
        ClipChoice::One(_) => ClipChoice::None,
        ClipChoice::None => ClipChoice::All,
    }
}

/// How the viewer names a clip choice: `all clips`, `clip 1 "Run"`, `no clip`.
pub fn choice_label(a: &GltfAnimator, c: ClipChoice) -> String {
    match c {
        ClipChoice::All => "all clips".into(),
        ClipChoice::None => "no clip (rest pose)".into(),
        ClipChoice::One(i) => format!("clip {i} \"{}\"", a.clips().get(i).map_or("", |c| c.name.as_str())),
    }
}

/// Applies `cmd` to every glTF object of `scene` and poses them; returns what it did, for the
/// viewer to print (`None`: the scene has no animation).
pub fn apply(scene: &mut Scene, cmd: AnimationCommand) -> Option<String> {
    let now = scene.time();
    let animators = scene.animators_mut();
    if animators.is_empty() {
        return None;
    }
    let message = match cmd {
        AnimationCommand::TogglePlay => {
            let pause = animators.iter().any(|a| !a.playback.paused());
            for a in animators.iter_mut() {
                a.playback.set_paused(pause, now);
            }
            if pause { "animation paused" } else { "animation playing" }.to_string()
        }
        AnimationCommand::Faster | AnimationCommand::Slower => {
            let factor = if cmd == AnimationCommand::Faster { 2.0 } else { 0.5 };
            for a in animators.iter_mut() {
                let speed = (a.playback.speed * factor).clamp(MIN_SPEED, MAX_SPEED);
                a.playback.set_speed(speed, now);
            }
            format!("animation speed {}x", animators[0].playback.speed)
        }
        AnimationCommand::Scrub(steps) => {
            let by = steps as f64 * SCRUB_STEP;
            for a in animators.iter_mut() {
                a.playback.set_paused(true, now);
                let t = a.playback.time(now) + by;
                a.playback.seek(t, now);
            }
            format!("animation paused at {:.2} s", animators[0].playback.time(now))
        }
        AnimationCommand::NextClip => {
            let labels: Vec<String> = animators
                .iter_mut()
                .map(|a| {
                    a.playback.clips = next_choice(a.playback.clips, a.clips().len());
                    format!("{}: {}", a.object, choice_label(a, a.playback.clips))
                })
                .collect();
            format!("animation: {}", labels.join(", "))
        }
    };
    scene.apply_behaviours();
    Some(message)
}
