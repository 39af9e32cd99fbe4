//! The frame graph's aliasing on a real device: the screen-sized targets whose uses in a frame
//! never overlap share memory, and that changes no pixel; a frame of another shape (a debug
//! view) makes the targets again for its own lives; a target whose memory a later pass reused
//! is refused on read-back, until it is kept; the passes' own images (the bloom chain, the
//! ASCII effect's, TAA's neighbourhood summary, Hi-Z's pyramid) share the targets' memory, and
//! draw as they do with nothing shared.

use piazza::render::debug::DebugView;
use piazza::render::demo::{demo_scene_at, upload_demo_meshes};
use piazza::render::gpu_cull::CullingMode;
use piazza::render::targets::TARGET_NAMES;
use piazza::render::{RenderScene, Renderer, RendererDesc};
use piazza::scene::environment::AsciiSettings;
use piazza::scene::PostEffect;
use piazza::testing::GpuTest;

const SIZE: (u32, u32) = (160, 96);

/// A renderer of the demo's first frame, with `kept` targets kept for reading back.
fn demo(gpu: &GpuTest, kept: &[&str]) -> (Renderer, RenderScene) {
    let mut renderer = Renderer::new(&gpu.ctx.device, &RendererDesc::headless(SIZE.0, SIZE.1)).unwrap();
    for name in kept {
        renderer.keep_target(name).unwrap();
    }
    let meshes = upload_demo_meshes(&mut renderer).unwrap();
    (renderer, demo_scene_at(&meshes, 0.0))
}

/// Every target tests read, kept: none of them shares memory with a later pass's.
fn all_kept() -> Vec<&'static str> {
    TARGET_NAMES.iter().copied().chain(["ldr_a", "ldr_b"]).collect()
}

fn output(renderer: &mut Renderer, scene: &RenderScene) -> Vec<u8> {
    renderer.render_and_wait(scene).unwrap();
    renderer.read_target("output").unwrap().bytes
}

/// Renders `scene` with both renderers and asserts they draw the same bytes.
fn assert_same_frame(shared: &mut Renderer, apart: &mut Renderer, scene: &RenderScene, what: &str) {
    let (a, b) = (output(shared, scene), output(apart, scene));
    let differ: Vec<usize> = (0..a.len() / 4).filter(|&i| a[4 * i..4 * i + 4] != b[4 * i..4 * i + 4]).collect();
    let (xs, ys): (Vec<usize>, Vec<usize>) = differ.iter().map(|&i| (i % SIZE.0 as usize, i / SIZE.0 as usize)).unzip();
    assert!(
        differ.is_empty(),
        "{what}: the same bytes shared or not; {} pixels differ, x {:?}..{:?}, y {:?}..{:?}",
        differ.len(),
        xs.iter().min(),
        xs.iter().max(),
        ys.iter().min(),
        ys.iter().max()
    );
}

#[test]
fn targets_that_share_memory_draw_the_same_frame_as_targets_that_do_not() {
    let gpu = GpuTest::new();
    let (mut shared, scene) = demo(&gpu, &[]);
    let (mut apart, _) = demo(&gpu, &all_kept());
    let report = shared.render_and_wait(&scene).unwrap();
    let g = report.graph;
    println!(
        "demo at {}x{}: transients {} bytes alone, {} as bound, {} planned",
        SIZE.0, SIZE.1, g.transient_bytes, g.aliased_bytes, g.planned_bytes
    );
    assert!(
        g.aliased_bytes < g.transient_bytes,
        "some targets share memory: {} bytes as bound of {}",
        g.aliased_bytes,
        g.transient_bytes
    );
    let kept = apart.render_and_wait(&scene).unwrap().graph;
    assert!(kept.aliased_bytes > g.aliased_bytes, "keeping every target leaves less to share");
    // Two frames each: the second starts from the first's last uses of each block.
    for _ in 0..2 {
        assert_same_frame(&mut shared, &mut apart, &scene, "the demo");
    }
    gpu.assert_no_validation_errors();
}

#[test]
fn a_frame_of_another_shape_makes_the_targets_again_and_draws_as_before() {
    let gpu = GpuTest::new();
    let (mut shared, mut scene) = demo(&gpu, &[]);
    let (mut apart, _) = demo(&gpu, &all_kept());
    shared.render_and_wait(&scene).unwrap();
    // Each view reads G-buffer targets after the post chain, which the plain frame's plan let
    // the post chain's images share.
    for view in [DebugView::Albedo, DebugView::Normal, DebugView::Depth, DebugView::Ao, DebugView::Velocity] {
        scene.debug.view = Some(view);
        assert_same_frame(&mut shared, &mut apart, &scene, &format!("{view:?}"));
    }
    scene.debug.view = None;
    assert_same_frame(&mut shared, &mut apart, &scene, "back to the plain frame");
    gpu.assert_no_validation_errors();
}

