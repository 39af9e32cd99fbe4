//! Regenerates piazza's shipped assets: `cargo run --release --bin gen-assets [-- OUT_DIR]`
//! (default: `assets/` in the repository). The output is deterministic; `tests/assets_generated.rs`
//! checks that the committed files are what this writes.

use std::path::PathBuf;

fn main() -> anyhow::Result<()> {
    let out = std::env::args_os()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets"));
    let written = piazza::assets::gen::write_all(&out)?;
    let bytes: u64 = written.iter().filter_map(|p| std::fs::metadata(out.join(p)).ok()).map(|m| m.len()).sum();
    println!("wrote {} files ({:.1} KiB) under {}", written.len(), bytes as f64 / 1024.0, out.display());
    Ok(())
}
