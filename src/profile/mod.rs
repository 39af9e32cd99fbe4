//! GPU and CPU timings: statistics and the per-pass table `piazza render` and `profile` print.

pub mod calibration;
pub mod diff;
pub mod memory;
pub mod report;
pub mod stats;
pub mod table;
pub mod trace;

pub use stats::{summarize, Summary};

/// CPU steps of a frame; the renderer records them (it lives there so the arrows point one way:
/// `profile` reads `render`, never the reverse).
pub use crate::render::cpu_timeline as cpu;
