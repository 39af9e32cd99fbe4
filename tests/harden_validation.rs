//! Validation sweep: every shipped scene, then each post effect and each tonemap operator on one
//! scene, rendered headless through the CLI under the Khronos validation layer (synchronization
//! validation on) at a tiny size, each reporting zero validation errors.
//!
//! `PIAZZA_BEST_PRACTICES=1` also turns on the layer's best-practices checks and prints the
//! warnings it raises, once each (the review in docs/architecture.md came from that run).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

const SIZE: &str = "96x54";

fn scenes() -> Vec<PathBuf> {
    let all = piazza::testing::shipped_scenes();
    assert!(!all.is_empty());
    all
}

/// Renders `scene` with `extra` arguments; asserts success, zero errors and a written PNG.
/// Returns the best-practices warnings seen (their ids), when those are on.
fn render(scene: &Path, extra: &[&str], out_dir: &Path, tag: &str) -> Vec<String> {
    let out = out_dir.join(format!("{tag}.png"));
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_piazza"));
    cmd.args(["render", "--validation", "--size", SIZE, "--time", "1", "-o"]).arg(&out).arg(scene).args(extra);
    let best_practices = std::env::var_os("PIAZZA_BEST_PRACTICES").is_some();
    if best_practices {
        cmd.env("VK_LAYER_ENABLES", "VK_VALIDATION_FEATURE_ENABLE_BEST_PRACTICES_EXT");
    }
    let run = cmd.output().unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{tag}: render failed:\n{stdout}\n{stderr}");
    assert!(stdout.contains("validation: 0 errors"), "{tag}:\n{stdout}\n{stderr}");
    assert_eq!(image::image_dimensions(&out).unwrap(), (96, 54), "{tag}");
    stderr.lines().filter(|l| l.contains("vulkan")).map(|l| l.to_string()).collect()
}

#[test]
fn every_scene_post_effect_and_tonemap_renders_with_zero_validation_errors() {
    let dir = std::env::temp_dir().join(format!("piazza-harden-validation-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut warnings: BTreeMap<String, Vec<String>> = BTreeMap::new();
    let mut note = |tag: &str, lines: Vec<String>| {
        for l in lines {
            // `[WARN  vulkan] VALIDATION [id] text`: group by the second bracketed id.
            let id = l.split('[').nth(2).and_then(|s| s.split(']').next()).unwrap_or(&l).trim().to_string();
            warnings.entry(id).or_default().push(format!("{tag}: {l}"));
        }
    };
    for scene in scenes() {
        let tag = scene.file_stem().unwrap().to_string_lossy().into_owned();
        let lines = render(&scene, &[], &dir, &tag);
        note(&tag, lines);
    }
    let one = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/post.jsonc");
    for effect in ["sharpen", "edges", "fxaa", "ascii", "none"] {
        let lines = render(&one, &["--post", effect], &dir, &format!("post-{effect}"));
        note(&format!("post {effect}"), lines);
    }
    for op in ["none", "reinhard", "aces", "agx", "uncharted2", "khronos_neutral"] {
        let lines = render(&one, &["--tonemap", op], &dir, &format!("tonemap-{op}"));
        note(&format!("tonemap {op}"), lines);
    }
    for (id, seen) in &warnings {
        let first = &seen[0];
        println!("{id} x{}, first in {}", seen.len(), &first[..first.len().min(600)]);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
