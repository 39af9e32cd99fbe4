//! The GPU test harness.
