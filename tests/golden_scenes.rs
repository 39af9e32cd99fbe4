//! Golden images for every scene in `scenes/`: each is loaded as `piazza render` loads it, at
//! 320x180 and `--time 2`, with its shadow maps overridden to 512 texels, and rendered through
//! [`GpuTest`] (the Khronos validation layer on, any error fails) and compared with
//! `tests/golden/scene_<stem>.png` by [`assert_golden`]. A scene without a golden fails (its
//! render is written next to the test output, to look at and bless on purpose with
//! `PIAZZA_BLESS=1`); a mismatch writes the actual and diff images; a golden left over from a
//! scene that no longer exists fails too.
//!
//! Tolerance ([`TOLERANCE`]): a pixel differs when a channel is off by more than 2 (of 255, sRGB),
//! and at most 0.1% of the pixels (57 of 57,600) may differ. Measured on lavapipe (Mesa's CPU
//! Vulkan, LLVM 256-bit vectors: `LP_NATIVE_VECTOR_WIDTH=256`) with
//! `cargo test --release --test golden_scenes -- --ignored --nocapture`, which renders every
//! scene twice in one process and compares both with the goldens blessed by another process:
//! all 11 scenes were bit-identical every way (0 differing pixels, worst channel 0), with the
//! default thread count and with `LP_NUM_THREADS=1`, so the rasteriser's tiling and threading
//! change nothing. The slack is therefore not for noise: it lets a Mesa or LLVM update round the
//! odd filtered texel or PCF tap differently (a few pixels, a step or two), while a moved edge,
//! a missing shadow or a changed colour (hundreds of pixels) still fails. Other vector widths
//! are not covered: lavapipe's 128-bit path crashed in this harness, and it would round
//! differently anyway.
//!
//! The goldens also depend on the CPU lavapipe's JIT targets: blessed on an earlier machine,
//! they failed on an AMD EPYC (AVX2, no AVX-512) by 203, 2307 and 71 pixels (scene_piazza,
//! scene_post, scene_shadows; worst channel 23) with the code unchanged (commit 9a85f7f built
//! and run there). They were re-blessed on that machine, the one CI runs on; a move to another
//! CPU family needs the same, on purpose and said in the commit.

use piazza::app::headless::load_scene;
use piazza::render::scene_upload::SceneGpu;
use piazza::render::Pixels;
use piazza::testing::golden::compare;
use piazza::testing::{assert_golden, GoldenTolerance, GpuTest};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

const WIDTH: u32 = 320;
const HEIGHT: u32 = 180;
const TIME: f64 = 2.0;
const SHADOW_MAP_SIZE: u32 = 512;
const TOLERANCE: GoldenTolerance = GoldenTolerance { channel: 2, max_differing: 0.001 };

fn scenes() -> Vec<PathBuf> {
    let all = piazza::testing::shipped_scenes();
    assert!(all.len() >= 11, "expected the demo and the ten feature scenes in scenes/");
    all
}

fn golden_name(scene: &Path) -> String {
    format!("scene_{}", scene.file_stem().unwrap().to_string_lossy())
}

/// The scene at [`TIME`], rendered at [`WIDTH`] x [`HEIGHT`] with 512-texel shadow maps.
fn render(gpu: &GpuTest, path: &Path) -> Pixels {
    let (scene, assets) = load_scene(path, None, TIME).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut frame = gpu.render(WIDTH, HEIGHT, |renderer| {
        let uploaded = SceneGpu::upload(renderer, &assets, &scene)?;
        let mut frame = uploaded.frame(&scene, &assets);
        frame.shadows.map_size = SHADOW_MAP_SIZE;
        Ok(frame)
    });
    frame.pixels("output")
}

fn panic_text(e: Box<dyn std::any::Any + Send>) -> String {
    e.downcast_ref::<String>().cloned().or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string())).unwrap_or_default()
}

#[test]
fn every_scene_matches_its_golden_image() {
    let gpu = GpuTest::for_goldens();
    let mut failures = Vec::new();
    for path in scenes() {
        let name = golden_name(&path);
        let pixels = render(&gpu, &path);
        if let Err(e) = catch_unwind(AssertUnwindSafe(|| assert_golden(&name, &pixels, TOLERANCE))) {
            failures.push(panic_text(e));
        }
    }
    assert!(failures.is_empty(), "{} scene(s) do not match their goldens:\n{}", failures.len(), failures.join("\n"));
}

#[test]
fn every_scene_golden_belongs_to_a_scene() {
    let wanted: Vec<String> = scenes().iter().map(|p| golden_name(p)).collect();
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden");
    for entry in std::fs::read_dir(&dir).unwrap() {
        let file = entry.unwrap().file_name().to_string_lossy().to_string();
        if let Some(stem) = file.strip_prefix("scene_").and_then(|f| f.strip_suffix(".png")) {
            let name = format!("scene_{stem}");
            assert!(wanted.contains(&name), "tests/golden/{file} has no scenes/{stem}.jsonc");
        }
    }
}

/// How far renders of the same scene differ on this machine: two in this process, and each
/// against its golden (blessed by another process). The measurement behind [`TOLERANCE`]; run
/// with `-- --ignored --nocapture`, with whatever `LP_NUM_THREADS` or driver to compare.
#[test]
#[ignore]
fn measure_render_to_render_differences() {
    let gpu = GpuTest::for_goldens();
    let exact = GoldenTolerance { channel: 0, max_differing: 0.0 };
    let golden_dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden");
    for path in scenes() {
        let name = golden_name(&path);
        let (a, b) = (render(&gpu, &path).to_srgb8(), render(&gpu, &path).to_srgb8());
        let (_, twice, _) = compare(&a, &b, exact);
        let golden = image::open(golden_dir.join(format!("{name}.png"))).map(|g| g.to_rgba8().into_raw());
        let against = match golden {
            Ok(g) if g.len() == a.len() => {
                let (_, m, _) = compare(&a, &g, exact);
                let (ok, _, _) = compare(&a, &g, TOLERANCE);
                format!("{} differ (worst {}), within tolerance: {ok}", m.differing, m.worst)
            }
            _ => "no golden of this size".to_string(),
        };
        eprintln!(
            "{name}: twice: {} of {} differ (worst {}); against the golden: {against}",
            twice.differing, twice.total, twice.worst
        );
    }
}
