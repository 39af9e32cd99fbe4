//! The debug view on pixels: AABB lines enclose what they bound, the wireframe outlines
//! triangles and leaves their insides alone, raw views show the G-buffer's values, the depth
//! view is monotonic, axes point the right way, and every view renders with validation clean.

use glam::{Mat4, Quat, Vec3, Vec4};
use piazza::assets::{builtin_mesh, MeshData, Vertex};
use piazza::render::debug::{DebugSettings, DebugView, DEBUG_VIEW_NAMES};
use piazza::render::scene_input::{Shader, ShadowSettings};
use piazza::render::{CameraView, DrawObject, Light, Material, RenderScene, Renderer};
use piazza::scene::TonemapOperator;
use piazza::testing::{GpuTest, LinearImage, Rendered};
use piazza::vk::VkResult;

const W: u32 = 160;
const H: u32 = 120;

fn object(r: &mut Renderer, mesh: &MeshData, world: Mat4, m: &Material) -> VkResult<DrawObject> {
    let mesh = r.add_mesh(mesh)?;
    let material = r.add_material("test", m)?;
    Ok(DrawObject { mesh, world, material, index_range: None, cast_shadows: true })
}

fn builtin(name: &str) -> MeshData {
    builtin_mesh(name).unwrap()
}

fn unlit(color: Vec3) -> Material {
    let mut m = Material::plain(color, 1.0, 0.0);
    m.shader = Shader::Unlit;
    m
}

/// A black, unlit world with no tonemapping (colours come out as they went in) and small
/// shadow maps.
fn base(camera: CameraView, objects: Vec<DrawObject>, debug: DebugSettings) -> RenderScene {
    RenderScene {
        camera,
        objects,
        tonemap: TonemapOperator::None,
        shadows: ShadowSettings { map_size: 512, cascades: 2, ..ShadowSettings::default() },
        debug,
        ..RenderScene::default()
    }
}

/// Two triangles making a 2x2 square in the XY plane facing +Z, split along (-1,-1)-(1,1).
fn square() -> MeshData {
    let v = |x: f32, y: f32| Vertex {
        position: [x, y, 0.0],
        normal: [0.0, 0.0, 1.0],
        uv: [x * 0.5 + 0.5, 0.5 - y * 0.5],
        tangent: [1.0, 0.0, 0.0, 1.0],
        ..Vertex::default()
    };
    MeshData::new("square", vec![v(-1.0, -1.0), v(1.0, -1.0), v(1.0, 1.0), v(-1.0, 1.0)], vec![0, 1, 2, 0, 2, 3])
}

fn front_camera() -> CameraView {
    CameraView::look_at(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, 50.0)
}

fn is_bounds_line(c: Vec4) -> bool {
    c.x > 0.8 && c.y > 0.55 && c.z < 0.2
}

fn is_wire(c: Vec4) -> bool {
    c.y > 0.8 && c.x < 0.3
}

/// Pixel bounds (min x, min y, max x, max y) of the screen-space box of `points`.
fn projected_bounds(frame: &Rendered, points: impl IntoIterator<Item = Vec3>) -> (f32, f32, f32, f32) {
    points
        .into_iter()
        .map(|p| frame.project(p))
        .fold((f32::MAX, f32::MAX, f32::MIN, f32::MIN), |b, (x, y)| (b.0.min(x), b.1.min(y), b.2.max(x), b.3.max(y)))
}

