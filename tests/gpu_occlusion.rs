//! Two-phase occlusion culling (src/render/passes/hiz.rs, glsl/cull/late.comp) never removes a visible
//! object: behind a wall with a one-pixel slit, pillars seen only through the slit, with a
//! camera sliding sideways so each frame's last-frame visibility is wrong, draw the same image
//! with occlusion culling as without; and an object wholly behind a wall is occlusion-culled.

use glam::{Mat4, Quat, Vec3};
use piazza::assets::builtin_mesh;
use piazza::render::gpu_cull::CullingMode;
use piazza::render::{CameraView, DrawObject, Light, Material, RenderScene, Renderer, RendererDesc};
use piazza::scene::camera::Projection;
use piazza::testing::GpuTest;
use piazza::vk::VkResult;
use std::collections::BTreeSet;

const W: u32 = 160;
const H: u32 = 90;

/// A box from `min` to `max` (the unit cube scaled).
fn boxed(mesh: piazza::render::MeshId, material: piazza::render::MaterialId, min: Vec3, max: Vec3) -> DrawObject {
    let world = Mat4::from_scale_rotation_translation(max - min, Quat::IDENTITY, (min + max) * 0.5);
    DrawObject { mesh, world, material, index_range: None, cast_shadows: true }
}

fn scene(camera_x: f32, objects: Vec<DrawObject>) -> RenderScene {
    let eye = Vec3::new(camera_x, 1.0, 8.0);
    let mut camera = CameraView::look_at(eye, eye - Vec3::Z, 50.0);
    camera.projection = Projection::Perspective { fov_y: 50f32.to_radians(), near: 0.1, far: 60.0 };
    RenderScene {
        camera,
        objects,
        lights: vec![Light::directional(Vec3::new(-0.3, -1.0, -0.6), Vec3::ONE, 3.0)],
        ambient: Vec3::splat(0.2),
        sky_color: Vec3::new(0.3, 0.4, 0.6),
        ..RenderScene::default()
    }
}

/// A thin wall at z = 0 across the whole view with a vertical slit at x = 0 one or two pixel
/// centres wide (0.12 m: a pixel is 0.083 m at the wall from 8 m), red pillars behind it that
/// only the slit shows, and two cubes in front. Returns the objects and the pillars' index range.
fn slit_objects(r: &mut Renderer) -> VkResult<(Vec<DrawObject>, std::ops::Range<u32>)> {
    let cube = r.add_mesh(&builtin_mesh("cube").unwrap())?;
    let grey = r.add_material("wall", &Material::plain(Vec3::splat(0.5), 0.8, 0.0))?;
    let red = r.add_material("pillar", &Material::plain(Vec3::new(1.0, 0.0, 0.0), 0.5, 0.0))?;
    let gap = 0.06;
    let mut objects = vec![
        boxed(cube, grey, Vec3::new(-30.0, -10.0, -0.02), Vec3::new(-gap, 12.0, 0.02)),
        boxed(cube, grey, Vec3::new(gap, -10.0, -0.02), Vec3::new(30.0, 12.0, 0.02)),
        boxed(cube, grey, Vec3::new(-3.0, 0.0, 3.0), Vec3::new(-2.0, 1.0, 4.0)),
        boxed(cube, grey, Vec3::new(2.0, 0.5, 2.0), Vec3::new(2.6, 1.1, 2.6)),
    ];
    let first = objects.len() as u32;
    // Pillars 0.2 m wide every 0.5 m, at two depths: the line through the slit sweeps 0.5 m
    // a frame across the nearer row as the camera slides 1 m.
    for row in [-4.0f32, -9.0] {
        for k in -12..=12 {
            let x = k as f32 * 0.5 + if row < -5.0 { 0.25 } else { 0.0 };
            objects.push(boxed(cube, red, Vec3::new(x - 0.1, -3.0, row - 0.1), Vec3::new(x + 0.1, 5.0, row + 0.1)));
        }
    }
    let end = objects.len() as u32;
    Ok((objects, first..end))
}

/// Red pixels (a pillar through the slit).
fn red_pixels(image: &piazza::render::readback::Pixels) -> usize {
    image
        .bytes
        .chunks_exact(4)
        .filter(|p| p[0] > 60 && u32::from(p[0]) > 2 * u32::from(p[1]) + 2 * u32::from(p[2]))
        .count()
}

