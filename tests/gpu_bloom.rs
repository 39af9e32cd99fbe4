//! Bloom, measured on the `hdr` target it leaves behind (linear radiance in half floats, before
//! tonemapping): it conserves energy, spreads a bright pixel evenly, mixes as documented, and a
//! scene without it renders exactly as before.

use glam::{Mat4, Quat, Vec3};
use piazza::assets::builtin_mesh;
use piazza::render::scene_input::Shader;
use piazza::render::{CameraView, DrawObject, Light, Material, RenderScene, Renderer};
use piazza::scene::{PostEffect, Projection, TonemapOperator};
use piazza::testing::{GpuTest, LinearImage};
use piazza::vk::VkResult;

fn object(r: &mut Renderer, mesh: &str, world: Mat4, m: &Material) -> VkResult<DrawObject> {
    let mesh = r.add_mesh(&builtin_mesh(mesh).unwrap())?;
    let material = r.add_material("test", m)?;
    Ok(DrawObject { mesh, world, material, index_range: None, cast_shadows: true })
}

fn unlit(color: Vec3) -> Material {
    let mut m = Material::plain(color, 1.0, 0.0);
    m.shader = Shader::Unlit;
    m
}

fn bloom(intensity: f32) -> PostEffect {
    PostEffect::Bloom { intensity, radius: 1.0 }
}

/// A black unlit wall behind everything, so no pixel is sky (the sky would add radiance that
/// only the bloomed frame composites into `hdr`).
fn backdrop(r: &mut Renderer, z: f32) -> VkResult<DrawObject> {
    let world = Mat4::from_scale_rotation_translation(
        Vec3::splat(500.0),
        Quat::from_rotation_x(90f32.to_radians()),
        Vec3::new(0.0, 0.0, z),
    );
    object(r, "plane", world, &unlit(Vec3::ZERO))
}

/// A rough sphere lit from the camera, so its radiance falls smoothly to zero at the silhouette
/// (no hard edge for the firefly filter to shave), plus a small coloured sphere beside it.
fn lit_spheres(r: &mut Renderer, post: Vec<PostEffect>) -> VkResult<RenderScene> {
    let big = object(r, "sphere", Mat4::from_scale(Vec3::splat(2.0)), &Material::plain(Vec3::splat(0.8), 1.0, 0.0))?;
    let small = object(
        r,
        "sphere",
        Mat4::from_scale_rotation_translation(Vec3::splat(0.8), Quat::IDENTITY, Vec3::new(2.2, 0.3, 0.0)),
        &Material::plain(Vec3::new(0.9, 0.3, 0.1), 1.0, 0.0),
    )?;
    Ok(RenderScene {
        camera: CameraView::look_at(Vec3::new(0.0, 0.0, 8.0), Vec3::ZERO, 40.0),
        objects: vec![big, small, backdrop(r, -5.0)?],
        lights: vec![Light::directional(Vec3::NEG_Z, Vec3::ONE, 2.5)],
        tonemap: TonemapOperator::None,
        post,
        ..RenderScene::default()
    })
}

fn hdr(
    gpu: &GpuTest,
    width: u32,
    height: u32,
    build: impl FnOnce(&mut Renderer) -> VkResult<RenderScene>,
) -> LinearImage {
    gpu.render(width, height, build).linear("hdr")
}

fn sum(img: &LinearImage) -> [f64; 3] {
    let mut s = [0.0f64; 3];
    for t in &img.texels {
        for (k, c) in [t.x, t.y, t.z].into_iter().enumerate() {
            s[k] += f64::from(c);
        }
    }
    s
}

/// The per-channel energy ratio of bloom at intensity 1 (`hdr` then holds the bloom alone, so
/// its energy is measured undiluted) to the image without bloom.
fn energy_ratio(before: &LinearImage, glow: &LinearImage) -> [f64; 3] {
    let (b, g) = (sum(before), sum(glow));
    [0, 1, 2].map(|k| g[k] / b[k])
}

