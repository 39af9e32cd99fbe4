//! GPU and CPU timings: statistics and the per-pass table `piazza render` and `profile` print.

pub mod cpu;
pub mod report;
pub mod stats;
pub mod table;
pub mod trace;

pub use stats::{summarize, Summary};
