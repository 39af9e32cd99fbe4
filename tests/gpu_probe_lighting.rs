//! The probe's lighting choices (`render::probe_lighting`) on a known scene: a floor under a
//! shadowed sun with four cascades and two small point lights. The cascade at each probed depth
//! is checked against the practical split formula written out here and against the cascade the
//! GPU's cascades debug view tints that pixel with; the tile lights against where each point
//! light's range reaches.

use glam::{Mat4, Vec3, Vec4};
use piazza::assets::builtin_mesh;
use piazza::render::debug::{DebugSettings, DebugView};
use piazza::render::scene_input::ShadowSettings;
use piazza::render::{CameraView, DrawObject, Light, Material, RenderScene, Renderer};
use piazza::scene::TonemapOperator;
use piazza::testing::GpuTest;
use piazza::vk::VkResult;

const W: u32 = 320;
const H: u32 = 180;
const DISTANCE: f32 = 40.0;
const NEAR: f32 = 0.1; // CameraView::look_at's near plane

/// Lights 0 (sun), 1 (left point light), 2 (right point light).
fn scene(r: &mut Renderer, view: Option<DebugView>) -> VkResult<RenderScene> {
    let mesh = r.add_mesh(&builtin_mesh("plane").unwrap())?;
    let material = r.add_material("floor", &Material::plain(Vec3::splat(0.5), 0.8, 0.0))?;
    let floor = DrawObject {
        mesh,
        world: Mat4::from_scale(Vec3::splat(120.0)),
        material,
        index_range: None,
        cast_shadows: true,
    };
    let mut sun = Light::directional(Vec3::new(-0.3, -1.0, -0.4), Vec3::ONE, 2.0);
    sun.shadows = true;
    Ok(RenderScene {
        camera: CameraView::look_at(Vec3::new(0.0, 2.0, 6.0), Vec3::new(0.0, 0.0, -4.0), 60.0),
        objects: vec![floor],
        lights: vec![
            sun,
            Light::point(Vec3::new(-3.0, 0.3, 1.0), 1.2, Vec3::ONE, 2.0),
            Light::point(Vec3::new(3.0, 0.3, 1.0), 1.2, Vec3::ONE, 2.0),
        ],
        ambient: Vec3::splat(0.3),
        tonemap: TonemapOperator::None,
        shadows: ShadowSettings { map_size: 512, cascades: 4, distance: DISTANCE, ..ShadowSettings::default() },
        debug: DebugSettings { view, ..DebugSettings::default() },
        ..RenderScene::default()
    })
}

/// The cascades debug view's colours (glsl/debug/views.frag), linear.
const CASCADE_COLORS: [Vec3; 4] =
    [Vec3::new(1.0, 0.15, 0.15), Vec3::new(0.15, 1.0, 0.15), Vec3::new(0.2, 0.4, 1.0), Vec3::new(1.0, 1.0, 0.15)];

/// The practical split scheme (Zhang et al.) at lambda 0.75, as docs/architecture.md gives it.
fn reference_splits() -> Vec<f32> {
    (1..=4)
        .map(|i| {
            let p = i as f32 / 4.0;
            0.75 * NEAR * (DISTANCE / NEAR).powf(p) + 0.25 * (NEAR + (DISTANCE - NEAR) * p)
        })
        .collect()
}

/// The world point and view depth the probe sees at `pixel` (from the depth target).
fn surface(depth: &piazza::testing::LinearImage, camera: &CameraView, (x, y): (u32, u32)) -> Option<(Vec3, f32)> {
    let d = depth.at(x, y).x;
    if d <= 0.0 {
        return None;
    }
    let inverse = camera.view_projection(W as f32 / H as f32).inverse();
    let ndc = Vec4::new((x as f32 + 0.5) / W as f32 * 2.0 - 1.0, 1.0 - (y as f32 + 0.5) / H as f32 * 2.0, d, 1.0);
    let p = inverse * ndc;
    let world = p.truncate() / p.w;
    Some((world, -(camera.view() * world.extend(1.0)).z))
}

