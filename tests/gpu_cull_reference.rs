//! GPU culling against the CPU culler (src/render/prep/cull.rs, itself checked against brute force):
//! the objects the compute pass drew, read back from its indirect commands, are exactly the
//! ones the CPU keeps, for the camera and for every shadow view, on random scenes, adversarial
//! boxes and the shipped culling ring; and the images are the same either way.

use glam::{Mat4, Quat, Vec3};
use piazza::app::headless::load_scene;
use piazza::assets::builtin_mesh;
use piazza::render::cull::{AabbSoa, Frustum};
use piazza::render::gpu_cull::CullingMode;
use piazza::render::scene_upload::SceneGpu;
use piazza::render::{CameraView, DrawObject, Light, Material, RenderScene, Renderer, RendererDesc};
use piazza::scene::camera::Projection;
use piazza::testing::GpuTest;
use piazza::vk::VkResult;
use std::collections::BTreeSet;

const W: u32 = 160;
const H: u32 = 90;

use piazza::testing::Lcg;

fn lit(camera: CameraView, objects: Vec<DrawObject>) -> RenderScene {
    RenderScene {
        camera,
        objects,
        lights: vec![{
            let mut sun = Light::directional(Vec3::new(-0.4, -1.0, -0.3), Vec3::ONE, 3.0);
            sun.shadows = true;
            sun
        }],
        ambient: Vec3::splat(0.1),
        sky_color: Vec3::new(0.3, 0.4, 0.6),
        ..RenderScene::default()
    }
}

/// 600 objects (cubes, spheres, tori; some mirrored) scattered in a 60 m cube around a camera
/// looking somewhere random.
fn random_scene(r: &mut Renderer, seed: u64) -> VkResult<RenderScene> {
    let mut rng = Lcg(seed);
    let meshes = [
        r.add_mesh(&builtin_mesh("cube").unwrap())?,
        r.add_mesh(&builtin_mesh("sphere").unwrap())?,
        r.add_mesh(&builtin_mesh("torus").unwrap())?,
    ];
    let materials = [
        r.add_material("warm", &Material::plain(Vec3::new(0.8, 0.4, 0.2), 0.5, 0.0))?,
        r.add_material("cool", &Material::plain(Vec3::new(0.2, 0.4, 0.8), 0.5, 0.0))?,
    ];
    let mut objects = Vec::new();
    for i in 0..600 {
        let p = Vec3::new(rng.range(-30.0, 30.0), rng.range(-30.0, 30.0), rng.range(-30.0, 30.0));
        let axis = Vec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)).normalize_or(Vec3::Y);
        let mut scale = Vec3::new(rng.range(0.2, 3.0), rng.range(0.2, 3.0), rng.range(0.2, 3.0));
        if i % 7 == 0 {
            scale.x = -scale.x;
        }
        let world = Mat4::from_scale_rotation_translation(scale, Quat::from_axis_angle(axis, rng.range(0.0, 6.0)), p);
        objects.push(DrawObject {
            mesh: meshes[i % 3],
            world,
            material: materials[i % 2],
            index_range: None,
            cast_shadows: true,
        });
    }
    let eye = Vec3::new(rng.range(-5.0, 5.0), rng.range(-5.0, 5.0), rng.range(-5.0, 5.0));
    let target = eye + Vec3::new(rng.range(-1.0, 1.0), rng.range(-0.5, 0.5), rng.range(-1.0, 1.0));
    let mut camera = CameraView::look_at(eye, target, 50.0);
    camera.projection = Projection::Perspective { fov_y: rng.range(30.0, 90.0).to_radians(), near: 0.1, far: 40.0 };
    Ok(lit(camera, objects))
}

