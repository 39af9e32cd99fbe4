//! Property tests of frame preparation on scenes of any size (issue 37), CPU only: random scenes
//! of 1 to 1 000 objects with positions and scales over 1e-4 to 1e7, random cameras (inside
//! objects, looking straight up or down, near planes from 1e-5 to 10, perspective and
//! orthographic), random lights (directions straight down and up included, ranges, cone angles)
//! and screen sizes. Each case runs what `FramePrep::prepare` runs on the CPU (the shadow plan,
//! the GPU lights, the light tiles, frustum culling, the draw sort keys) and checks that nothing
//! panics, every matrix and light is finite, and every cascade's box covers its slice of the
//! view (to within the texel its snapping moves it, and the resolution f32 has there). The
//! second property loads random scene files through the scene loader and checks the framing
//! camera.
//!
//! Deterministic (a fixed seed), so CI sees the same cases; `PIAZZA_PROPTEST_CASES=N` runs more.

use glam::{Mat4, Quat, Vec3, Vec3Swizzles, Vec4};
use piazza::assets::{Aabb, Assets};
use piazza::render::cull::{AabbSoa, Frustum};
use piazza::render::draw_list::{KeyIds, SortKey};
use piazza::render::frame_prep::FramePrep;
use piazza::render::scene_input::{
    CameraView, DrawObject, Light, LightKind, MaterialId, MeshId, RenderScene, ShadowSettings,
};
use piazza::render::shadow::views::{project, MIN_NEAR};
use piazza::scene::camera::Projection;
use piazza::scene::{Scene, ScriptRegistry};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestRng, TestRunner};
use std::path::Path;

/// Cases per property in `make test`: thousands, in a few seconds.
const DEFAULT_CASES: u32 = 2000;