#[test]
fn aabb_lines_enclose_each_objects_projected_pixels() {
    let gpu = GpuTest::new();
    let camera = CameraView::look_at(Vec3::new(1.5, 2.0, 5.0), Vec3::new(0.0, 0.3, 0.0), 50.0);
    let worlds = [
        Mat4::from_scale_rotation_translation(
            Vec3::new(1.0, 0.6, 1.4),
            Quat::from_euler(glam::EulerRot::YXZ, 0.7, 0.4, 0.2),
            Vec3::new(-0.6, 0.4, 0.0),
        ),
        Mat4::from_scale_rotation_translation(Vec3::splat(0.8), Quat::IDENTITY, Vec3::new(1.0, 0.0, -0.5)),
    ];
    for (world, mesh) in worlds.iter().zip(["cube", "sphere"]) {
        let scene = |r: &mut Renderer, debug: DebugSettings| -> VkResult<RenderScene> {
            let o = object(r, &builtin(mesh), *world, &unlit(Vec3::new(0.0, 0.0, 1.0)))?;
            Ok(base(camera, vec![o], debug))
        };
        let plain = gpu.render(W, H, |r| scene(r, DebugSettings::default())).linear("output");
        let bounds = DebugSettings { bounds: true, on_top: true, ..DebugSettings::default() };
        let mut frame = gpu.render(W, H, |r| scene(r, bounds));
        let lined = frame.linear("output");
        let drawn = plain.bounds_where(|c| c.z > 0.5).expect("the object is on screen");
        let lines = lined.bounds_where(is_bounds_line).expect("its AABB lines are on screen");
        assert!(
            lines.0 <= drawn.0 && lines.1 <= drawn.1 && lines.2 >= drawn.2 && lines.3 >= drawn.3,
            "{mesh}: the AABB lines {lines:?} must enclose the object's pixels {drawn:?}"
        );
        // And they are the culler's box: its eight corners, projected, span the same pixels.
        let aabb = builtin(mesh).aabb.transformed(world);
        let corners = (0..8).map(|i| {
            Vec3::new(
                if i & 1 == 0 { aabb.min.x } else { aabb.max.x },
                if i & 2 == 0 { aabb.min.y } else { aabb.max.y },
                if i & 4 == 0 { aabb.min.z } else { aabb.max.z },
            )
        });
        let expected = projected_bounds(&frame, corners);
        let got = (lines.0 as f32, lines.1 as f32, lines.2 as f32 + 1.0, lines.3 as f32 + 1.0);
        for (g, e) in [(got.0, expected.0), (got.1, expected.1), (got.2, expected.2), (got.3, expected.3)] {
            assert!((g - e).abs() <= 1.5, "{mesh}: lines span {got:?}, the world AABB projects to {expected:?}");
        }
        if mesh == "cube" {
            assert!(lines.2 - lines.0 > drawn.2 - drawn.0 + 2, "a rotated cube's AABB is wider than the cube");
        }
    }
}

fn wireframe_over_a_square(line_list: bool) {
    let gpu = GpuTest::new();
    let scene = |r: &mut Renderer, wireframe: bool| -> VkResult<RenderScene> {
        let o = object(r, &square(), Mat4::IDENTITY, &unlit(Vec3::splat(0.5)))?;
        let debug = DebugSettings { wireframe, line_list_wireframe: line_list, ..DebugSettings::default() };
        Ok(base(front_camera(), vec![o], debug))
    };
    let mut plain = gpu.render(W, H, |r| scene(r, false));
    let mut wired = gpu.render(W, H, |r| scene(r, true));
    let (a, b) = (plain.pixels("output"), wired.pixels("output"));
    let (la, lb) = (LinearImage::from(&a), LinearImage::from(&b));
    // The shared diagonal and the square's own edges carry the wire colour.
    for p in [Vec3::ZERO, Vec3::new(0.5, 0.5, 0.0), Vec3::new(0.0, -1.0, 0.0), Vec3::new(-1.0, 0.3, 0.0)] {
        let (x, y) = wired.project(p);
        let (x, y) = (x.round() as i32, y.round() as i32);
        let hit = (-2..=2)
            .flat_map(|dy| (-2..=2).map(move |dx| (x + dx, y + dy)))
            .filter(|&(x, y)| x >= 0 && y >= 0 && x < W as i32 && y < H as i32)
            .any(|(x, y)| is_wire(lb.at(x as u32, y as u32)));
        assert!(hit, "line_list={line_list}: no wire pixel near the edge point {p} ({x}, {y})");
    }
    // Inside each triangle, away from every edge, the image is exactly the shaded one.
    let mut changed_inside = 0;
    let mut inside = 0;
    for (cx, cy) in [(0.45f32, -0.45f32), (-0.45, 0.45)] {
        let (x, y) = wired.project(Vec3::new(cx, cy, 0.0));
        for dy in -4..=4 {
            for dx in -4..=4 {
                let i = (((y as i32 + dy) as u32 * W + (x as i32 + dx) as u32) * 4) as usize;
                inside += 1;
                if a.bytes[i..i + 4] != b.bytes[i..i + 4] {
                    changed_inside += 1;
                }
            }
        }
    }
    assert_eq!(changed_inside, 0, "line_list={line_list}: {changed_inside} of {inside} interior pixels changed");
    assert!(is_wire(lb.at(0, 0)) == is_wire(la.at(0, 0)), "outside the mesh nothing changes");
    // Edge lists cost a build and an upload: made only for the line-list fallback, never at load.
    assert!(!plain.renderer.wireframe_edges_built(), "no wireframe drawn, yet edge lists were built");
    let fallback = line_list || !gpu.ctx.device.features.fill_mode_non_solid;
    assert_eq!(wired.renderer.wireframe_edges_built(), fallback, "line_list={line_list}");
}

