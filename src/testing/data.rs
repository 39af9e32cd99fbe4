//! The conformance data the tests read, kept in the repository under `tests/data/` (each corpus
//! with its sources and licences beside it: `tests/data/README.md`). A corpus that is missing is
//! a broken checkout, not a reason to skip: these panic, naming the path.

use std::path::{Path, PathBuf};

/// `tests/data/`, beside this crate's manifest.
pub fn data_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data")
}

/// The glTF sample models, Render-Fidelity scenarios, peers' goldens and environment
/// (`tests/data/gltf/`).
pub fn gltf_data() -> PathBuf {
    required_dir(data_dir().join("gltf"), "the glTF sample models, scenarios and goldens")
}

/// The OBJ corpus: tinyobjloader's and tobj's test models and Keenan Crane's Spot
/// (`tests/data/obj/`).
pub fn obj_corpus() -> PathBuf {
    required_dir(data_dir().join("obj"), "the OBJ conformance corpus")
}

/// `path` under `tests/data/`, which must exist: a test's input file.
pub fn data_file(relative: impl AsRef<Path>) -> PathBuf {
    let path = data_dir().join(relative);
    assert!(path.exists(), "{}: test data missing from the checkout (see tests/data/README.md)", path.display());
    path
}

fn required_dir(dir: PathBuf, what: &str) -> PathBuf {
    assert!(dir.is_dir(), "{}: {what} missing from the checkout (see tests/data/README.md)", dir.display());
    dir
}