/// The boxes of cull.rs's adversarial cases, as scaled cubes: behind the camera, straddling the
/// near plane, enclosing the camera, enclosing the frustum, beyond far, flat slivers, boxes just
/// outside each side plane and just inside.
fn adversarial_scene(r: &mut Renderer) -> VkResult<RenderScene> {
    let cube = r.add_mesh(&builtin_mesh("cube").unwrap())?;
    let m = r.add_material("grey", &Material::plain(Vec3::splat(0.6), 0.5, 0.0))?;
    let boxed = |min: [f32; 3], max: [f32; 3]| {
        let (min, max) = (Vec3::from(min), Vec3::from(max));
        // The unit cube's box is [-0.5, 0.5]^3; slivers keep a tiny thickness.
        let world = Mat4::from_scale_rotation_translation(
            (max - min).max(Vec3::splat(1e-3)),
            Quat::IDENTITY,
            (min + max) * 0.5,
        );
        DrawObject { mesh: cube, world, material: m, index_range: None, cast_shadows: true }
    };
    let mut objects = vec![
        boxed([-1.0, -1.0, -11.0], [1.0, 1.0, -9.0]),
        boxed([-1.0, -1.0, 9.0], [1.0, 1.0, 11.0]),
        boxed([-1.0, -1.0, -103.0], [1.0, 1.0, -101.0]),
        boxed([-0.1, -0.1, -2.0], [0.1, 0.1, 2.0]),
        boxed([-0.1, -0.1, -0.9], [0.1, 0.1, -0.5]),
        boxed([-5.0, -5.0, -5.0], [5.0, 5.0, 5.0]),
        boxed([-1e4, -1e4, -1e4], [1e4, 1e4, 1e4]),
        boxed([-30.0, -1.0, -11.0], [-12.0, 1.0, -9.0]),
        boxed([-1.0, 12.0, -11.0], [1.0, 30.0, -9.0]),
        boxed([0.0, 0.0, -50.0], [0.0, 0.0, -20.0]),
        boxed([-102.85, -1.0, -101.77], [-100.85, 1.0, -99.77]),
    ];
    // A fan of boxes sweeping across each side plane, 5 cm apart.
    for k in 0..80 {
        let x = -14.0 + k as f32 * 0.05;
        objects.push(boxed([x - 0.5, -0.5, -10.5], [x + 0.5, 0.5, -9.5]));
        objects.push(boxed([-0.5, x - 0.5, -10.5], [0.5, x + 0.5, -9.5]));
    }
    let mut camera = CameraView::look_at(Vec3::ZERO, Vec3::new(0.0, 0.0, -1.0), 90.0);
    camera.projection = Projection::Perspective { fov_y: 90f32.to_radians(), near: 1.0, far: 100.0 };
    Ok(lit(camera, objects))
}

/// The objects the CPU culler keeps for `view_proj` among `scene`'s objects in `renderer`.
fn cpu_visible(renderer: &Renderer, scene: &RenderScene, view_proj: &Mat4) -> BTreeSet<u32> {
    let boxes: AabbSoa =
        scene.objects.iter().map(|o| renderer.mesh(o.mesh).expect("mesh added").aabb.transformed(&o.world)).collect();
    let mut visible = Vec::new();
    Frustum::from_view_projection(view_proj).visible_indices(&boxes, &mut visible);
    visible.into_iter().collect()
}

/// Renders `scene` culled on the GPU and checks every view's read-back set against the CPU's;
/// returns (objects drawn for the camera, objects in the scene). Every object is opaque here.
fn check_sets(renderer: &mut Renderer, scene: &RenderScene) -> (usize, usize) {
    // Frustum culling's sets: occlusion culling (tests/gpu_occlusion.rs) would drop some.
    renderer.set_occlusion(false);
    renderer.render_and_wait(scene).expect("frame");
    let report = renderer.render_and_wait(scene).expect("frame");
    let buckets = renderer.read_gpu_visible(0).expect("read back");
    let camera_buckets = renderer.gpu_camera_buckets();
    assert!(report.gpu_cull.is_some(), "the frame was not culled on the GPU");
    let drawn: BTreeSet<u32> = buckets[..camera_buckets].iter().flatten().copied().collect();
    let count: usize = buckets[..camera_buckets].iter().map(Vec::len).sum();
    assert_eq!(count, drawn.len(), "an object was drawn twice");
    let aspect = renderer.extent().width as f32 / renderer.extent().height as f32;
    let expected = cpu_visible(renderer, scene, &scene.camera.view_projection(aspect));
    assert_eq!(drawn, expected, "camera: GPU drew {} objects, the CPU keeps {}", drawn.len(), expected.len());
    let views = renderer.shadow_plan().views.clone();
    assert!(!views.is_empty(), "no shadow view to check");
    for (k, view) in views.iter().enumerate() {
        let got: BTreeSet<u32> = buckets[camera_buckets + k].iter().copied().collect();
        let expected = cpu_visible(renderer, scene, &view.view_proj);
        assert_eq!(got, expected, "shadow view {k}");
    }
    assert_eq!(report.gpu_cull.map(|c| c.drawn as usize), Some(drawn.len()));
    (drawn.len(), scene.objects.len())
}