#[test]
fn occlusion_culling_never_removes_what_a_one_pixel_slit_shows() {
    let gpu = GpuTest::new();
    let mut with = Renderer::new(&gpu.ctx.device, &RendererDesc::headless(W, H)).unwrap();
    let mut without = Renderer::new(&gpu.ctx.device, &RendererDesc::headless(W, H)).unwrap();
    with.set_culling_mode(CullingMode::Gpu);
    without.set_culling_mode(CullingMode::Gpu);
    without.set_occlusion(false);
    let (objects, pillars) = slit_objects(&mut with).unwrap();
    slit_objects(&mut without).unwrap();
    let (mut frames_showing_pillars, mut occluded, mut newly_drawn) = (0, 0, 0);
    let mut drawn_before: BTreeSet<u32> = BTreeSet::new();
    for step in 0..9 {
        let s = scene(-4.0 + step as f32, objects.clone());
        let report = with.render_and_wait(&s).unwrap();
        let counters = report.gpu_cull.expect("culled on the GPU");
        let image = with.read_target("output").unwrap();
        without.render_and_wait(&s).unwrap();
        let reference = without.read_target("output").unwrap();
        if image.bytes != reference.bytes {
            let dir = piazza::testing::golden::output_dir();
            piazza::testing::golden::save(&dir.join(format!("occlusion_slit_{step}_on.png")), W, H, &image.bytes).ok();
            piazza::testing::golden::save(&dir.join(format!("occlusion_slit_{step}_off.png")), W, H, &reference.bytes)
                .ok();
            panic!("frame {step}: occlusion culling changed the image (written to {})", dir.display());
        }
        frames_showing_pillars += usize::from(red_pixels(&image) > 0);
        if std::env::var_os("PIAZZA_OCCLUSION_IMAGES").is_some() {
            let dir = piazza::testing::golden::output_dir();
            piazza::testing::golden::save(&dir.join(format!("occlusion_slit_{step}.png")), W, H, &image.bytes).ok();
        }
        occluded += counters.occlusion_culled;
        assert_eq!(
            counters.tested,
            counters.frustum_culled + counters.occlusion_culled + counters.drawn,
            "frame {step}: {counters:?}"
        );
        let drawn: BTreeSet<u32> =
            with.read_gpu_visible(0).unwrap()[..with.gpu_camera_buckets()].iter().flatten().copied().collect();
        // A pillar hidden last frame and drawn now: the late pass found it through the slit.
        newly_drawn += drawn.iter().filter(|&&i| pillars.contains(&i) && !drawn_before.contains(&i)).count();
        drawn_before = drawn;
        if step == 0 {
            assert_eq!(counters.occlusion_culled, 0, "the first frame draws everything in the frustum first");
        }
    }
    assert!(
        frames_showing_pillars >= 5,
        "only {frames_showing_pillars} of 9 frames show a pillar: the slit tests nothing"
    );
    assert!(occluded >= 40, "{occluded} occlusion-culled over 9 frames: the wall hid almost nothing");
    assert!(newly_drawn > 0, "no hidden pillar became visible: last frame's visibility was never wrong");
    gpu.assert_no_validation_errors();
}

#[test]
fn an_object_wholly_behind_a_wall_is_occlusion_culled() {
    let gpu = GpuTest::new();
    let mut r = Renderer::new(&gpu.ctx.device, &RendererDesc::headless(W, H)).unwrap();
    r.set_culling_mode(CullingMode::Gpu);
    let cube = r.add_mesh(&builtin_mesh("cube").unwrap()).unwrap();
    let grey = r.add_material("wall", &Material::plain(Vec3::splat(0.5), 0.8, 0.0)).unwrap();
    let objects = vec![
        boxed(cube, grey, Vec3::new(-30.0, -10.0, -0.25), Vec3::new(30.0, 12.0, 0.25)),
        boxed(cube, grey, Vec3::new(-1.0, 0.0, -5.0), Vec3::new(1.0, 2.0, -3.0)),
        boxed(cube, grey, Vec3::new(1.0, 0.0, 3.0), Vec3::new(2.0, 1.0, 4.0)),
    ];
    let s = scene(0.0, objects);
    let first = r.render_and_wait(&s).unwrap().gpu_cull.unwrap();
    assert_eq!((first.drawn, first.occlusion_culled), (3, 0), "frame 1 draws what it cannot yet know is hidden");
    for frame in 2..4 {
        let c = r.render_and_wait(&s).unwrap().gpu_cull.unwrap();
        assert_eq!((c.tested, c.frustum_culled, c.occlusion_culled, c.drawn), (3, 0, 1, 2), "frame {frame}");
        let drawn: BTreeSet<u32> =
            r.read_gpu_visible(0).unwrap().into_iter().take(r.gpu_camera_buckets()).flatten().collect();
        assert_eq!(drawn, BTreeSet::from([0, 2]), "frame {frame}: the cube behind the wall was drawn");
    }
    // With occlusion off it is drawn again, and the image is the same.
    let with_image = r.read_target("output").unwrap();
    r.set_occlusion(false);
    let c = r.render_and_wait(&s).unwrap().gpu_cull.unwrap();
    assert_eq!((c.occlusion_culled, c.drawn), (0, 3));
    assert_eq!(r.read_target("output").unwrap().bytes, with_image.bytes);
    gpu.assert_no_validation_errors();
}

