//! GPU and CPU timings: statistics and the per-pass table `piazza render` and `profile` print.

pub mod stats;
pub mod table;

pub use stats::{summarize, Summary};
