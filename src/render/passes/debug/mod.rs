//! The debug view: what `--debug-view` (and later the viewer's keys) asks for, and the pass that
//! draws it after post. Full-screen raw views of the G-buffer and shadow maps replace the image;
//! line overlays (object axes, the culler's world AABBs, light gizmos, camera frusta, cascade
//! bounds) and the wireframe draw over it. Spans: `debug/views`, `debug/wireframe`,
//! `debug/lines`.

pub mod cull_fate;
pub mod lines;
mod pass;
mod views;
mod wireframe;

pub use lines::{LineList, LineVertex};
pub use pass::DebugPass;

pub use crate::render::prep::debug_settings::{DebugSettings, DebugView, DEBUG_VIEW_NAMES};
