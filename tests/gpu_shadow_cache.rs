//! Cached shadow maps (`render::shadow::cache`): a shadow view is re-rendered only when its view
//! or a caster inside it changed, and the image is always the one re-rendering every view every
//! frame draws, byte for byte: on a still scene, with a caster moving inside some views and not
//! others, with the camera moving (the cascades follow it, the spot and point maps do not), and
//! after a failed frame.

use piazza::app::headless::load_scene;
use piazza::render::gpu_cull::CullingMode;
use piazza::render::scene_upload::SceneGpu;
use piazza::render::shadow::cache::CacheOutcome;
use piazza::render::{Renderer, RendererDesc};
use piazza::scene::Scene;
use piazza::testing::GpuTest;
use std::path::PathBuf;

const W: u32 = 160;
const H: u32 = 90;

/// A sun with two cascades, a spot light aimed at the left of the floor, a point light on the
/// right, a still crate in the spot's cone, and a spinning cube in the middle, lit by the sun
/// and the lamp but outside the spot's cone. 2 cascades + 1 spot + 6 cube faces = 9 views.
const SCENE: &str = r#"{"name": "shadow-cache", "settings": {"shadow_map_size": 256, "cascades": 2},
  "materials": {"grey": {"albedo": [0.6, 0.6, 0.6]}, "red": {"albedo": [0.8, 0.2, 0.1]}},
  "objects": [
    {"name": "camera", "position": [0, 5, 10], "look_at": [0, 0, 0], "camera": {"fov": 55}},
    {"name": "sun", "rotation": [-50, 30, 0], "light": {"type": "directional", "intensity": 2.0, "shadows": true}},
    {"name": "spot", "position": [-6, 5, 0], "look_at": [-6, 0, 0],
     "light": {"type": "spot", "intensity": 80, "range": 10, "inner_angle": 15, "outer_angle": 20, "shadows": true}},
    {"name": "lamp", "position": [4, 2, 0], "light": {"type": "point", "intensity": 10, "range": 8, "shadows": true}},
    {"name": "floor", "position": [0, -0.05, 0], "scale": [20, 0.1, 20], "mesh": "builtin:cube", "material": "grey"},
    {"name": "crate", "position": [-6, 0.5, 0], "mesh": "builtin:cube", "material": "grey"},
    {"name": "spinner", "position": [1, 1, 0], "mesh": "builtin:cube", "material": "red", "behaviours": [{"spin": {"speed": 90}}]}
  ]}"#;

fn scene_path() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("piazza-shadow-cache-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("shadow-cache.jsonc");
    std::fs::write(&path, SCENE).unwrap();
    path
}

fn renderer(gpu: &GpuTest, cache: bool) -> Renderer {
    let mut r =
        Renderer::new(&gpu.ctx.device, &RendererDesc { frames_in_flight: 2, ..RendererDesc::headless(W, H) }).unwrap();
    r.set_culling_mode(CullingMode::Gpu);
    r.set_shadow_cache(cache);
    r
}

/// Renders `scene` with a cached and an uncached renderer, checks they draw the same, and
/// returns what the cache did.
fn frame(
    (cached, cached_gpu): &mut (Renderer, SceneGpu),
    (fresh, fresh_gpu): &mut (Renderer, SceneGpu),
    scene: &Scene,
    assets: &piazza::assets::Assets,
    what: &str,
) -> CacheOutcome {
    let outcome = cached.render_and_wait(&cached_gpu.frame(scene, assets)).unwrap().shadow_views;
    let every = fresh.render_and_wait(&fresh_gpu.frame(scene, assets)).unwrap().shadow_views;
    assert_eq!(every.kept, 0, "{what}: the uncached renderer kept a map");
    assert_eq!(every.rendered, outcome.rendered + outcome.kept, "{what}: the two planned different views");
    let (a, b) = (cached.read_target("output").unwrap(), fresh.read_target("output").unwrap());
    assert!(a.bytes == b.bytes, "{what}: the cached maps drew another image than re-rendered ones");
    outcome
}

