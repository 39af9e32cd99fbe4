//! The GPU test harness every GPU test uses: render a scene headless at a size, read back any
//! target, measure pixels, compare with a golden image, and fail on any validation error of the
//! test's own Vulkan instance.

pub mod data;
pub mod golden;
pub mod gpu;
pub mod pixels;
pub mod random;
pub mod scenario;
pub mod stress;

pub use golden::{assert_golden, GoldenTolerance};
pub use gpu::{GpuTest, Rendered};
pub use pixels::LinearImage;
pub use random::Lcg;
pub use scenario::render_scenario;

use std::path::{Path, PathBuf};

/// Every scene the program ships (`scenes/*.jsonc`), sorted, so tests that sweep them cover a new
/// one without being edited.
pub fn shipped_scenes() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut all: Vec<PathBuf> =
        std::fs::read_dir(&dir).map(|entries| entries.flatten().map(|e| e.path()).collect()).unwrap_or_default();
    all.retain(|p| p.extension().is_some_and(|e| e == "jsonc"));
    all.sort();
    all
}

/// Copies the folder `from` into `to` (created), recursively: tests edit copies, never the
/// checkout's own files.
pub fn copy_tree(from: &Path, to: &Path) -> std::io::Result<()> {
    std::fs::create_dir_all(to)?;
    for entry in std::fs::read_dir(from)? {
        let entry = entry?;
        let target = to.join(entry.file_name());
        if entry.file_type()?.is_dir() {
            copy_tree(&entry.path(), &target)?;
        } else {
            std::fs::copy(entry.path(), target)?;
        }
    }
    Ok(())
}

/// Writes `line` to the test process's standard error past the test harness's capture (which
/// takes only `print!` and `eprint!`), so a count a test reports (cases run, inputs rendered)
/// shows in `make test`'s output even when the test passes.
pub fn report(line: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr(), "{line}");
}