/// Output pixels of the culling debug view's occlusion-culled colour (cyan) and drawn colour
/// (yellow), in the sRGB8 output.
fn fate_pixels(image: &piazza::render::readback::Pixels) -> (usize, usize) {
    let px = || image.bytes.chunks_exact(4);
    let cyan = px().filter(|p| p[0] < 80 && p[1] > 180 && p[2] > 200).count();
    let yellow = px().filter(|p| p[0] > 200 && p[1] > 170 && p[2] < 80).count();
    (cyan, yellow)
}

/// The culling debug view (bounds) shows both paths: on the GPU the box behind the wall is
/// drawn in the occlusion-culled colour (the GPU's statuses, read back a frame later); on the
/// CPU path, which has no occlusion culling, it is drawn like the others.
#[test]
fn the_culling_debug_view_shows_what_the_gpu_occlusion_culled() {
    let gpu = GpuTest::new();
    let mut found = Vec::new();
    for mode in [CullingMode::Gpu, CullingMode::Cpu] {
        let mut r = Renderer::new(&gpu.ctx.device, &RendererDesc::headless(W, H)).unwrap();
        r.set_culling_mode(mode);
        let cube = r.add_mesh(&builtin_mesh("cube").unwrap()).unwrap();
        let grey = r.add_material("wall", &Material::plain(Vec3::splat(0.5), 0.8, 0.0)).unwrap();
        let objects = vec![
            boxed(cube, grey, Vec3::new(-30.0, -10.0, -0.25), Vec3::new(30.0, 12.0, 0.25)),
            boxed(cube, grey, Vec3::new(-1.0, 0.0, -5.0), Vec3::new(1.0, 2.0, -3.0)),
            boxed(cube, grey, Vec3::new(1.0, 0.0, 3.0), Vec3::new(2.0, 1.0, 4.0)),
        ];
        let mut s = scene(0.0, objects);
        s.debug = piazza::render::debug::DebugSettings { bounds: true, on_top: true, ..Default::default() };
        // Frame 2 finds the cube hidden (frame 1 drew it: it was new); frame 3 shows frame 2's.
        for _ in 0..3 {
            r.render_and_wait(&s).unwrap();
        }
        let image = r.read_target("output").unwrap();
        if std::env::var_os("PIAZZA_OCCLUSION_IMAGES").is_some() {
            let path = piazza::testing::golden::output_dir().join(format!("occlusion_debug_{}.png", mode.name()));
            piazza::testing::golden::save(&path, W, H, &image.bytes).ok();
        }
        found.push(fate_pixels(&image));
    }
    let ((gpu_cyan, gpu_yellow), (cpu_cyan, cpu_yellow)) = (found[0], found[1]);
    assert!(gpu_cyan > 30, "GPU: {gpu_cyan} occlusion-culled box pixels");
    assert!(gpu_yellow > 30, "GPU: {gpu_yellow} drawn box pixels (the cube in front)");
    assert_eq!(cpu_cyan, 0, "CPU culling occlusion-culls nothing");
    assert!(cpu_yellow > gpu_yellow + 30, "CPU: the hidden box is drawn as drawn ({cpu_yellow} vs {gpu_yellow})");
    gpu.assert_no_validation_errors();
}