#[test]
fn shadow_views_rerender_only_when_their_view_or_a_caster_in_them_changed_and_the_image_is_the_same() {
    let gpu = GpuTest::new();
    let (mut scene, assets) = load_scene(&scene_path(), None, 0.0).unwrap();
    let mut cached = renderer(&gpu, true);
    let cached_gpu = SceneGpu::upload(&mut cached, &assets, &scene).unwrap();
    let mut fresh = renderer(&gpu, false);
    let fresh_gpu = SceneGpu::upload(&mut fresh, &assets, &scene).unwrap();
    let (mut c, mut f) = ((cached, cached_gpu), (fresh, fresh_gpu));
    let views = 9;

    let first = frame(&mut c, &mut f, &scene, &assets, "first frame");
    assert_eq!(first, CacheOutcome { rendered: views, kept: 0, deferred: 0 }, "the first frame renders every view");
    for n in 0..2 {
        let still = frame(&mut c, &mut f, &scene, &assets, "still frame");
        assert_eq!(still, CacheOutcome { rendered: 0, kept: views, deferred: 0 }, "still frame {n} re-rendered a map");
    }

    // The spinner turns: it is in both cascades and in the lamp's faces, not in the spot's cone.
    scene.advance_to(0.25);
    let spun = frame(&mut c, &mut f, &scene, &assets, "spinning caster");
    // Rendered: the two cascades and the lamp's -x face (the spinner is 3 m to the lamp's -x);
    // kept: the spot's map and the lamp's five other faces.
    assert_eq!(
        spun,
        CacheOutcome { rendered: 3, kept: 6, deferred: 0 },
        "views touched by the spinner, and only those"
    );
    let spot = piazza::render::shadow::plan::ShadowTarget::Layer(2);
    assert!(
        c.0.shadow_plan().renders.iter().any(|r| r.target == spot && r.light == "light1"),
        "the spot's map is layer 2 (after the sun's two cascades): {:?}",
        c.0.shadow_plan().renders
    );

    // The camera moves: the cascades follow it, the spot's and the lamp's views do not.
    let camera = scene.find("camera").expect("the scene has a camera");
    scene.hierarchy_mut().set_local_position(camera, glam::Vec3::new(1.0, 5.0, 10.0));
    let moved = frame(&mut c, &mut f, &scene, &assets, "moved camera");
    assert_eq!(
        moved,
        CacheOutcome { rendered: 2, kept: views - 2, deferred: 0 },
        "only the two cascades follow the camera"
    );

    // A failed frame leaves the maps' contents unknown: the next frame renders every view.
    c.0.inject_fault(piazza::render::recovery::FaultPoint::Submit);
    assert!(c.0.render_and_wait(&c.1.frame(&scene, &assets)).is_err(), "the injected fault failed the frame");
    let after = frame(&mut c, &mut f, &scene, &assets, "after a failed frame");
    assert_eq!(after, CacheOutcome { rendered: views, kept: 0, deferred: 0 }, "a failed frame's maps were trusted");
}

/// The one exception to bit for bit: a sun turned by less than half a cascade texel's worth keeps
/// its cascades (sampled with the views they were rendered with), and one turned further renders
/// them again. The kept frame is within a texel's shift of re-rendering every map.
#[test]
fn a_sun_that_turns_a_little_keeps_its_cascades_and_one_that_turns_further_renders_them() {
    let gpu = GpuTest::new();
    let (scene, assets) = load_scene(&scene_path(), None, 0.0).unwrap();
    let mut cached = renderer(&gpu, true);
    let cached_gpu = SceneGpu::upload(&mut cached, &assets, &scene).unwrap();
    let mut fresh = renderer(&gpu, false);
    let fresh_gpu = SceneGpu::upload(&mut fresh, &assets, &scene).unwrap();
    let base = cached_gpu.frame(&scene, &assets);
    let sun = base.lights.iter().position(|l| matches!(l.kind, piazza::render::LightKind::Directional)).unwrap();
    let turned = |degrees: f32| {
        let mut frame = base.clone();
        let turn = glam::Quat::from_rotation_y(degrees.to_radians());
        frame.lights[sun].direction = turn * frame.lights[sun].direction;
        frame
    };
    for _ in 0..2 {
        cached.render_and_wait(&base).unwrap();
    }
    // 0.002 degrees: the sun's two cascades drift by a fraction of a texel.
    let kept = cached.render_and_wait(&turned(0.002)).unwrap().shadow_views;
    assert_eq!(
        kept,
        CacheOutcome { rendered: 0, kept: 9, deferred: 0 },
        "a hundredth of a texel's turn re-rendered a map"
    );
    fresh.render_and_wait(&fresh_gpu.frame(&scene, &assets)).unwrap();
    fresh.render_and_wait(&turned(0.002)).unwrap();
    let (a, b) = (cached.read_target("output").unwrap(), fresh.read_target("output").unwrap());
    let off = a.bytes.iter().zip(&b.bytes).filter(|(x, y)| x.abs_diff(**y) > 8).count();
    assert!(off * 1000 < a.bytes.len(), "the kept maps drew {off} channel values off by more than 8");
    // Two degrees: well past half a texel; both cascades render, the spot and lamp keep theirs.
    let rendered = cached.render_and_wait(&turned(2.0)).unwrap().shadow_views;
    assert_eq!(rendered, CacheOutcome { rendered: 2, kept: 7, deferred: 0 }, "a two-degree turn kept a cascade");
    gpu.assert_no_validation_errors();
}