#[test]
fn wireframe_shows_triangle_edges_and_leaves_large_triangle_interiors_unchanged() {
    wireframe_over_a_square(false);
}

#[test]
fn line_list_wireframe_fallback_shows_the_same_edges() {
    wireframe_over_a_square(true);
}

fn floor_scene(r: &mut Renderer, material: &Material, view: DebugView) -> VkResult<RenderScene> {
    let floor = object(r, &builtin("plane"), Mat4::from_scale(Vec3::splat(40.0)), material)?;
    let camera = CameraView::look_at(Vec3::new(0.0, 2.0, 6.0), Vec3::new(0.0, 0.0, -4.0), 60.0);
    let mut scene = base(camera, vec![floor], DebugSettings { view: Some(view), ..DebugSettings::default() });
    scene.lights = vec![Light::directional(Vec3::new(-0.3, -1.0, -0.4), Vec3::ONE, 3.0)];
    scene.ambient = Vec3::splat(0.3);
    Ok(scene)
}

#[test]
fn normal_view_of_an_up_facing_floor_is_uniformly_the_plus_y_colour() {
    let gpu = GpuTest::new();
    let mut frame =
        gpu.render(W, H, |r| floor_scene(r, &Material::plain(Vec3::splat(0.7), 0.5, 0.0), DebugView::Normal));
    let pixels = frame.pixels("output");
    let rows = (H * 2 / 3)..H; // the floor fills the lower part of the image
    for y in rows {
        for x in 0..W {
            let i = ((y * W + x) * 4) as usize;
            let p = &pixels.bytes[i..i + 3];
            assert!(
                p[0].abs_diff(128) <= 1 && p[1] == 255 && p[2].abs_diff(128) <= 1,
                "({x}, {y}) is {p:?}, not the +Y colour (128, 255, 128)"
            );
        }
    }
}

#[test]
fn albedo_view_of_a_uniform_material_is_that_albedo() {
    let gpu = GpuTest::new();
    let albedo = Vec3::new(0.2, 0.5, 0.8);
    let mut frame = gpu.render(W, H, |r| floor_scene(r, &Material::plain(albedo, 0.4, 0.0), DebugView::Albedo));
    let image = frame.linear("output");
    for y in (H * 2 / 3)..H {
        for x in 0..W {
            let c = image.at(x, y).truncate();
            assert!((c - albedo).abs().max_element() < 0.01, "({x}, {y}) is {c}, not the albedo {albedo}");
        }
    }
}

#[test]
fn depth_view_brightens_monotonically_with_distance() {
    let gpu = GpuTest::new();
    let mut frame = gpu.render(W, H, |r| floor_scene(r, &Material::plain(Vec3::ONE, 0.5, 0.0), DebugView::Depth));
    let image = frame.linear("output");
    // Up the middle column from the bottom row (nearest floor) to the floor's far edge.
    let horizon = frame.project(Vec3::new(0.0, 0.0, -20.0)).1 as u32;
    let samples: Vec<f32> = (horizon + 3..H).rev().step_by(4).map(|y| image.at(W / 2, y).x).collect();
    assert!(samples.len() > 5);
    for pair in samples.windows(2) {
        assert!(pair[1] > pair[0], "farther floor must be brighter: {samples:?}");
    }
    assert!(samples[samples.len() - 1] - samples[0] > 0.1, "the depth view spreads the floor's range: {samples:?}");
}

#[test]
fn red_axis_of_an_unrotated_object_points_right_for_a_camera_looking_down_minus_z() {
    let gpu = GpuTest::new();
    let mut frame = gpu.render(W, H, |r| {
        let o = object(r, &builtin("cube"), Mat4::from_scale(Vec3::splat(0.6)), &unlit(Vec3::splat(0.4)))?;
        Ok(base(front_camera(), vec![o], DebugSettings { axes: true, ..DebugSettings::default() }))
    });
    let image = frame.linear("output");
    let (ox, oy) = frame.project(Vec3::ZERO);
    let red = image.bounds_where(|c| c.x > 0.8 && c.y < 0.2 && c.z < 0.2).expect("the red axis is drawn");
    let green = image.bounds_where(|c| c.y > 0.8 && c.x < 0.2 && c.z < 0.2).expect("the green axis is drawn");
    assert!(red.0 as f32 >= ox - 2.0 && red.2 as f32 > ox + 10.0, "red {red:?} runs right of the origin ({ox})");
    assert!((red.1 as f32 - oy).abs() < 3.0 && (red.3 as f32 - oy).abs() < 3.0, "red is horizontal: {red:?}");
    assert!((green.1 as f32) < oy - 10.0 && green.3 as f32 <= oy + 2.0, "green {green:?} runs up from {oy}");
}

