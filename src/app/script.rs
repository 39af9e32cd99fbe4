//! Input scripts (`view --input-script FILE`, or `-` for stdin): timed keys, mouse, resizes
//! (including a simulated 0x0 minimise, which Xvfb cannot do without a window manager),
//! screenshots, dropped files and quit, so tests can drive the real viewer. One event per line:
//!
//! ```text
//! # comments and blank lines are skipped
//! @10 key c            # at frame 10 (or as soon as the previous event fired, if later)
//! @12 key w down       # held until `key w up`; plain `key X` presses and releases
//! @12 mouse right down
//! @13 mouse move 40 -5 # pixels, +x right, +y down
//! @13 mouse at 200 90  # the cursor to a window pixel (the workbench panel and probe need it)
//! @14 mouse right up
//! @15 wheel 2          # zooms; over the workbench panel it scrolls the panel
//! @20 resize 320 180
//! @30 resize 0 0       # minimised: the viewer stops drawing (frames stop counting)
//! +2000 resize 320 180 # 2000 ms after the previous event (frames do not advance while minimised)
//! @40 screenshot /tmp/shot.png
//! @40 capture          # a RenderDoc capture of the next frame (under RenderDoc, as F12)
//! @40 fault pass lighting  # the next frame fails there (prepare, resources, upload, submit, pass NAME)
//! @41 drop /tmp/model.glb  # as if the file were dropped on the window: it opens
//! @41 variant beach    # KHR_materials_variants: as the panel's Variants menu picks (`default`)
//! @42 quit
//! ```
//!
//! Events fire in order, each no earlier than its time and never before the one above it.

use super::keymap::{Button, Key};
use crate::render::recovery::{FaultPoint, FAULT_PASSES};
use std::collections::VecDeque;
use std::path::PathBuf;
use std::time::{Duration, Instant};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum When {
    /// Once the viewer has presented this many frames.
    Frame(u64),
    /// This long after the previous event fired.
    After(Duration),
}

#[derive(Clone, Debug, PartialEq)]
pub enum ScriptEvent {
    /// `pressed: None` presses and releases.
    Key {
        key: Key,
        pressed: Option<bool>,
    },
    Button {
        button: Button,
        pressed: bool,
    },
    MouseMove(f32, f32),
    /// The cursor to this window pixel (motion from the last position, like a real cursor).
    MouseAt(f32, f32),
    Wheel(f32),
    /// 0 in either dimension is a simulated minimise.
    Resize(u32, u32),
    Screenshot(PathBuf),
    /// A RenderDoc capture of the next frame (as F12; under RenderDoc).
    Capture,
    /// The next frame fails at this point (fault injection, for tests of recovery).
    Fault(FaultPoint),
    /// A file dropped on the window (`drop PATH`): it opens in place of the scene.
    Drop(PathBuf),
    /// Every glTF that has this KHR_materials_variants variant draws with it (`variant NAME`;
    /// `default`: their own materials).
    Variant(String),
    Quit,
}

#[derive(Clone, Debug, PartialEq)]
pub struct ScriptLine {
    pub when: When,
    pub event: ScriptEvent,
}

/// Parses a whole script; errors name `source:line`.
pub fn parse_script(text: &str, source: &str) -> Result<Vec<ScriptLine>, String> {
    let mut out = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        if let Some(line) = parse_line(raw).map_err(|e| format!("{source}:{}: {e}", i + 1))? {
            out.push(line);
        }
    }
    Ok(out)
}

/// One line: `None` for blank lines and comments.
pub fn parse_line(raw: &str) -> Result<Option<ScriptLine>, String> {
    let text = raw.split_once('#').map_or(raw, |(code, _)| code).trim();
    if text.is_empty() {
        return Ok(None);
    }
    let (when, rest) =
        text.split_once(char::is_whitespace).ok_or_else(|| format!("expected an event after {text:?}"))?;
    let number = |s: &str| s.parse::<u64>().map_err(|_| format!("expected a number after @ or +, found {s:?}"));
    let when = if let Some(n) = when.strip_prefix('@') {
        When::Frame(number(n)?)
    } else if let Some(ms) = when.strip_prefix('+') {
        When::After(Duration::from_millis(number(ms)?))
    } else {
        return Err(format!("expected @FRAME or +MILLISECONDS first, found {when:?}"));
    };
    let rest = rest.trim();
    let words: Vec<&str> = rest.split_whitespace().collect();
    let float = |s: &str| {
        s.parse::<f32>().ok().filter(|v| v.is_finite()).ok_or_else(|| format!("expected a number, found {s:?}"))
    };
    let event = match words.as_slice() {
        ["key", name, state @ ..] => {
            let key = Key::parse(name).ok_or_else(|| format!("unknown key {name:?}"))?;
            let pressed = match state {
                [] => None,
                ["down"] => Some(true),
                ["up"] => Some(false),
                _ => return Err(format!("expected `key NAME [down|up]`, found {rest:?}")),
            };
            ScriptEvent::Key { key, pressed }
        }
        ["mouse", "move", dx, dy] => ScriptEvent::MouseMove(float(dx)?, float(dy)?),
        ["mouse", "at", x, y] => ScriptEvent::MouseAt(float(x)?, float(y)?),
        ["mouse", button, state @ ("down" | "up")] => ScriptEvent::Button {
            button: Button::parse(button).ok_or_else(|| format!("unknown mouse button {button:?}"))?,
            pressed: *state == "down",
        },
        ["wheel", steps] => ScriptEvent::Wheel(float(steps)?),
        ["resize", w, h] => {
            let side = |s: &str| s.parse::<u32>().ok().filter(|&v| v <= 16384).ok_or_else(|| format!("bad size {s:?}"));
            ScriptEvent::Resize(side(w)?, side(h)?)
        }
        ["screenshot", ..] => {
            // The path is the rest of the line, so it may hold spaces.
            let path = rest["screenshot".len()..].trim();
            if path.is_empty() {
                return Err("expected `screenshot PATH`".into());
            }
            ScriptEvent::Screenshot(PathBuf::from(path))
        }
        ["fault", ..] => {
            let point = rest["fault".len()..].trim();
            ScriptEvent::Fault(FaultPoint::parse(point).ok_or_else(|| {
                format!(
                    "bad fault point {point:?} (prepare, resources, upload, submit, or pass NAME with NAME one of {})",
                    FAULT_PASSES.join(", ")
                )
            })?)
        }
        ["drop", ..] => {
            // As for screenshots, the path is the rest of the line.
            let path = rest["drop".len()..].trim();
            if path.is_empty() {
                return Err("expected `drop PATH`".into());
            }
            ScriptEvent::Drop(PathBuf::from(path))
        }
        ["capture"] => ScriptEvent::Capture,
        ["variant", ..] => {
            // A variant's name may hold spaces: it is the rest of the line.
            let name = rest["variant".len()..].trim();
            if name.is_empty() {
                return Err("expected `variant NAME`".into());
            }
            ScriptEvent::Variant(name.to_string())
        }
        ["quit"] => ScriptEvent::Quit,
        _ => {
            return Err(format!(
                "unknown event {rest:?} (key, mouse, wheel, resize, screenshot, capture, fault, drop, variant, quit)"
            ))
        }
    };
    Ok(Some(ScriptLine { when, event }))
}

