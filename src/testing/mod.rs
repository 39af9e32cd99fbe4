//! The GPU test harness every GPU test uses: render a scene headless at a size, read back any
//! target, measure pixels, compare with a golden image, and fail on any validation error of the
//! test's own Vulkan instance.

pub mod golden;
pub mod gpu;
pub mod pixels;

pub use golden::{assert_golden, GoldenTolerance};
pub use gpu::{GpuTest, Rendered};
pub use pixels::LinearImage;