fn cases() -> u32 {
    std::env::var("PIAZZA_PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(DEFAULT_CASES)
}

fn runner(cases: u32) -> TestRunner {
    let config = Config { cases, failure_persistence: None, ..Config::default() };
    TestRunner::new_with_rng(config, TestRng::deterministic_rng(RngAlgorithm::ChaCha))
}

/// A magnitude spread evenly over the decades from `lo` to `hi`.
fn decades(lo: f32, hi: f32) -> impl Strategy<Value = f32> {
    (lo.ln()..hi.ln()).prop_map(f32::exp)
}

/// A coordinate: either sign, any magnitude up to `hi` (0 included).
fn coordinate(hi: f32) -> impl Strategy<Value = f32> {
    prop_oneof![1 => Just(0.0f32), 6 => (decades(1e-4, hi), any::<bool>()).prop_map(|(m, neg)| if neg { -m } else { m })]
}

fn point(hi: f32) -> impl Strategy<Value = Vec3> {
    (coordinate(hi), coordinate(hi), coordinate(hi)).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

/// A direction: random, or one of the axes (straight down and straight up among them).
fn direction() -> impl Strategy<Value = Vec3> {
    let axis = prop_oneof![Just(Vec3::NEG_Y), Just(Vec3::Y), Just(Vec3::X), Just(Vec3::NEG_Z)];
    let random = (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0).prop_map(|(x, y, z)| Vec3::new(x, y, z));
    prop_oneof![1 => axis, 3 => random].prop_map(|d| d.try_normalize().unwrap_or(Vec3::NEG_Y))
}

#[derive(Clone, Debug)]
struct Object {
    position: Vec3,
    scale: f32,
    rotation: Quat,
}

fn object() -> impl Strategy<Value = Object> {
    (point(1e7), decades(1e-4, 1e7), direction(), -3.2f32..3.2).prop_map(|(position, scale, axis, angle)| Object {
        position,
        scale,
        rotation: Quat::from_axis_angle(axis, angle),
    })
}

#[derive(Clone, Debug)]
struct CameraCase {
    /// `None`: inside the first object (at its centre).
    eye: Option<Vec3>,
    forward: Vec3,
    near: f32,
    /// Far over near.
    depth_ratio: f32,
    fov_y: f32,
    /// `Some(height)`: orthographic.
    ortho_height: Option<f32>,
}

fn camera() -> impl Strategy<Value = CameraCase> {
    (
        prop_oneof![1 => Just(None), 3 => point(1e7).prop_map(Some)],
        direction(),
        decades(1e-5, 10.0),
        decades(1.001, 1e9),
        0.01f32..3.1,
        prop_oneof![4 => Just(None), 1 => decades(1e-4, 1e7).prop_map(Some)],
    )
        .prop_map(|(eye, forward, near, depth_ratio, fov_y, ortho_height)| CameraCase {
            eye,
            forward,
            near,
            depth_ratio,
            fov_y,
            ortho_height,
        })
}

fn light() -> impl Strategy<Value = Light> {
    let colour = Vec3::ONE;
    let kind = prop_oneof![
        Just(None),
        decades(1e-4, 1e7).prop_map(|range| Some(LightKind::Point { range })),
        (decades(1e-4, 1e7), 0.0f32..1.6, 0.0f32..1.0).prop_map(|(range, outer, inner)| Some(LightKind::Spot {
            range,
            inner_angle: outer * inner,
            outer_angle: outer
        })),
    ];
    (kind, point(1e7), direction(), any::<bool>()).prop_map(move |(kind, position, dir, shadows)| {
        let mut l = match kind {
            None => Light::directional(dir, colour, 1.0),
            Some(kind) => Light::new(kind, position, dir, colour, 1.0),
        };
        l.shadows = shadows;
        l
    })
}

#[derive(Clone, Debug)]
struct Case {
    objects: Vec<Object>,
    camera: CameraCase,
    lights: Vec<Light>,
    shadows: ShadowSettings,
    extent: (u32, u32),
}

fn case() -> impl Strategy<Value = Case> {
    let shadows = (prop::sample::select(vec![16u32, 256, 512, 2048, 4096]), 1u32..=4, decades(1e-4, 1e7))
        .prop_map(|(map_size, cascades, distance)| ShadowSettings { map_size, cascades, filter: 2, distance });
    let sizes = prop_oneof![Just(1u32), 1u32..4096];
    (
        prop::collection::vec(object(), 1..=1000),
        camera(),
        prop::collection::vec(light(), 0..=6),
        shadows,
        (sizes.clone(), sizes),
    )
        .prop_map(|(objects, camera, lights, shadows, extent)| Case { objects, camera, lights, shadows, extent })
}

fn render_scene(case: &Case) -> RenderScene {
    let objects = case
        .objects
        .iter()
        .map(|o| DrawObject {
            mesh: MeshId(0),
            world: Mat4::from_scale_rotation_translation(Vec3::splat(o.scale), o.rotation, o.position),
            material: MaterialId(0),
            index_range: None,
            cast_shadows: true,
        })
        .collect();
    let c = &case.camera;
    let eye = c.eye.unwrap_or(case.objects[0].position);
    let up = if c.forward.y.abs() > 0.999 { Vec3::Z } else { Vec3::Y };
    let world = Mat4::look_to_rh(eye, c.forward, up).inverse();
    let far = c.near * c.depth_ratio;
    let projection = match c.ortho_height {
        Some(height) => Projection::Orthographic { height, near: c.near, far },
        None => Projection::Perspective { fov_y: c.fov_y, near: c.near, far },
    };
    RenderScene {
        camera: CameraView { world, projection },
        objects,
        lights: case.lights.clone(),
        shadows: case.shadows,
        ..RenderScene::default()
    }
}

/// The unit cube (the bounds of the builtin meshes) under each object's transform.
fn bounds(scene: &RenderScene) -> (AabbSoa, Aabb) {
    let unit = Aabb { min: Vec3::splat(-0.5), max: Vec3::splat(0.5) };
    let mut soa = AabbSoa::with_capacity(scene.objects.len());
    let mut all = Aabb::EMPTY;
    for o in &scene.objects {
        let b = unit.transformed(&o.world);
        soa.push(&b);
        all = all.union(&b);
    }
    (soa, all)
}

fn finite_matrix(m: &Mat4) -> bool {
    m.to_cols_array().iter().all(|v| v.is_finite())
}

fn finite_vec4(v: Vec4) -> bool {
    v.is_finite()
}

#[derive(Default)]
struct Counts {
    cases: u32,
    objects: u64,
    cascades: u64,
    cascades_checked: u64,
    spot_and_point_views: u64,
}

fn check(case: &Case, counts: &mut Counts) -> Result<(), TestCaseError> {
    let scene = render_scene(case);
    let (soa, scene_bounds) = bounds(&scene);
    let extent = ash::vk::Extent2D { width: case.extent.0, height: case.extent.1 };
    let aspect = extent.width as f32 / extent.height as f32;
    let mut prep = FramePrep::default();
    prep.prepare_lights(&scene, &scene_bounds, extent);

    let view_proj = scene.camera.view_projection(aspect);
    prop_assert!(finite_matrix(&view_proj), "camera view-projection not finite: {view_proj}");
    let frustum = Frustum::from_view_projection(&view_proj);
    prop_assert!(frustum.planes.iter().all(|p| finite_vec4(*p)), "frustum planes: {:?}", frustum.planes);
    let mut visible = Vec::new();
    frustum.visible_indices(&soa, &mut visible);
    prop_assert!(visible.iter().all(|&i| (i as usize) < scene.objects.len()));
    // The draw sort key takes every visible object's view depth.
    let view = scene.camera.view();
    for &i in &visible {
        let depth = -view.transform_point3(scene.objects[i as usize].world.w_axis.truncate()).z;
        let ids = KeyIds { pass: 1, pipeline: 0, material: 0, mesh: 0 };
        prop_assert!(SortKey::opaque(ids, depth).is_ok(), "sort key for depth {depth}");
    }

    let plan = &prep.shadow_plan;
    prop_assert_eq!(plan.light_slots.len(), scene.lights.len());
    for v in &plan.views {
        prop_assert!(finite_matrix(&v.view_proj), "shadow view not finite: {}", v.view_proj);
        prop_assert!(finite_vec4(v.params), "shadow view params: {}", v.params);
    }
    for l in &prep.lights {
        prop_assert!(
            finite_vec4(l.position_range) && finite_vec4(l.direction_kind) && finite_vec4(l.cone),
            "light not finite: {l:?}"
        );
    }
    let (tiles_x, tiles_y) = (extent.width.div_ceil(16).max(1), extent.height.div_ceil(16).max(1));
    for (x, y) in [(0, 0), (tiles_x - 1, tiles_y - 1), (tiles_x / 2, tiles_y / 2)] {
        prop_assert!(prep.light_tiles.lights_of(x, y).iter().all(|&i| (i as usize) < scene.lights.len()));
    }

    // Every cascade holds its slice of the view: the slice's corners project inside the map and
    // inside its depth range, to what f32 resolves at the camera's distance from the origin.
    if let Projection::Perspective { fov_y, near, .. } = scene.camera.projection {
        let (tan_y, tan_x) = ((fov_y * 0.5).tan(), (fov_y * 0.5).tan() * aspect);
        for (light, &(first, count)) in scene.lights.iter().zip(&plan.light_slots) {
            if !matches!(light.kind, LightKind::Directional) || count <= 0.0 {
                if count > 0.0 {
                    counts.spot_and_point_views += count as u64;
                }
                continue;
            }
            let mut slice_near = near.max(MIN_NEAR);
            for view in &plan.views[first as usize..(first + count) as usize] {
                let split_far = view.params.y;
                counts.cascades += 1;
                let radius = view.params.x * case.shadows.map_size.max(16) as f32 * 0.5;
                let reach = scene.camera.position().length() + split_far * (1.0 + tan_x + tan_y);
                // Snapping to whole texels moves the map by under a texel (2 / size in NDC) on
                // each axis, so the slice is held to within that (src/render/prep/shadow_views.rs).
                let snap = 2.0 / case.shadows.map_size.max(16) as f32;
                let tolerance = 1e-3 + 16.0 * f32::EPSILON * reach / radius;
                if tolerance < 0.05 {
                    counts.cascades_checked += 1;
                    for d in [slice_near, split_far] {
                        for (sx, sy) in [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)] {
                            let p = scene.camera.world.transform_point3(Vec3::new(sx * tan_x * d, sy * tan_y * d, -d));
                            let ndc = project(&view.view_proj, p);
                            prop_assert!(
                                ndc.xy().abs().max_element() <= 1.0 + snap + tolerance,
                                "slice corner {p} at {d} outside its cascade (to {split_far}): {ndc}"
                            );
                            prop_assert!(
                                ndc.z >= -tolerance && ndc.z <= 1.0 + tolerance,
                                "slice corner {p} outside the cascade's depth range: {ndc}"
                            );
                        }
                    }
                }
                slice_near = split_far;
            }
        }
    }
    counts.cases += 1;
    counts.objects += scene.objects.len() as u64;
    Ok(())
}

#[test]
fn frame_preparation_is_finite_and_each_cascade_covers_its_slice_for_any_finite_scene() {
    let cases = cases();
    let counts = std::cell::RefCell::new(Counts::default());
    runner(cases)
        .run(&case(), |c| check(&c, &mut counts.borrow_mut()))
        .unwrap_or_else(|e| panic!("frame preparation: {e}"));
    let c = counts.into_inner();
    piazza::testing::report(&format!(
        "frame preparation: {} random scenes ({} objects), {} cascades ({} checked for coverage within f32's \
         resolution), {} spot and point views: none panicked, all finite",
        c.cases, c.objects, c.cascades, c.cascades_checked, c.spot_and_point_views
    ));
    assert_eq!(c.cases, cases);
    assert!(
        c.cascades_checked * 2 > c.cascades,
        "too few cascades were checked: {} of {}",
        c.cascades_checked,
        c.cascades
    );
}

/// A scene file of builtin cubes at `objects` (position, scale), with no camera, as text.
fn scene_text(objects: &[(Vec3, f32)]) -> String {
    let list: Vec<String> = objects
        .iter()
        .enumerate()
        .map(|(i, (p, s))| {
            format!(
                r#"{{ "name": "o{i}", "mesh": "builtin:cube", "position": [{:e}, {:e}, {:e}], "scale": {s:e} }}"#,
                p.x, p.y, p.z
            )
        })
        .collect();
    format!(r#"{{ "objects": [ {} ] }}"#, list.join(",\n"))
}

#[test]
fn the_framing_camera_sees_every_scene_from_a_tenth_of_a_millimetre_to_ten_thousand_kilometres() {
    let cases = (cases() / 4).max(1);
    let registry = ScriptRegistry::builtin();
    let objects = prop::collection::vec((point(1e7), decades(1e-4, 1e7)), 1..=40);
    let (checked, unresolved) = (std::cell::Cell::new(0u32), std::cell::Cell::new(0u32));
    runner(cases)
        .run(&objects, |objects| {
            let mut assets = Assets::new();
            let text = scene_text(&objects);
            let scene = Scene::from_str(Path::new("random.jsonc"), &text, &mut assets, &registry)
                .map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
            let (center, radius) = scene.bounding_sphere(&assets);
            prop_assert!(center.is_finite() && radius.is_finite() && radius > 0.0);
            let camera = scene.camera(&assets);
            let (near, far) = (camera.camera.near(), camera.camera.far());
            prop_assert!(near > 0.0 && far > near && far.is_finite(), "near {near}, far {far}");
            let view_proj = camera.camera.projection_matrix(16.0 / 9.0) * camera.world.inverse();
            prop_assert!(finite_matrix(&view_proj));
            // f32 world positions carry 7 digits: a model smaller than a ten-thousandth of its
            // distance from the origin is below what they resolve there (camera-relative
            // coordinates would lift this; issue 37's note), so its framing is not measured.
            if radius < center.length() * 1e-4 {
                unresolved.set(unresolved.get() + 1);
                return Ok(());
            }
            // The sphere's centre is in view, between the planes.
            let ndc = project(&view_proj, center);
            prop_assert!(ndc.x.abs() <= 1e-3 && ndc.y.abs() <= 1e-3, "centre off the view's axis: {ndc}");
            prop_assert!(ndc.z > 0.0 && ndc.z < 1.0, "centre outside the depth range: {ndc}");
            // The whole sphere is between the planes.
            let distance = (camera.world.w_axis.truncate() - center).length();
            prop_assert!(near <= distance - radius * 0.999 && far >= distance + radius * 0.999);
            checked.set(checked.get() + 1);
            Ok(())
        })
        .unwrap_or_else(|e| panic!("framing camera: {e}"));
    piazza::testing::report(&format!(
        "framing camera: {} random scenes (1 to 40 cubes, 1e-4 to 1e7), all finite; {} framed between its planes, \
         {} smaller than f32 resolves where they are",
        cases,
        checked.get(),
        unresolved.get()
    ));
    assert_eq!(checked.get() + unresolved.get(), cases);
    assert!(checked.get() > cases / 2, "too few scenes were measured: {}", checked.get());
}

#[test]
fn a_bare_models_shadows_and_ssao_follow_its_size() {
    use piazza::scene::model_scene::model_scene;
    let dir = std::env::temp_dir().join(format!("piazza-model-size-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let registry = ScriptRegistry::builtin();
    for size in [1e-4f32, 1e-2, 1.0, 1e2, 1e5] {
        let h = size * 0.5;
        let path = dir.join(format!("cube-{size:e}.obj"));
        let mut obj = String::new();
        for i in 0..8 {
            let c = |bit: usize| if i & bit == 0 { -h } else { h };
            obj += &format!("v {:e} {:e} {:e}\n", c(1), c(2), c(4));
        }
        obj += "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n";
        std::fs::write(&path, obj).unwrap();
        let mut assets = Assets::new();
        let scene = model_scene(&path, &mut assets, &registry).unwrap_or_else(|e| panic!("{e}"));
        let (_, radius) = scene.bounding_sphere(&assets);
        let want_radius = 3f32.sqrt() * h;
        assert!((radius / want_radius - 1.0).abs() < 1e-5, "{size}: radius {radius}, want {want_radius}");
        let camera = scene.camera(&assets);
        // The cascades reach the back of the model and no further than the camera sees.
        let distance = (camera.world.w_axis.truncate()).length();
        assert!(scene.settings.shadow_distance >= distance + radius, "{size}: {}", scene.settings.shadow_distance);
        assert_eq!(scene.settings.shadow_distance, camera.camera.far());
        assert!(camera.camera.near() < distance - radius, "{size}: the near plane cuts the model");
        assert!(
            (scene.settings.ssao.radius / radius - 0.25).abs() < 1e-5,
            "{size}: SSAO radius {}",
            scene.settings.ssao.radius
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}
