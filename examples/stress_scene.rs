//! Writes the stress scene (100k objects, 1k point lights; docs/performance.md, "Stress") to a
//! folder and prints its path: `cargo run --release --example stress_scene -- [DIR [OBJECTS LIGHTS]]`
//! (default: the system's temporary folder). Then, for example:
//! `piazza profile "$(that path)" --size 96x54 --memory`.

use piazza::testing::stress::{write_stress_scene, STRESS_LIGHTS, STRESS_OBJECTS};

fn main() -> std::io::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let dir = args.first().map(std::path::PathBuf::from).unwrap_or_else(std::env::temp_dir);
    let count = |i: usize, default: usize| args.get(i).and_then(|v| v.parse().ok()).unwrap_or(default);
    let path = write_stress_scene(&dir, count(1, STRESS_OBJECTS), count(2, STRESS_LIGHTS))?;
    println!("{}", path.display());
    Ok(())
}
