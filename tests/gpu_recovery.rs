//! A frame that fails between reserving its slot and submitting must leave the renderer able to
//! draw the next one: no hang on the slot's fence, no layout the GPU never reached, no
//! validation error, and the same image as a renderer that never failed. Each fallible point of
//! the frame is made to fail in turn (fault injection), with one and with two frames in flight.

use piazza::app::headless::load_scene;
use piazza::render::recovery::{FaultPoint, FAULT_PASSES};
use piazza::render::scene_upload::SceneGpu;
use piazza::render::{RenderScene, Renderer, RendererDesc};
use piazza::testing::GpuTest;
use piazza::vk::VkError;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

const W: u32 = 160;
const H: u32 = 90;

/// Aborts the whole test process if `body` takes longer than `limit`: a hang on a fence that
/// never signals would otherwise stall the suite instead of failing it.
fn within<T>(limit: Duration, what: &str, body: impl FnOnce() -> T) -> T {
    let done = Arc::new(AtomicBool::new(false));
    let flag = done.clone();
    let what = what.to_string();
    std::thread::spawn(move || {
        std::thread::sleep(limit);
        if !flag.load(Ordering::SeqCst) {
            eprintln!("{what}: still running after {limit:?}; a frame after a failed one hangs");
            std::process::abort();
        }
    });
    let result = body();
    done.store(true, Ordering::SeqCst);
    result
}

/// The post scene has every pass the frame records: shadows, SSAO, lighting, the post chain.
fn scene(renderer: &mut Renderer) -> RenderScene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/post.jsonc");
    let (scene, assets) = load_scene(&path, None, 2.0).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let uploaded = SceneGpu::upload(renderer, &assets, &scene).unwrap_or_else(|e| panic!("upload: {e}"));
    let mut frame = uploaded.frame(&scene, &assets);
    frame.shadows.map_size = 512;
    frame
}

fn points() -> Vec<FaultPoint> {
    let mut points = vec![FaultPoint::Prepare, FaultPoint::Resources, FaultPoint::Upload, FaultPoint::Submit];
    points.extend(FAULT_PASSES.iter().filter(|p| !matches!(**p, "debug" | "present")).map(|p| FaultPoint::Pass(p)));
    points
}

fn renders_the_same_after_each_fault(frames_in_flight: usize) {
    let gpu = GpuTest::new();
    let desc = RendererDesc { frames_in_flight, ..RendererDesc::headless(W, H) };
    let mut renderer = Renderer::new(&gpu.ctx.device, &desc).expect("renderer");
    // Every pass must be recorded every frame for each fault point to be reached: the shadow
    // cache would leave the shadow pass out of a still frame (tests/gpu_shadow_cache.rs checks
    // the cache's own recovery from a failed frame).
    renderer.set_shadow_cache(false);
    let frame = scene(&mut renderer);
    // The HUD pass is recorded only with text to draw.
    renderer.set_hud(Some("recovery".into()));
    renderer.render_and_wait(&frame).expect("warm-up frame");
    renderer.render_and_wait(&frame).expect("reference frame");
    let reference = renderer.read_target("output").expect("read back");
    gpu.assert_no_validation_errors();

    for point in points() {
        renderer.inject_fault(point);
        let failed = within(Duration::from_secs(60), &format!("{point:?}"), || renderer.render_and_wait(&frame));
        match failed {
            Err(VkError::InjectedFault(at)) => assert_eq!(at, format!("{point:?}")),
            other => panic!("{point:?}: expected the injected fault, got {other:?}"),
        }
        let report =
            within(Duration::from_secs(60), &format!("the frame after {point:?}"), || renderer.render_and_wait(&frame))
                .unwrap_or_else(|e| panic!("the frame after a fault at {point:?} failed: {e}"));
        assert!(
            report.gpu_ms("lighting").is_some(),
            "the frame after {point:?} reports its pass timings: {:?}",
            report.passes
        );
        let after = renderer.read_target("output").expect("read back");
        assert!(after.bytes == reference.bytes, "the frame after a fault at {point:?} differs from the reference");
        gpu.assert_no_validation_errors();
    }
}

#[test]
fn frame_after_a_failed_one_completes_with_one_frame_in_flight() {
    renders_the_same_after_each_fault(1);
}

#[test]
fn frame_after_a_failed_one_completes_with_two_frames_in_flight() {
    renders_the_same_after_each_fault(2);
}

/// A failed frame that had recorded an upload (new HUD text) must not leave the renderer
/// believing the upload happened: the frame after it shows the text it asks for.
#[test]
fn an_upload_recorded_by_a_failed_frame_is_made_again() {
    let gpu = GpuTest::new();
    let mut renderer = Renderer::new(&gpu.ctx.device, &RendererDesc::headless(W, H)).expect("renderer");
    let frame = scene(&mut renderer);
    let render_with = |renderer: &mut Renderer, text: &str, fault: Option<FaultPoint>| {
        renderer.set_hud(Some(text.into()));
        if let Some(point) = fault {
            renderer.inject_fault(point);
            assert!(renderer.render_and_wait(&frame).is_err(), "the injected fault fails the frame");
            return None;
        }
        renderer.render_and_wait(&frame).expect("frame");
        Some(renderer.read_target("output").expect("read back"))
    };
    render_with(&mut renderer, "first text", None);
    let first = render_with(&mut renderer, "first text", None).expect("first");
    let second = render_with(&mut renderer, "second, longer text", None).expect("second");
    assert!(first.bytes != second.bytes, "the two texts must look different for this test to mean anything");
    // The failed frame stages "first text" and records its upload, which never runs.
    render_with(&mut renderer, "first text", Some(FaultPoint::Submit));
    let after = render_with(&mut renderer, "first text", None).expect("after");
    assert!(after.bytes == first.bytes, "the frame after the failure shows stale HUD text");
    gpu.assert_no_validation_errors();
}

#[test]
fn fault_points_parse_as_input_scripts_write_them() {
    assert_eq!(FaultPoint::parse("pass lighting"), Some(FaultPoint::Pass("lighting")));
    assert_eq!(FaultPoint::parse("upload"), Some(FaultPoint::Upload));
    assert_eq!(FaultPoint::parse("pass nosuch"), None);
    assert_eq!(FaultPoint::parse(""), None);
}