#[test]
fn every_debug_view_renders_with_validation_clean() {
    let gpu = GpuTest::new();
    for name in DEBUG_VIEW_NAMES {
        let debug = DebugSettings::from_names(&[name]).unwrap();
        let mut frame = gpu.render(96, 64, |r| {
            let mut scene = floor_scene(r, &Material::plain(Vec3::splat(0.6), 0.5, 0.0), DebugView::Albedo)?;
            let cube = object(r, &builtin("cube"), Mat4::from_translation(Vec3::new(0.0, 0.5, -2.0)), &unlit(Vec3::X))?;
            scene.objects.push(cube);
            scene.lights[0].shadows = true;
            // A shadowed point light too, so the shadow view tiles cube faces.
            let mut point = Light::point(Vec3::new(1.0, 1.0, -1.0), 3.0, Vec3::ONE, 2.0);
            point.shadows = true;
            scene.lights.push(point);
            scene.debug = debug;
            Ok(scene)
        });
        let report = &frame.report;
        let span = format!(
            "debug/{}",
            if name == "wireframe" {
                "wireframe"
            } else if ["bounds", "axes", "lights"].contains(&name) {
                "lines"
            } else {
                "views"
            }
        );
        assert!(
            report.gpu_ms(&span).is_some(),
            "{name}: no {span} span in {:?}",
            report.passes.iter().map(|p| &p.name).collect::<Vec<_>>()
        );
        let _ = frame.pixels("output");
        gpu.assert_no_validation_errors();
    }
}

#[test]
fn frozen_culling_keeps_culling_against_the_frozen_view() {
    let gpu = GpuTest::new();
    let frame = gpu.render(96, 64, |r| {
        let cube = object(r, &builtin("cube"), Mat4::IDENTITY, &unlit(Vec3::X))?;
        let mut debug = DebugSettings::default();
        // Frozen while looking away from the cube; the camera now looks straight at it.
        let away = CameraView::look_at(Vec3::new(0.0, 0.0, 4.0), Vec3::new(0.0, 0.0, 10.0), 50.0);
        debug.freeze_culling(Some(&away), 96.0 / 64.0);
        Ok(base(front_camera(), vec![cube], debug))
    });
    assert_eq!(frame.report.gbuffer.culled, 1, "the cube is outside the frozen frustum");
    assert_eq!(frame.report.gbuffer.draws, 0);
}

#[test]
fn depth_tested_lines_hide_behind_geometry_and_on_top_lines_do_not() {
    let gpu = GpuTest::new();
    let scene = |r: &mut Renderer, on_top: bool| -> VkResult<RenderScene> {
        let wall = object(r, &square(), Mat4::from_scale(Vec3::splat(3.0)), &unlit(Vec3::splat(0.3)))?;
        let hidden = object(r, &builtin("cube"), Mat4::from_translation(Vec3::new(0.0, 0.0, -3.0)), &unlit(Vec3::X))?;
        let mut scene = base(front_camera(), vec![wall, hidden], DebugSettings::default());
        scene.debug = DebugSettings { bounds: true, on_top, ..DebugSettings::default() };
        // Only the hidden cube's box is of interest: the wall's lies on the screen's edges.
        Ok(scene)
    };
    let count = |image: &LinearImage, frame: &Rendered| {
        let (x0, y0) = frame.project(Vec3::new(-0.5, 0.5, -2.5));
        let (x1, y1) = frame.project(Vec3::new(0.5, -0.5, -2.5));
        let (x0, y0, x1, y1) = ((x0 - 4.0) as u32, (y0 - 4.0) as u32, (x1 + 4.0) as u32, (y1 + 4.0) as u32);
        (y0..=y1).flat_map(|y| (x0..=x1).map(move |x| (x, y))).filter(|&(x, y)| is_bounds_line(image.at(x, y))).count()
    };
    let mut tested = gpu.render(W, H, |r| scene(r, false));
    let mut on_top = gpu.render(W, H, |r| scene(r, true));
    let (a, b) = (tested.linear("output"), on_top.linear("output"));
    assert_eq!(count(&a, &tested), 0, "a box behind the wall is hidden when depth-tested");
    assert!(count(&b, &on_top) > 20, "and drawn over the wall on top");
}