#[test]
fn bloom_conserves_the_image_s_energy() {
    let gpu = GpuTest::new();
    let before = hdr(&gpu, 256, 128, |r| lit_spheres(r, vec![]));
    // Without the firefly filter the chain is linear: every filter is normalised, each level
    // keeps the image's mean and the edges mirror, so the bloom holds the image's energy (256 x
    // 128 halves evenly down every level; measured 0.9976, the rest is half-float rounding).
    let linear = hdr(&gpu, 256, 128, |r| {
        r.set_bloom_firefly_filter(false);
        lit_spheres(r, vec![bloom(1.0)])
    });
    let ratio = energy_ratio(&before, &linear);
    eprintln!("energy ratio, firefly filter off: {ratio:.5?}");
    assert!(ratio.iter().all(|r| (r - 1.0).abs() < 0.01), "bloom holds {ratio:.4?} of the image's energy");
    // And it did spread: much of the energy now lies where the image was black.
    let outside: f64 = before
        .texels
        .iter()
        .zip(&linear.texels)
        .filter(|(b, _)| b.truncate().max_element() == 0.0)
        .map(|(_, g)| f64::from(g.x + g.y + g.z))
        .sum();
    let share = outside / sum(&linear).iter().sum::<f64>();
    eprintln!("share of the bloom outside the lit pixels: {share:.3}");
    assert!(share > 0.1, "only {share:.3} of the bloom left the lit pixels");

    // With it (the default), Karis' average takes energy only where a box outshines its
    // neighbours: a little at these smooth spheres' rims, most of a lone firefly.
    let filtered = energy_ratio(&before, &hdr(&gpu, 256, 128, |r| lit_spheres(r, vec![bloom(1.0)])));
    eprintln!("energy ratio, firefly filter on: {filtered:.5?}");
    assert!(filtered.iter().all(|r| (r - 1.0).abs() < 0.01), "filtered bloom holds {filtered:.4?}");
    let dot = hdr(&gpu, 256, 128, |r| one_pixel(r, 100, 50, 500.0, vec![]));
    let firefly = energy_ratio(&dot, &hdr(&gpu, 256, 128, |r| one_pixel(r, 100, 50, 500.0, vec![bloom(1.0)])));
    eprintln!("energy ratio of a lone pixel of 500, firefly filter on: {firefly:.5?}");
    // A CPU model of the first downsample keeps 0.313 of it (the pixel's boxes weigh 1/32).
    assert!(firefly[0] < 0.4, "the firefly filter kept {:.3} of a lone bright pixel", firefly[0]);
}

#[test]
fn bloom_mixes_the_image_with_its_glow_by_intensity() {
    let gpu = GpuTest::new();
    let before = hdr(&gpu, 256, 128, |r| lit_spheres(r, vec![]));
    let glow = hdr(&gpu, 256, 128, |r| lit_spheres(r, vec![PostEffect::Fxaa, bloom(1.0)]));
    let mixed = hdr(&gpu, 256, 128, |r| lit_spheres(r, vec![bloom(0.25)]));
    let mut worst = 0.0f32;
    for ((b, g), m) in before.texels.iter().zip(&glow.texels).zip(&mixed.texels) {
        let want = b.lerp(*g, 0.25);
        // Half floats: 11 significant bits, in the bloom and again in `hdr`.
        let off = ((*m - want).abs() - want.abs() * 2e-3).max_element();
        worst = worst.max(off);
    }
    assert!(worst < 1e-4, "hdr is not mix(image, bloom, 0.25): off by {worst}");
}

/// A 1 x 1 pixel unlit quad of radiance `value` at pixel (`x`, `y`) of a 256 x 128 image,
/// seen by an orthographic camera one pixel per 1/128 unit.
fn one_pixel(r: &mut Renderer, x: u32, y: u32, value: f32, post: Vec<PostEffect>) -> VkResult<RenderScene> {
    let px = 1.0 / 128.0;
    let centre = Vec3::new((x as f32 + 0.5 - 128.0) * px, (64.0 - y as f32 - 0.5) * px, 0.0);
    let world =
        Mat4::from_scale_rotation_translation(Vec3::splat(px), Quat::from_rotation_x(90f32.to_radians()), centre);
    let dot = object(r, "plane", world, &unlit(Vec3::splat(value)))?;
    let camera = CameraView {
        world: Mat4::from_translation(Vec3::new(0.0, 0.0, 10.0)),
        projection: Projection::Orthographic { height: 1.0, near: 0.1, far: 100.0 },
    };
    Ok(RenderScene {
        camera,
        objects: vec![dot, backdrop(r, -1.0)?],
        tonemap: TonemapOperator::None,
        post,
        ..RenderScene::default()
    })
}