#[test]
fn the_probe_names_the_cascade_the_gpu_samples_at_each_depth() {
    let gpu = GpuTest::new();
    let mut plain = gpu.render(W, H, |r| scene(r, None));
    let mut tinted = gpu.render(W, H, |r| scene(r, Some(DebugView::Cascades)));
    let (a, b, depth) = (plain.linear("output"), tinted.linear("output"), plain.linear("depth"));
    let splits = reference_splits();
    let (mut seen, mut lines) = ([0u32; 4], 0);
    for y in (0..H).step_by(3) {
        let pixel = (W / 2, y);
        let Some((_, view_depth)) = surface(&depth, &plain.scene.camera, pixel) else { continue };
        // Not on a seam, where the formula's rounding and the shader's may differ.
        if splits.iter().any(|s| (view_depth / s - 1.0).abs() < 0.02) {
            continue;
        }
        let expected = splits.iter().position(|&s| view_depth <= s).map(|c| c as u32);
        let lighting = plain.renderer.probe_lighting(pixel, view_depth).expect("a frame was binned");
        assert_eq!(lighting.cascades.len(), 1, "one shadowed sun: {lighting:?}");
        let choice = lighting.cascades[0];
        assert_eq!((choice.light, choice.cascade), (0, expected), "at view depth {view_depth:.2} ({pixel:?})");
        // The debug view blends its cascade colour at alpha 0.35 over the shaded image (in
        // linear light): the tint is 0.35 (colour - base) for the cascade the GPU chose. Pixels
        // no cascade fits are the view's cascade-box lines, drawn opaque over it.
        let base = a.at(pixel.0, pixel.1).truncate();
        let tint = b.at(pixel.0, pixel.1).truncate() - base;
        let fit = |c: usize| (tint - 0.35 * (CASCADE_COLORS[c] - base)).abs().max_element();
        let Some(tinted_as) = (0..4).filter(|&c| fit(c) < 0.02).min_by(|&i, &j| fit(i).total_cmp(&fit(j))) else {
            lines += 1;
            continue;
        };
        let tinted_as = tinted_as as u32;
        assert_eq!(expected, Some(tinted_as), "the GPU tints {pixel:?} (depth {view_depth:.2}) as cascade {tinted_as}");
        seen[tinted_as as usize] += 1;
    }
    assert!(seen.iter().all(|&n| n > 0), "every cascade probed at least once: {seen:?}");
    assert!(lines <= 3, "{lines} probed pixels lie on the cascade boxes' lines");
    gpu.assert_no_validation_errors();
}

#[test]
fn the_probe_lists_the_lights_the_pixels_tile_loops_over() {
    let gpu = GpuTest::new();
    let mut frame = gpu.render(W, H, |r| scene(r, None));
    let depth = frame.linear("depth");
    let camera = frame.scene.camera;
    let at = |p: Vec3| {
        let (x, y) = frame.project(p);
        (x as u32, y as u32)
    };
    let lights_at = |pixel: (u32, u32)| {
        let (_, view_depth) = surface(&depth, &camera, pixel).expect("the floor is drawn there");
        frame.renderer.probe_lighting(pixel, view_depth).expect("a frame was binned")
    };
    let under_left = lights_at(at(Vec3::new(-3.0, 0.0, 1.0)));
    assert_eq!(under_left.tile_lights, vec![0, 1], "under the left light: the sun and that light");
    let under_right = lights_at(at(Vec3::new(3.0, 0.0, 1.0)));
    assert_eq!(under_right.tile_lights, vec![0, 2], "under the right light: the sun and that light");
    let between = lights_at(at(Vec3::new(0.0, 0.0, 1.0)));
    assert_eq!(between.tile_lights, vec![0], "between them, out of both ranges: the sun only");
    assert_eq!(under_left.tile, (at(Vec3::new(-3.0, 0.0, 1.0)).0 / 16, at(Vec3::new(-3.0, 0.0, 1.0)).1 / 16));
    // Everywhere on the floor, a point light whose range holds the probed point is listed.
    let positions = [Vec3::new(-3.0, 0.3, 1.0), Vec3::new(3.0, 0.3, 1.0)];
    for y in (H / 2..H).step_by(4) {
        for x in (0..W).step_by(4) {
            let Some((world, _)) = surface(&depth, &camera, (x, y)) else { continue };
            let listed = lights_at((x, y)).tile_lights;
            for (i, p) in positions.iter().enumerate() {
                if world.distance(*p) < 1.2 {
                    assert!(listed.contains(&(i as u32 + 1)), "({x}, {y}) is in light {}'s range: {listed:?}", i + 1);
                }
            }
        }
    }
    gpu.assert_no_validation_errors();
}
