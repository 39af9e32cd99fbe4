//! Teardown frees everything: a renderer that drew a scene with shadows, SSAO, post effects,
//! materials and meshes leaves no allocation behind once dropped; so does drawing every shipped
//! scene and reloading one 20 times the way the viewer does; the layer's object tracker finds
//! nothing undestroyed at `vkDestroyDevice` (which `GpuTest` checks for every GPU test, shown
//! here to catch a leak); and a big, light-heavy frame renders cleanly.

use glam::{Mat4, Vec3};
use piazza::app::headless::load_scene;
use piazza::assets::builtin_mesh;
use piazza::render::scene_upload::SceneGpu;
use piazza::render::{CameraView, DrawObject, Light, Material, RenderScene, Renderer, RendererDesc};
use piazza::testing::{shipped_scenes, GpuTest};
use std::path::Path;

#[test]
fn dropping_a_renderer_that_drew_the_demo_frees_every_allocation() {
    let gpu = GpuTest::new();
    let device = gpu.ctx.device.clone();
    let before = device.live_allocations();
    {
        let scene_path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/piazza.jsonc");
        let (scene, assets) = load_scene(&scene_path, None, 2.0).unwrap();
        let mut renderer = Renderer::new(&device, &RendererDesc::headless(96, 54)).unwrap();
        let uploaded = SceneGpu::upload(&mut renderer, &assets, &scene).unwrap();
        let mut frame = uploaded.frame(&scene, &assets);
        frame.shadows.map_size = 256;
        renderer.render_and_wait(&frame).unwrap();
        renderer.set_hud(Some("HUD".into()));
        renderer.render_and_wait(&frame).unwrap();
        renderer.resize(ash::vk::Extent2D { width: 64, height: 36 }).unwrap();
        renderer.render_and_wait(&frame).unwrap();
        assert!(device.live_allocations().len() > before.len() + 20, "the renderer allocated its resources");
    }
    device.wait_idle().unwrap();
    let after = device.live_allocations();
    assert_eq!(after, before, "allocations left after the renderer was dropped");
}

#[test]
fn a_frame_of_ten_thousand_objects_and_a_thousand_lights_renders_cleanly() {
    let gpu = GpuTest::new();
    let frame = gpu.render(64, 36, |r| {
        let cube = r.add_mesh(&builtin_mesh("cube").unwrap())?;
        let grey = r.add_material("grey", &Material::plain(Vec3::splat(0.6), 0.7, 0.0))?;
        let mut objects = Vec::new();
        for i in 0..100 {
            for j in 0..100 {
                let p = Vec3::new(i as f32 * 2.0 - 99.0, 0.0, j as f32 * -2.0);
                objects.push(DrawObject {
                    mesh: cube,
                    world: Mat4::from_translation(p),
                    material: grey,
                    index_range: None,
                    cast_shadows: true,
                });
            }
        }
        let lights = (0..1000)
            .map(|i| {
                Light::point(Vec3::new((i % 40) as f32 * 5.0 - 100.0, 2.0, (i / 40) as f32 * -8.0), 6.0, Vec3::ONE, 2.0)
            })
            .collect();
        Ok(RenderScene {
            camera: CameraView::look_at(Vec3::new(0.0, 10.0, 10.0), Vec3::new(0.0, 0.0, -40.0), 60.0),
            objects,
            lights,
            ..RenderScene::default()
        })
    });
    let g = frame.report.gbuffer;
    assert_eq!(g.draws + g.culled, 10_000);
    assert!(g.draws > 0 && g.culled > 0, "{g:?}");
}

/// Loads `scene_path`, uploads it into a fresh renderer (as the viewer does on every reload),
/// draws two frames and drops it all.
fn load_draw_and_drop(device: &std::sync::Arc<piazza::vk::Device>, scene_path: &Path) {
    let (scene, assets) =
        load_scene(scene_path, None, 1.0).unwrap_or_else(|e| panic!("{}: {e:#}", scene_path.display()));
    let mut renderer = Renderer::new(device, &RendererDesc::headless(64, 36)).unwrap();
    let uploaded = SceneGpu::upload(&mut renderer, &assets, &scene).unwrap();
    let mut frame = uploaded.frame(&scene, &assets);
    frame.shadows.map_size = frame.shadows.map_size.min(256);
    for _ in 0..2 {
        renderer.render_and_wait(&frame).unwrap_or_else(|e| panic!("{}: {e}", scene_path.display()));
    }
}

#[test]
fn every_scene_and_twenty_reloads_leave_no_allocation_behind() {
    let gpu = GpuTest::new();
    let device = gpu.ctx.device.clone();
    device.wait_idle().unwrap();
    let before = device.live_allocations();
    let scenes = shipped_scenes();
    assert!(scenes.len() >= 10, "{scenes:?}");
    for path in &scenes {
        load_draw_and_drop(&device, path);
    }
    device.wait_idle().unwrap();
    assert_eq!(device.live_allocations(), before, "allocations left after drawing every scene");
    let demo = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/piazza.jsonc");
    for _ in 0..20 {
        load_draw_and_drop(&device, &demo);
    }
    device.wait_idle().unwrap();
    assert_eq!(device.live_allocations(), before, "allocations left after 20 reloads");
    // Dropping `gpu` destroys the device and fails on anything the object tracker finds.
}

#[test]
fn an_object_left_undestroyed_at_device_destruction_fails_the_test() {
    let outcome = std::panic::catch_unwind(|| {
        let gpu = GpuTest::new();
        let info = ash::vk::SamplerCreateInfo::default();
        // SAFETY: a plain creation on a live device; the sampler is leaked on purpose.
        let leaked = unsafe { gpu.ctx.device.raw.create_sampler(&info, None) }.unwrap();
        let _ = leaked;
        drop(gpu);
    });
    let message = match outcome {
        Ok(()) => panic!("a leaked sampler went unnoticed"),
        Err(payload) => payload.downcast_ref::<String>().cloned().unwrap_or_default(),
    };
    assert!(message.contains("VUID-vkDestroyDevice-device-00378") && message.contains("VkSampler"), "{message}");
}
