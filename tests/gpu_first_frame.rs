//! The first frame, measured on its pixels: the mesh is where the camera puts it, its lit side is
//! brighter than its far side, and the background shows where nothing is drawn.

use glam::{Mat4, Vec3};
use piazza::assets::builtin_mesh;
use piazza::render::demo::demo_scene;
use piazza::render::{CameraView, DrawObject, Light, Material, RenderScene};
use piazza::testing::pixels::luminance;
use piazza::testing::{assert_golden, GoldenTolerance, GpuTest};

const SKY: Vec3 = Vec3::new(0.2, 0.3, 0.5);
const SPHERE_AT: Vec3 = Vec3::new(0.8, 0.3, 0.0);

/// One sphere of radius 0.75 lit from +X, seen from +Z.
fn sphere_scene(renderer: &mut piazza::render::Renderer) -> piazza::vk::VkResult<RenderScene> {
    let sphere = renderer.add_mesh(&builtin_mesh("sphere").unwrap())?;
    let grey = renderer.add_material("grey", &Material::plain(Vec3::splat(0.8), 0.8, 0.0))?;
    Ok(RenderScene {
        camera: CameraView::look_at(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, 40.0),
        objects: vec![DrawObject {
            mesh: sphere,
            world: Mat4::from_translation(SPHERE_AT) * Mat4::from_scale(Vec3::splat(1.5)),
            material: grey,
            index_range: None,
            cast_shadows: true,
        }],
        lights: vec![Light::directional(Vec3::new(-1.0, 0.0, 0.0), Vec3::ONE, 3.0)],
        ambient: Vec3::splat(0.02),
        sky_color: SKY,
        ..RenderScene::default()
    })
}

#[test]
fn mesh_is_drawn_where_the_camera_projects_it_and_sky_elsewhere() {
    let gpu = GpuTest::new();
    let mut frame = gpu.render(160, 90, sphere_scene);
    let depth = frame.linear("depth");
    let out = frame.linear("output");
    let drawn = |c: glam::Vec4| c.x > 0.0; // reverse-Z: cleared to 0 where nothing was drawn

    // Every corner is untouched background: far depth, and the sky (blue above all) in the image.
    for (x, y) in [(0, 0), (159, 0), (0, 89), (159, 89)] {
        assert!(!drawn(depth.at(x, y)), "corner ({x}, {y}) has depth {:?}", depth.at(x, y));
        let sky = out.at(x, y);
        assert!(sky.z > sky.x && sky.z > 0.05, "corner ({x}, {y}) is {sky:?}, not sky");
    }
    // The drawn pixels' bounding box matches the sphere's projected extent.
    let (cx, cy) = frame.project(SPHERE_AT);
    let (rx, _) = frame.project(SPHERE_AT + Vec3::new(0.75, 0.0, 0.0));
    let radius = rx - cx;
    let (x0, y0, x1, y1) = depth.bounds_where(drawn).expect("nothing was drawn");
    let centre = ((x0 + x1) as f32 / 2.0, (y0 + y1) as f32 / 2.0);
    assert!(
        (centre.0 - cx).abs() < 1.5 && (centre.1 - cy).abs() < 1.5,
        "drawn centre {centre:?}, projected ({cx}, {cy})"
    );
    let drawn_radius = (x1 - x0) as f32 / 2.0;
    // A sphere's silhouette is slightly wider than its projected radius under perspective.
    assert!(drawn_radius >= radius - 1.5 && drawn_radius <= radius * 1.15 + 1.5, "radius {drawn_radius} vs {radius}");
    assert!(cx > 80.0, "the sphere sits right of centre (x = +0.8), drawn at {cx}");
}

#[test]
fn lit_side_is_brighter_than_the_far_side() {
    let gpu = GpuTest::new();
    let mut frame = gpu.render(160, 90, sphere_scene);
    let out = frame.linear("output");
    let (cx, cy) = frame.project(SPHERE_AT);
    let (rx, _) = frame.project(SPHERE_AT + Vec3::new(0.75, 0.0, 0.0));
    let r = rx - cx;
    let lit = luminance(out.patch_mean_around((cx + 0.5 * r) as u32, cy as u32, 4));
    let far = luminance(out.patch_mean_around((cx - 0.5 * r) as u32, cy as u32, 4));
    assert!(lit > 0.3, "lit side luminance {lit}");
    assert!(lit > 5.0 * far, "lit side {lit} should be far brighter than the far side {far}");
}

#[test]
fn every_pass_is_timed_by_name() {
    let gpu = GpuTest::new();
    let frame = gpu.render(64, 36, sphere_scene);
    for pass in ["gbuffer", "lighting", "post", "post/tonemap"] {
        let ms = frame.report.gpu_ms(pass).unwrap_or_else(|| panic!("no timing for {pass}: {:?}", frame.report.passes));
        assert!(ms > 0.0 && ms < 1000.0, "{pass}: {ms} ms");
    }
    let post = frame.report.gpu_ms("post").unwrap();
    assert!(frame.report.gpu_ms("post/tonemap").unwrap() <= post, "a child span lies inside its parent");
}

#[test]
fn mirrored_object_is_drawn_with_its_faces_the_right_way_round() {
    // Negative scale flips the winding; without flipping the front face the sphere would show its
    // inside (the far hemisphere, lit from behind) or vanish.
    let gpu = GpuTest::new();
    let mut plain = gpu.render(160, 90, sphere_scene);
    let mut mirrored = gpu.render(160, 90, |r| {
        let mut s = sphere_scene(r)?;
        s.objects[0].world *= Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0));
        Ok(s)
    });
    let (a, b) = (plain.linear("output"), mirrored.linear("output"));
    let (cx, cy) = plain.project(SPHERE_AT);
    let lit_a = luminance(a.patch_mean_around(cx as u32 + 8, cy as u32, 4));
    let lit_b = luminance(b.patch_mean_around(cx as u32 + 8, cy as u32, 4));
    assert!((lit_a - lit_b).abs() < 0.02, "mirroring a sphere changes its shading: {lit_a} vs {lit_b}");
}

#[test]
fn demo_scene_matches_its_golden_image() {
    let gpu = GpuTest::for_goldens();
    let mut frame = gpu.render(320, 180, |r| demo_scene(r, 0.0));
    assert_golden("demo_320x180", &frame.pixels("output"), GoldenTolerance::default());
}