#[test]
fn turning_taa_on_and_off_and_changing_the_render_scale_keep_the_frame_as_without_sharing() {
    let gpu = GpuTest::new();
    let (mut shared, mut scene) = demo(&gpu, &[]);
    let (mut apart, _) = demo(&gpu, &all_kept());
    shared.render_and_wait(&scene).unwrap();
    apart.render_and_wait(&scene).unwrap();
    // TAA reads the velocity and its input after the tonemap; at a render scale below 1 the
    // targets are made again at another size, from the lives the frame before had.
    scene.taa = true;
    for scale in [1.0, 0.5, 0.5, 1.0] {
        shared.set_render_scale(scale);
        apart.set_render_scale(scale);
        assert_same_frame(&mut shared, &mut apart, &scene, &format!("TAA at {scale}"));
    }
    scene.taa = false;
    assert_same_frame(&mut shared, &mut apart, &scene, "TAA off again");
    gpu.assert_no_validation_errors();
}

#[test]
fn a_target_whose_memory_a_later_pass_reused_is_refused_until_it_is_kept() {
    let gpu = GpuTest::new();
    let (mut shared, scene) = demo(&gpu, &[]);
    shared.render_and_wait(&scene).unwrap();
    shared.render_and_wait(&scene).unwrap();
    // The targets the demo's frame writes (its post chain is empty: `ldr_a` and `ldr_b` are not).
    let refused: Vec<&str> = TARGET_NAMES.into_iter().filter(|name| shared.read_target(name).is_err()).collect();
    assert!(!refused.is_empty(), "the demo's plan lets some target's memory be reused later in the frame");
    let error = shared.read_target(refused[0]).unwrap_err().to_string();
    assert!(error.contains(refused[0]) && error.contains("keep_target"), "{error}");
    let (mut apart, _) = demo(&gpu, &all_kept());
    apart.render_and_wait(&scene).unwrap();
    for name in &refused {
        shared.keep_target(name).unwrap();
    }
    shared.render_and_wait(&scene).unwrap();
    for name in &refused {
        let (a, b) = (shared.read_target(name).unwrap(), apart.read_target(name).unwrap());
        assert!(a.bytes == b.bytes, "{name} kept reads what an unshared one holds");
    }
    println!("refused until kept: {refused:?}");
    gpu.assert_no_validation_errors();
}

#[test]
fn the_passes_images_share_the_targets_memory_and_draw_as_with_nothing_shared() {
    let gpu = GpuTest::new();
    let (mut shared, mut scene) = demo(&gpu, &[]);
    let (mut apart, _) = demo(&gpu, &[]);
    apart.set_memory_sharing(false).unwrap();
    let memory = |r: &mut Renderer, scene: &RenderScene| r.render_and_wait(scene).unwrap().graph.target_memory;
    // The demo culls on the GPU with occlusion: every frame builds Hi-Z's pyramid, an image of
    // several mips, each level a resource, in the frame's memory too.
    assert_eq!((shared.culling_mode(), shared.occlusion()), (CullingMode::Gpu, true));
    // Both render every frame, so that their jitter and TAA's history stay in step.
    let plain = memory(&mut shared, &scene);
    memory(&mut apart, &scene);
    assert!(plain.bound < plain.alone, "the demo's targets share memory: {plain:?}");
    let bloom = PostEffect::Bloom { intensity: 0.3, radius: 1.0 };
    let ascii = PostEffect::Ascii(AsciiSettings::default());
    let frames = [
        (vec![bloom], false, 1.0, "bloom"),
        (vec![ascii], false, 1.0, "ascii"),
        (vec![], true, 1.0, "TAA"),
        (vec![bloom, ascii], true, 0.5, "bloom and ascii after TAA upscaling"),
        (vec![], true, 0.5, "TAA upscaling"),
        (vec![], false, 1.0, "the plain frame again"),
    ];
    for (post, taa, scale, what) in frames {
        (scene.post, scene.taa) = (post, taa);
        shared.set_render_scale(scale);
        apart.set_render_scale(scale);
        // The first frame of a new shape makes the images; the second starts from its last uses.
        for frame in 0..2 {
            assert_same_frame(&mut shared, &mut apart, &scene, &format!("{what}, frame {frame}"));
        }
        let (with, alone) = (memory(&mut shared, &scene), memory(&mut apart, &scene));
        println!("{what}: {} bytes sharing, {} alone", with.bound, with.alone);
        assert_eq!(alone.bound, alone.alone, "{what}: with sharing off, each image owns its memory");
        assert!(with.bound < with.alone, "{what}: {with:?}");
        if what == "bloom" {
            // The chain's images live only while bloom runs, when the G-buffer is done with:
            // they take less than half their own size more than the targets did.
            let chain = with.alone - plain.alone;
            assert!(chain > 0, "the chain is made with the targets");
            assert!(
                with.bound - plain.bound < chain / 2,
                "bloom adds {} bytes of its {chain}",
                with.bound - plain.bound
            );
        }
    }
    gpu.assert_no_validation_errors();
}