/// A refresh budget (`Renderer::set_shadow_budget`): of the cascades a turning sun makes due, at
/// most N render a frame, the longest-waiting first; the others are sampled with their maps'
/// views until their turn (the frame is then close to re-rendering every map, and once every
/// cascade has had its turn, identical). A camera move that uncovers a cascade renders it
/// whatever the budget, and no cascade waits more than `MAX_AGE` frames.
#[test]
fn a_refresh_budget_spreads_due_cascades_over_frames_and_never_leaves_one_uncovered_or_too_old() {
    use piazza::render::shadow::cache::MAX_AGE;
    let gpu = GpuTest::new();
    let (mut scene, assets) = load_scene(&scene_path(), None, 0.0).unwrap();
    let mut cached = renderer(&gpu, true);
    cached.set_shadow_budget(Some(1));
    let cached_gpu = SceneGpu::upload(&mut cached, &assets, &scene).unwrap();
    let mut fresh = renderer(&gpu, false);
    // Uploaded in the same order, so the cached renderer's frames name the same objects here.
    let _fresh_gpu = SceneGpu::upload(&mut fresh, &assets, &scene).unwrap();
    let base = cached_gpu.frame(&scene, &assets);
    let sun = base.lights.iter().position(|l| matches!(l.kind, piazza::render::LightKind::Directional)).unwrap();
    let turned = |frame: &piazza::render::scene_input::RenderScene, degrees: f32| {
        let mut frame = frame.clone();
        frame.lights[sun].direction = glam::Quat::from_rotation_y(degrees.to_radians()) * frame.lights[sun].direction;
        frame
    };
    let outcome = |o: (u32, u32, u32)| CacheOutcome { rendered: o.0, kept: o.1, deferred: o.2 };
    let differs = |a: &piazza::render::readback::Pixels, b: &piazza::render::readback::Pixels| {
        a.bytes.iter().zip(&b.bytes).filter(|(x, y)| x.abs_diff(**y) > 8).count()
    };
    for _ in 0..2 {
        cached.render_and_wait(&base).unwrap();
    }

    // A two-degree turn makes both cascades due: the nearer renders, the farther waits.
    let sun_2 = turned(&base, 2.0);
    let first = cached.render_and_wait(&sun_2).unwrap().shadow_views;
    assert_eq!(first, outcome((1, 8, 1)), "budget 1: one cascade renders, the other waits");
    fresh.render_and_wait(&sun_2).unwrap();
    let (a, b) = (cached.read_target("output").unwrap(), fresh.read_target("output").unwrap());
    // The waiting cascade is the far one: it lags two degrees, over part of the floor at most.
    let off = differs(&a, &b);
    assert!(off * 20 < a.bytes.len(), "the waiting cascade changed {off} of {} channel values", a.bytes.len());
    // Next frame it has its turn, and the picture is the re-rendered one exactly.
    let second = cached.render_and_wait(&sun_2).unwrap().shadow_views;
    assert_eq!(second, outcome((1, 8, 0)), "the waiting cascade renders next");
    fresh.render_and_wait(&sun_2).unwrap();
    let (a, b) = (cached.read_target("output").unwrap(), fresh.read_target("output").unwrap());
    assert_eq!(differs(&a, &b), 0, "every cascade had its turn, yet the image differs");

    // The camera moves far: neither cascade's map covers its slice any more, so both render.
    let camera = scene.find("camera").expect("the scene has a camera");
    scene.hierarchy_mut().set_local_position(camera, glam::Vec3::new(8.0, 5.0, 2.0));
    let moved = turned(&cached_gpu.frame(&scene, &assets), 4.0);
    let uncovered = cached.render_and_wait(&moved).unwrap().shadow_views;
    assert_eq!(uncovered, outcome((2, 7, 0)), "an uncovered cascade waited for the budget");

    // Budget 0: due cascades wait, but never past MAX_AGE frames.
    cached.set_shadow_budget(Some(0));
    let mut degrees = 4.0;
    for n in 1..=MAX_AGE {
        degrees += 2.0;
        let waited = cached.render_and_wait(&turned(&moved, degrees - 4.0)).unwrap().shadow_views;
        assert_eq!(waited, outcome((0, 9, 2)), "frame {n} of a budget of 0 rendered a cascade");
    }
    let overdue = cached.render_and_wait(&turned(&moved, degrees - 2.0)).unwrap().shadow_views;
    assert_eq!(overdue, outcome((2, 7, 0)), "cascades waited past MAX_AGE");
    gpu.assert_no_validation_errors();
}