#[test]
fn a_single_bright_pixel_spreads_symmetrically() {
    let gpu = GpuTest::new();
    let plain = hdr(&gpu, 256, 128, |r| one_pixel(r, 100, 50, 50.0, vec![]));
    let lit: Vec<(u32, u32)> =
        (0..128).flat_map(|y| (0..256).map(move |x| (x, y))).filter(|&(x, y)| plain.at(x, y).x > 0.0).collect();
    assert_eq!(lit, vec![(100, 50)], "the quad covers exactly one pixel");

    // Pixels (127, 63) and (128, 64) are mirror images about the image centre, and so is every
    // level of the chain (256 x 128 halves exactly): their glows must be exact mirror images.
    let a = hdr(&gpu, 256, 128, |r| one_pixel(r, 127, 63, 50.0, vec![bloom(1.0)]));
    let b = hdr(&gpu, 256, 128, |r| one_pixel(r, 128, 64, 50.0, vec![bloom(1.0)]));
    let mut worst = 0.0f32;
    for y in 0..128 {
        for x in 0..256 {
            let (p, q) = (a.at(x, y), b.at(255 - x, 127 - y));
            worst = worst.max(((p - q).abs() - p.abs() * 2e-3).truncate().max_element());
        }
    }
    assert!(worst < 1e-5, "the two glows are not mirror images: off by {worst}");

    // One glow on its own: along each axis and diagonal, the pixel k steps one way matches the
    // pixel k steps the other way. Not exactly: each level's texels are twice the size of the
    // last, so the pixel sits half a pixel off their centres, which skews the glow slightly.
    let (cx, cy) = (127i32, 63i32);
    let at = |dx: i32, dy: i32| a.at((cx + dx) as u32, (cy + dy) as u32).x;
    let mut checks = Vec::new();
    for k in 2..=24 {
        for (dx, dy) in [(1, 0), (0, 1), (1, 1), (1, -1)] {
            let (p, q) = (at(k * dx, k * dy), at(-k * dx, -k * dy));
            checks.push((k, dx, dy, p, q, (p - q).abs() / p.max(q)));
        }
    }
    let worst = checks.iter().max_by(|a, b| a.5.total_cmp(&b.5)).unwrap();
    eprintln!("worst mirrored pair: {worst:?}");
    assert!(checks.iter().all(|c| c.3 > 0.0 && c.4 > 0.0), "the glow reaches 24 pixels every way");
    assert!(worst.5 < 0.2, "mirrored offsets differ: {worst:?}");
    // Its centre of mass is the pixel's centre (to the half-pixel skew above).
    let (mut m, mut mx, mut my) = (0.0f64, 0.0f64, 0.0f64);
    for y in 0..128 {
        for x in 0..256 {
            let v = f64::from(a.at(x, y).x);
            m += v;
            mx += v * (f64::from(x) + 0.5);
            my += v * (f64::from(y) + 0.5);
        }
    }
    let (ox, oy) = (mx / m - 127.5, my / m - 63.5);
    eprintln!("centre of mass off the pixel centre by ({ox:.3}, {oy:.3})");
    assert!(ox.abs() < 0.75 && oy.abs() < 0.75, "the glow's centre is off by ({ox:.3}, {oy:.3})");
}

#[test]
fn a_scene_without_bloom_renders_byte_identical_before_and_after_a_bloom_frame() {
    let gpu = GpuTest::new();
    let scene = |r: &mut Renderer, post: Vec<PostEffect>| -> VkResult<RenderScene> {
        let mut s = lit_spheres(r, post)?;
        s.tonemap = TonemapOperator::Aces;
        Ok(s)
    };
    let mut fresh = gpu.render(160, 90, |r| scene(r, vec![PostEffect::Fxaa]));
    let expected = fresh.pixels("output").bytes;
    // The same renderer draws a bloomed frame, then the scene without bloom again.
    let mut after = gpu.render(160, 90, |r| scene(r, vec![bloom(0.5), PostEffect::Fxaa]));
    let bloomed = after.pixels("output").bytes;
    assert_ne!(bloomed, expected, "bloom at 0.5 changes the image");
    after.scene.post = vec![PostEffect::Fxaa];
    after.report = after.renderer.render_and_wait(&after.scene).unwrap();
    assert_eq!(after.pixels("output").bytes, expected, "the frame after bloom is off is not the plain frame");
    assert!(after.report.passes.iter().all(|p| !p.name.contains("bloom")), "no bloom pass runs without bloom");
    // Intensity 0 runs the chain and mixes none of it in: the split composite/tonemap path is
    // exact (no sky in view here: the split path stores the f32 sky as f16 before tonemapping).
    let mut zero = gpu.render(160, 90, |r| scene(r, vec![bloom(0.0), PostEffect::Fxaa]));
    assert_eq!(zero.pixels("output").bytes, expected, "bloom at intensity 0 changed the image");
    gpu.assert_no_validation_errors();
}

#[test]
fn every_bloom_level_is_a_timed_pass() {
    let gpu = GpuTest::new();
    let frame = gpu.render(320, 180, |r| lit_spheres(r, vec![bloom(0.04)]));
    let names: Vec<&str> = frame.report.passes.iter().map(|p| p.name.as_str()).collect();
    let levels = piazza::render::bloom::level_count(frame.renderer.extent()) as usize;
    assert_eq!(levels, 5);
    for m in 0..levels {
        assert!(names.contains(&format!("post/bloom/down{m}").as_str()), "no down{m} in {names:?}");
    }
    for m in 0..levels - 1 {
        assert!(names.contains(&format!("post/bloom/up{m}").as_str()), "no up{m} in {names:?}");
    }
    for name in ["post/bloom/composite", "post/bloom/mix", "post/tonemap"] {
        assert!(names.contains(&name), "no {name} in {names:?}");
    }
}
