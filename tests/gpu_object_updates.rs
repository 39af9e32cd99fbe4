//! Per-object data kept on the GPU between frames: a frame writes only the objects that moved
//! (the scene's hierarchy revisions say which), and the image is the one a renderer writing
//! every object draws, with two frames in flight (each slot catches up on what it missed).

use piazza::app::headless::load_scene;
use piazza::render::gpu_cull::CullingMode;
use piazza::render::scene_upload::SceneGpu;
use piazza::render::{Renderer, RendererDesc};
use piazza::testing::GpuTest;

const W: u32 = 160;
const H: u32 = 90;

/// 36 static cubes, two spinning ones, and an orbiting parent whose child (a static node under
/// a moving one) moves with it: 3 meshes move each frame, 36 do not.
fn scene_file() -> String {
    let mut objects = vec![
        r#"{"name": "camera", "position": [0, 4, 9], "look_at": [0, 0, 0], "camera": {"fov": 55}}"#.to_string(),
        r#"{"name": "sun", "rotation": [-50, 30, 0], "light": {"type": "directional", "intensity": 2.5, "shadows": true}}"#
            .to_string(),
        r#"{"name": "spin_a", "position": [-1, 1, 2], "mesh": "builtin:cube", "material": "red", "behaviours": [{"spin": {"speed": 90}}]}"#.to_string(),
        r#"{"name": "spin_b", "position": [1, 1, 2], "mesh": "builtin:torus", "material": "red", "behaviours": [{"spin": {"axis": [1, 0, 0], "speed": 70}}]}"#.to_string(),
        r#"{"name": "orbiter", "position": [3, 1.5, 0], "behaviours": [{"orbit": {"speed": 60}}], "children": [{"name": "moon", "position": [0, 0.5, 0], "scale": 0.5, "mesh": "builtin:sphere", "material": "red"}]}"#.to_string(),
    ];
    for i in 0..6 {
        for j in 0..6 {
            let (x, z) = (i as f32 * 1.6 - 4.0, j as f32 * 1.6 - 6.0);
            objects.push(format!(
                r#"{{"name": "c{i}_{j}", "position": [{x}, 0, {z}], "scale": 0.8, "mesh": "builtin:cube", "material": "grey"}}"#
            ));
        }
    }
    format!(
        r#"{{"name": "updates", "settings": {{"shadow_map_size": 512, "cascades": 1}},
  "materials": {{"red": {{"albedo": [0.8, 0.2, 0.1]}}, "grey": {{"albedo": [0.6, 0.6, 0.6]}}}},
  "objects": [{}]}}"#,
        objects.join(",\n")
    )
}

#[test]
fn only_moving_objects_are_written_and_the_image_matches_a_full_write() {
    let gpu = GpuTest::new();
    let dir = std::env::temp_dir().join(format!("piazza-object-updates-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("updates.jsonc");
    std::fs::write(&path, scene_file()).unwrap();
    let (mut scene, assets) = load_scene(&path, None, 0.0).unwrap();

    let desc = RendererDesc { frames_in_flight: 2, ..RendererDesc::headless(W, H) };
    let mut kept = Renderer::new(&gpu.ctx.device, &desc).unwrap();
    kept.set_culling_mode(CullingMode::Gpu);
    let upload = SceneGpu::upload(&mut kept, &assets, &scene).unwrap();
    let mut written = Vec::new();
    for step in 0..5 {
        scene.advance_to(step as f64 * 0.25);
        let frame = upload.frame(&scene, &assets);
        kept.render_and_wait(&frame).unwrap();
        written.push(kept.objects_changed());
    }
    let frame = upload.frame(&scene, &assets);
    let objects = frame.objects.len();
    assert_eq!(objects, 39);
    assert_eq!(written, vec![39, 3, 3, 3, 3], "the first frame writes every object, later ones the 3 that move");
    kept.render_and_wait(&frame).unwrap();
    assert_eq!(kept.objects_changed(), 0, "an unchanged scene writes nothing");
    let kept_image = kept.read_target("output").unwrap();

    // The same moment drawn by renderers that write every object once: GPU- and CPU-culled.
    for mode in [CullingMode::Gpu, CullingMode::Cpu] {
        let mut fresh = Renderer::new(&gpu.ctx.device, &RendererDesc::headless(W, H)).unwrap();
        fresh.set_culling_mode(mode);
        let fresh_upload = SceneGpu::upload(&mut fresh, &assets, &scene).unwrap();
        fresh.render_and_wait(&fresh_upload.frame(&scene, &assets)).unwrap();
        let image = fresh.read_target("output").unwrap();
        assert_eq!(image.bytes, kept_image.bytes, "{mode:?}: kept per-object data drew another image");
    }
    // And a hand-built frame (no change list) is compared object by object: moving one object
    // by hand writes exactly that one.
    let mut edited = upload.frame(&scene, &assets);
    edited.object_changes = None;
    edited.objects[7].world = glam::Mat4::from_translation(glam::Vec3::new(0.0, 2.0, 0.0));
    kept.render_and_wait(&edited).unwrap();
    assert_eq!(kept.objects_changed(), 1);
    let _ = std::fs::remove_dir_all(&dir);
    gpu.assert_no_validation_errors();
}
