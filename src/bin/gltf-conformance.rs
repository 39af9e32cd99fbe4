//! Rewrites docs/gltf-conformance.md from the glTF-Validator corpus:
//! `cargo run --release --bin gltf-conformance [-- CORPUS_DIR]` (default
//! `tests/data/gltf-validator`). `tests/gltf_conformance.rs` checks the committed file is what
//! this writes.

use anyhow::Context as _;
use std::path::PathBuf;

fn main() -> anyhow::Result<()> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let corpus =
        std::env::args_os().nth(1).map(PathBuf::from).unwrap_or_else(|| root.join("tests/data/gltf-validator"));
    anyhow::ensure!(corpus.is_dir(), "{}: no such folder (the glTF-Validator corpus)", corpus.display());
    let corpus = std::fs::canonicalize(&corpus)?;
    let out = root.join("docs/gltf-conformance.md");
    let table = piazza::assets::gltf_conformance::conformance_table(&corpus);
    std::fs::write(&out, &table).with_context(|| format!("writing {}", out.display()))?;
    println!("wrote {} ({} files)", out.display(), table.lines().filter(|l| l.starts_with("| `")).count());
    Ok(())
}