#[test]
fn gpu_visible_sets_equal_the_cpu_cullers_on_random_and_adversarial_scenes() {
    let gpu = GpuTest::new();
    if !gpu.ctx.device.features.indirect_draws {
        panic!("{} lacks indirect-count draws: GPU culling cannot be tested here", gpu.ctx.device.info.name);
    }
    for seed in [1, 2, 3, 4] {
        let mut r = Renderer::new(&gpu.ctx.device, &RendererDesc::headless(W, H)).unwrap();
        let scene = random_scene(&mut r, seed).unwrap();
        let (drawn, all) = check_sets(&mut r, &scene);
        assert!(drawn > 0 && drawn < all, "seed {seed}: {drawn} of {all} drawn: the case tests nothing");
    }
    let mut r = Renderer::new(&gpu.ctx.device, &RendererDesc::headless(W, H)).unwrap();
    let scene = adversarial_scene(&mut r).unwrap();
    check_sets(&mut r, &scene);
    gpu.assert_no_validation_errors();
}

#[test]
fn gpu_culled_images_equal_cpu_culled_ones() {
    let gpu = GpuTest::new();
    let mut images = Vec::new();
    for mode in [CullingMode::Gpu, CullingMode::Cpu] {
        let mut rendered = gpu.render(W, H, |r| {
            r.set_culling_mode(mode);
            random_scene(r, 7)
        });
        assert_eq!(rendered.renderer.culling_mode(), mode);
        images.push((rendered.pixels("output"), rendered.report.gbuffer));
    }
    let ((gpu_image, g), (cpu_image, c)) = (&images[0], &images[1]);
    assert_eq!((g.draws, g.culled, g.triangles), (c.draws, c.culled, c.triangles), "counters differ");
    assert!(g.draws > 0);
    assert_eq!(gpu_image.bytes, cpu_image.bytes, "GPU culling changed the image");
}

/// The shipped culling ring (10 000 objects): the same sets, and the same image.
#[test]
fn the_culling_ring_culls_the_same_on_the_gpu() {
    let gpu = GpuTest::new();
    let (scene_graph, assets) = load_scene(std::path::Path::new("scenes/culling.jsonc"), None, 0.0).unwrap();
    let mut images = Vec::new();
    for mode in [CullingMode::Gpu, CullingMode::Cpu] {
        let mut r = Renderer::new(&gpu.ctx.device, &RendererDesc::headless(W, H)).unwrap();
        r.set_culling_mode(mode);
        let upload = SceneGpu::upload(&mut r, &assets, &scene_graph).unwrap();
        let scene = upload.frame(&scene_graph, &assets);
        if mode == CullingMode::Gpu {
            let (drawn, all) = check_sets(&mut r, &scene);
            assert!(drawn > 50 && drawn * 20 < all, "{drawn} of {all} drawn");
        } else {
            r.render_and_wait(&scene).unwrap();
        }
        images.push(r.read_target("output").unwrap());
    }
    assert_eq!(images[0].bytes, images[1].bytes, "GPU culling changed the culling ring's image");
    gpu.assert_no_validation_errors();
}