/// Plays a script against the frame counter and the clock.
#[derive(Default)]
pub struct ScriptPlayer {
    queue: VecDeque<ScriptLine>,
    last_fired: Option<Instant>,
}

impl ScriptPlayer {
    pub fn new(lines: Vec<ScriptLine>) -> ScriptPlayer {
        ScriptPlayer { queue: lines.into(), last_fired: None }
    }

    /// Appends lines (a script read from stdin arrives line by line).
    pub fn push(&mut self, line: ScriptLine) {
        self.queue.push_back(line);
    }

    /// The next event if it is due after `frames` presented frames at `now`.
    pub fn next_due(&mut self, frames: u64, now: Instant) -> Option<ScriptEvent> {
        let due = match self.queue.front()?.when {
            When::Frame(n) => frames >= n,
            When::After(d) => self.last_fired.is_none_or(|t| now >= t + d),
        };
        if !due {
            return None;
        }
        self.last_fired = Some(now);
        self.queue.pop_front().map(|l| l.event)
    }

    /// When the next timed event falls due, so a minimised viewer can sleep until then.
    pub fn deadline(&self) -> Option<Instant> {
        match self.queue.front()?.when {
            When::After(d) => Some(self.last_fired? + d),
            When::Frame(_) => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_event_kind_parses() {
        let text = "# a test\n\n@1 key c\n@2 key w down # held\n@3 mouse right down\n@3 mouse move 4 -2.5\n\
                    +10 wheel -1\n@4 resize 0 0\n@5 screenshot /tmp/a b.png\n@5 fault pass lighting\n@5 capture\n\
                    @6 variant street wear\n@6 quit\n";
        let lines = parse_script(text, "t").unwrap();
        let events: Vec<_> = lines.iter().map(|l| l.event.clone()).collect();
        assert_eq!(
            events,
            vec![
                ScriptEvent::Key { key: Key::Char('c'), pressed: None },
                ScriptEvent::Key { key: Key::Char('w'), pressed: Some(true) },
                ScriptEvent::Button { button: Button::Right, pressed: true },
                ScriptEvent::MouseMove(4.0, -2.5),
                ScriptEvent::Wheel(-1.0),
                ScriptEvent::Resize(0, 0),
                ScriptEvent::Screenshot(PathBuf::from("/tmp/a b.png")),
                ScriptEvent::Fault(FaultPoint::Pass("lighting")),
                ScriptEvent::Capture,
                ScriptEvent::Variant("street wear".into()),
                ScriptEvent::Quit,
            ]
        );
        assert_eq!(lines[4].when, When::After(Duration::from_millis(10)));
    }

    #[test]
    fn errors_name_the_line() {
        let err = parse_script("@1 key c\n@x key c\n", "s.txt").unwrap_err();
        assert!(err.starts_with("s.txt:2:"), "{err}");
        assert!(parse_script("@1 jump", "s").unwrap_err().contains("unknown event"));
        assert!(parse_script("1 key c", "s").is_err());
        assert!(parse_script("@1 key nosuchkey", "s").is_err());
        assert!(parse_script("@1 screenshot", "s").is_err());
        assert!(parse_script("@1 variant", "s").unwrap_err().contains("variant NAME"));
        assert!(parse_script("@1 fault pass nosuchpass", "s").unwrap_err().contains("lighting"));
    }

    #[test]
    fn events_wait_for_their_frame_and_for_the_one_before() {
        let lines = parse_script("@5 key c\n@2 key f\n+1000 quit\n", "s").unwrap();
        let mut player = ScriptPlayer::new(lines);
        let t0 = Instant::now();
        assert_eq!(player.next_due(4, t0), None);
        assert!(player.next_due(5, t0).is_some());
        assert!(player.next_due(5, t0).is_some(), "@2 is already past, so it fires right after");
        assert_eq!(player.deadline(), Some(t0 + Duration::from_millis(1000)));
        assert_eq!(player.next_due(100, t0 + Duration::from_millis(999)), None);
        assert_eq!(player.next_due(5, t0 + Duration::from_millis(1000)), Some(ScriptEvent::Quit));
        assert_eq!(player.next_due(1000, t0), None);
    }
}