#[test]
fn cascades_view_tints_near_floor_with_the_first_cascade_and_far_floor_with_the_next() {
    let gpu = GpuTest::new();
    let scene = |r: &mut Renderer, view: Option<DebugView>| -> VkResult<RenderScene> {
        let mut scene = floor_scene(r, &Material::plain(Vec3::splat(0.5), 0.8, 0.0), DebugView::Cascades)?;
        scene.lights[0].shadows = true;
        scene.debug.view = view;
        Ok(scene)
    };
    let mut plain = gpu.render(W, H, |r| scene(r, None));
    let mut tinted = gpu.render(W, H, |r| scene(r, Some(DebugView::Cascades)));
    let (a, b) = (plain.linear("output"), tinted.linear("output"));
    // Two cascades over 100 units (practical splits): the first ends near 15 units away.
    let near = tinted.project(Vec3::new(0.0, 0.0, 2.0));
    let far = tinted.project(Vec3::new(0.0, 0.0, -16.0));
    let tint =
        |(x, y): (f32, f32)| b.patch_mean_around(x as u32, y as u32, 3) - a.patch_mean_around(x as u32, y as u32, 3);
    let (n, f) = (tint(near), tint(far));
    assert!(n.x > n.y + 0.05 && n.x > n.z + 0.05, "near floor is tinted red (cascade 0): {n}");
    assert!(f.y > f.x + 0.05 && f.y > f.z + 0.05, "far floor is tinted green (cascade 1): {f}");
}

#[test]
fn the_shadow_view_tiles_every_map_as_a_square_as_large_as_fits() {
    let gpu = GpuTest::new();
    let mut frame = gpu.render(96, 64, |r| {
        let mut scene = floor_scene(r, &Material::plain(Vec3::splat(0.6), 0.5, 0.0), DebugView::Shadow)?;
        scene.lights[0].shadows = true;
        let mut point = Light::point(Vec3::new(1.0, 1.0, -1.0), 3.0, Vec3::ONE, 2.0);
        point.shadows = true;
        scene.lights.push(point);
        Ok(scene)
    });
    // 2 cascades and 6 cube faces: 4 columns of 24 px squares fill 96 x 48; the rows below are
    // the background (0.1, 0, 0.1), and so is nothing above them.
    let pixels = frame.pixels("output");
    let is_background = |x: u32, y: u32| {
        let i = ((y * 96 + x) * 4) as usize;
        let p = &pixels.bytes[i..i + 3];
        p[0].abs_diff(26) <= 2 && p[1] <= 2 && p[2].abs_diff(26) <= 2
    };
    let background_rows: Vec<u32> = (0..64).filter(|&y| (0..96).all(|x| is_background(x, y))).collect();
    assert_eq!(background_rows, (48..64).collect::<Vec<_>>(), "square 24 px tiles leave rows 48-63 empty");
    let tiles_shown = (0..48).step_by(24).flat_map(|y| (0..96).step_by(24).map(move |x| (x + 12, y + 12)));
    assert_eq!(tiles_shown.filter(|&(x, y)| !is_background(x, y)).count(), 8, "all eight maps are drawn");
}

#[test]
fn the_light_tiles_view_tints_exactly_the_tiles_a_light_reaches() {
    let gpu = GpuTest::new();
    // One small point light on the left of the floor, no sun: most tiles list no light.
    let build = |r: &mut Renderer, view: Option<DebugView>| {
        let mut scene = floor_scene(r, &Material::plain(Vec3::splat(0.6), 0.5, 0.0), DebugView::Albedo)?;
        scene.lights = vec![Light::point(Vec3::new(-3.0, 0.5, -3.0), 1.5, Vec3::ONE, 3.0)];
        scene.debug.view = view;
        Ok(scene)
    };
    let mut shaded = gpu.render(W, H, |r| build(r, None));
    let mut tiled = gpu.render(W, H, |r| build(r, Some(DebugView::LightTiles)));
    let (a, b) = (shaded.pixels("output"), tiled.pixels("output"));
    let tiles = tiled.renderer.light_tiles();
    let (mut lit, mut dark) = (0, 0);
    for ty in 0..tiles.tiles_y {
        for tx in 0..tiles.tiles_x {
            // The tile's centre pixel (away from the marked edges).
            let (x, y) = ((tx * 16 + 8).min(W - 1), (ty * 16 + 8).min(H - 1));
            let i = ((y * W + x) * 4) as usize;
            let same = a.bytes[i..i + 3] == b.bytes[i..i + 3];
            if tiles.lights_of(tx, ty).is_empty() {
                assert!(same, "tile ({tx}, {ty}) lists no light but is tinted");
                dark += 1;
            } else {
                assert!(!same, "tile ({tx}, {ty}) lists a light but is not tinted");
                lit += 1;
            }
        }
    }
    assert!(lit > 0 && dark > lit, "{lit} tiles with the light, {dark} without");
}
