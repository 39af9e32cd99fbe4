//! Shadows on pixels: every light kind casts, cube faces are right, cascades cover near to far
//! and stay put, off-screen casters cast, PCF is soft, and lit floors show no acne.

use glam::{Mat4, Vec3};
use piazza::assets::builtin_mesh;
use piazza::render::scene_input::{Cull, ShadowSettings};
use piazza::render::{CameraView, DrawObject, Light, LightKind, Material, RenderScene, Renderer};
use piazza::testing::pixels::luminance;
use piazza::testing::{GpuTest, LinearImage, Rendered};
use piazza::vk::VkResult;

fn object(r: &mut Renderer, mesh: &str, world: Mat4, m: &Material) -> VkResult<DrawObject> {
    let mesh = r.add_mesh(&builtin_mesh(mesh).unwrap())?;
    let material = r.add_material("test", m)?;
    Ok(DrawObject { mesh, world, material, index_range: None, cast_shadows: true })
}

fn grey() -> Material {
    Material::plain(Vec3::splat(0.7), 0.9, 0.0)
}

fn shadowed(mut light: Light) -> Light {
    light.shadows = true;
    light
}

fn settings() -> ShadowSettings {
    ShadowSettings { map_size: 512, cascades: 4, filter: 1, distance: 100.0 }
}

/// A 0.5 x 2 x 0.5 box on a floor, seen from above, lit by `light` only.
fn tall_box(r: &mut Renderer, light: Light) -> VkResult<RenderScene> {
    let floor = object(r, "plane", Mat4::from_scale(Vec3::splat(20.0)), &grey())?;
    let post = object(
        r,
        "cube",
        Mat4::from_scale_rotation_translation(Vec3::new(0.5, 2.0, 0.5), Default::default(), Vec3::new(0.0, 1.0, 0.0)),
        &grey(),
    )?;
    Ok(RenderScene {
        camera: CameraView::look_at(Vec3::new(0.0, 9.0, 0.01), Vec3::ZERO, 45.0),
        objects: vec![floor, post],
        lights: vec![shadowed(light)],
        ambient: Vec3::splat(0.01),
        shadows: settings(),
        ..RenderScene::default()
    })
}

fn lum_at(frame: &Rendered, img: &LinearImage, p: Vec3) -> f32 {
    let (x, y) = frame.project(p);
    luminance(img.patch_mean_around(x as u32, y as u32, 3))
}

#[test]
fn every_light_kind_casts_away_from_itself() {
    let gpu = GpuTest::new();
    let cone = LightKind::Spot { range: 20.0, inner_angle: 50f32.to_radians(), outer_angle: 60f32.to_radians() };
    let direction = Vec3::new(-2.0, -3.0, 0.0).normalize();
    let mut spot = Light::new(cone, Vec3::new(2.0, 3.0, 0.0), direction, Vec3::ONE, 30.0);
    (spot.shadows, spot.shadow_bias, spot.shadow_normal_bias) = (true, 0.02, 1.8);
    let lights = [
        ("directional", Light::directional(Vec3::new(-1.0, -1.0, 0.0), Vec3::ONE, 3.0)),
        ("spot", spot),
        ("point", Light::point(Vec3::new(1.2, 2.5, 0.0), 20.0, Vec3::ONE, 30.0)),
    ];
    for (name, light) in lights {
        let mut frame = gpu.render(128, 128, |r| tall_box(r, light));
        let img = frame.linear("hdr");
        // The light is on the +X side: the shadow falls towards -X, the mirrored patch is lit.
        let shadow = lum_at(&frame, &img, Vec3::new(-0.9, 0.0, 0.0));
        let lit = lum_at(&frame, &img, Vec3::new(0.9, 0.0, 0.0));
        assert!(lit > 5.0 * shadow, "{name}: shadowed patch {shadow} should be 5x darker than the lit one {lit}");
        assert!(lit > 0.05, "{name}: the lit patch is lit ({lit})");
    }
}

#[test]
fn a_point_light_casts_through_every_cube_face() {
    // A closed room with the light at its centre and an occluder between the light and each of
    // five walls (four sides and the ceiling): each wall shows the occluder's shadow.
    let gpu = GpuTest::new();
    let mut inside = grey();
    inside.cull = Cull::Front; // seen from inside
    let light_at = Vec3::new(0.0, 2.0, 0.0);
    let occluders = [Vec3::X, Vec3::NEG_X, Vec3::Z, Vec3::NEG_Z, Vec3::Y];
    for axis in occluders {
        let mut frame = gpu.render(96, 96, |r| {
            let room =
                object(r, "cube", Mat4::from_translation(light_at) * Mat4::from_scale(Vec3::splat(8.0)), &inside)?;
            let mut objects = vec![room];
            for a in occluders {
                objects.push(object(
                    r,
                    "cube",
                    Mat4::from_translation(light_at + a * 1.5) * Mat4::from_scale(Vec3::splat(0.6)),
                    &grey(),
                )?);
            }
            // Look at the wall behind this occluder from off to one side, so the occluder itself
            // is not in the way.
            // Diagonally between the neighbouring occluders, so none of them is in the way.
            let (side, up_axis) =
                if axis.y.abs() > 0.5 { (Vec3::X, Vec3::Z) } else { (Vec3::Y.cross(axis).normalize(), Vec3::Y) };
            let eye = light_at - axis * 0.5 + side * 0.9 + up_axis * 0.9;
            let up = if axis.y.abs() > 0.5 { Vec3::Z } else { Vec3::Y };
            let camera = CameraView {
                world: Mat4::look_at_rh(eye, light_at + axis * 4.0, up).inverse(),
                ..CameraView::default()
            };
            Ok(RenderScene {
                camera,
                objects,
                lights: vec![shadowed(Light::point(light_at, 30.0, Vec3::ONE, 40.0))],
                shadows: settings(),
                ..RenderScene::default()
            })
        });
        let img = frame.linear("hdr");
        let behind = lum_at(&frame, &img, light_at + axis * 4.0);
        let side = if axis.y.abs() > 0.5 { Vec3::X } else { Vec3::Y.cross(axis).normalize() };
        let beside = lum_at(&frame, &img, light_at + axis * 4.0 + side * 2.0);
        assert!(beside > 5.0 * behind, "wall behind the {axis} occluder: {behind} vs beside it {beside}");
    }
}

/// A long floor with posts from near to far, the sun low from +X.
fn posts(r: &mut Renderer, camera: CameraView) -> VkResult<RenderScene> {
    let mut objects = vec![object(
        r,
        "plane",
        Mat4::from_translation(Vec3::new(0.0, 0.0, -50.0)) * Mat4::from_scale(Vec3::new(40.0, 1.0, 120.0)),
        &grey(),
    )?];
    for z in POSTS {
        objects.push(object(
            r,
            "cube",
            Mat4::from_scale_rotation_translation(Vec3::new(2.0, 3.0, 4.0), Default::default(), Vec3::new(0.0, 1.5, z)),
            &grey(),
        )?);
    }
    Ok(RenderScene {
        camera,
        objects,
        lights: vec![shadowed(Light::directional(Vec3::new(-1.0, -0.8, 0.0), Vec3::ONE, 3.0))],
        ambient: Vec3::splat(0.02),
        shadows: settings(),
        ..RenderScene::default()
    })
}

const POSTS: [f32; 5] = [-4.0, -10.0, -22.0, -45.0, -80.0];

/// High above the row of posts, so neither side of any post hides the floor beside it.
fn posts_camera() -> CameraView {
    CameraView::look_at(Vec3::new(0.0, 25.0, 15.0), Vec3::new(0.0, 0.0, -35.0), 70.0)
}

#[test]
fn every_cascade_casts_from_near_to_far() {
    let gpu = GpuTest::new();
    let mut frame = gpu.render(384, 216, |r| posts(r, posts_camera()));
    let img = frame.linear("hdr");
    let lum_at = |frame: &Rendered, img: &LinearImage, p: Vec3| {
        let (x, y) = frame.project(p);
        luminance(img.at(x as u32, y as u32)) // one pixel: far posts are only a few pixels wide
    };
    for z in POSTS {
        let (x, y) = frame.project(Vec3::new(0.0, 0.0, z));
        assert!(x > 4.0 && x < 380.0 && y > 4.0 && y < 212.0, "post at z = {z} is on screen at ({x}, {y})");
        // Just beyond the post's foot on the shadow side (-X), and the mirrored lit side.
        let shadow = lum_at(&frame, &img, Vec3::new(-2.9, 0.0, z));
        let lit = lum_at(&frame, &img, Vec3::new(2.9, 0.0, z));
        assert!(lit > 2.5 * shadow, "post at z = {z}: shadow {shadow}, lit {lit}");
    }
}

#[test]
fn a_sub_texel_camera_move_leaves_the_shadow_maps_unchanged() {
    let gpu = GpuTest::new();
    let mut maps = Vec::new();
    for offset in [0.0, 1e-5] {
        let mut frame = gpu.render(128, 72, |r| {
            let mut camera = posts_camera();
            camera.world = Mat4::from_translation(Vec3::new(offset, 0.0, 0.0)) * camera.world;
            posts(r, camera)
        });
        let plan = frame.renderer.shadow_plan().views.clone();
        let layers: Vec<Vec<u8>> = (0..4).map(|l| frame.renderer.read_shadow_layer(l).unwrap().bytes).collect();
        maps.push((plan, layers));
    }
    assert_eq!(maps[0].0, maps[1].0, "the cascade matrices moved");
    for l in 0..4 {
        assert!(maps[0].1[l] == maps[1].1[l], "cascade {l}'s shadow map changed");
    }
}

#[test]
fn an_object_outside_the_view_still_casts_into_it() {
    let gpu = GpuTest::new();
    let render = |with_caster: bool| {
        let mut frame = gpu.render(128, 128, move |r| {
            let floor = object(r, "plane", Mat4::from_scale(Vec3::splat(30.0)), &grey())?;
            let mut objects = vec![floor];
            if with_caster {
                // High above and behind the camera: outside its frustum, but between sun and floor.
                objects.push(object(
                    r,
                    "cube",
                    Mat4::from_translation(Vec3::new(-6.0, 6.0, 0.0)) * Mat4::from_scale(Vec3::splat(2.0)),
                    &grey(),
                )?);
            }
            Ok(RenderScene {
                camera: CameraView::look_at(Vec3::new(0.0, 5.0, 0.01), Vec3::ZERO, 40.0),
                objects,
                lights: vec![shadowed(Light::directional(Vec3::new(1.0, -1.0, 0.0), Vec3::ONE, 3.0))],
                shadows: settings(),
                ..RenderScene::default()
            })
        });
        let culled = frame.report.gbuffer.culled;
        (frame.linear("hdr"), culled)
    };
    let ((with, culled), (without, _)) = (render(true), render(false));
    assert_eq!(culled, 1, "the caster is outside the camera's frustum");
    let centre = |img: &LinearImage| luminance(img.patch_mean_around(64, 64, 8));
    assert!(
        centre(&with) < 0.2 * centre(&without),
        "its shadow lands in view: {} vs {}",
        centre(&with),
        centre(&without)
    );
}

#[test]
fn pcf_softens_the_edge_and_a_larger_kernel_widens_it() {
    let gpu = GpuTest::new();
    let intermediate = |filter: u32| {
        let mut frame = gpu.render(128, 128, move |r| {
            let mut s = tall_box(r, Light::directional(Vec3::new(-1.0, -1.0, 0.0), Vec3::ONE, 3.0))?;
            s.shadows.filter = filter;
            s.ambient = Vec3::ZERO;
            Ok(s)
        });
        let img = frame.linear("hdr");
        let lit = lum_at(&frame, &img, Vec3::new(2.0, 0.0, 2.0));
        img.texels.iter().filter(|&&c| (0.1 * lit..0.9 * lit).contains(&luminance(c))).count()
    };
    let (hard, soft, softer) = (intermediate(0), intermediate(1), intermediate(3));
    assert!(soft > hard, "PCF makes intermediate values: {hard} -> {soft}");
    assert!(softer > soft, "a larger kernel widens the penumbra: {soft} -> {softer}");
}

#[test]
fn a_grazing_sun_leaves_open_floor_free_of_acne() {
    let gpu = GpuTest::new();
    let mut frame = gpu.render(128, 128, |r| {
        let mut s = tall_box(r, Light::directional(Vec3::new(-1.0, -0.18, -0.3), Vec3::ONE, 3.0))?;
        s.ambient = Vec3::ZERO;
        Ok(s)
    });
    let img = frame.linear("hdr");
    // Open floor on the lit side, away from the box and its long shadow.
    let (x, y) = frame.project(Vec3::new(2.0, 0.0, 2.5));
    let patch: Vec<f32> = (0..10)
        .flat_map(|dy| (0..10).map(move |dx| (dx, dy)))
        .map(|(dx, dy)| luminance(img.at(x as u32 + dx, y as u32 + dy)))
        .collect();
    let mean = patch.iter().sum::<f32>() / patch.len() as f32;
    let variance = patch.iter().map(|v| (v - mean).powi(2)).sum::<f32>() / patch.len() as f32;
    assert!(mean > 0.05, "the patch is lit: {mean}");
    assert!(variance.sqrt() < 0.02 * mean.max(1e-3) + 1e-3, "acne: mean {mean}, std {}", variance.sqrt());
}

// Casters are drawn into shadow maps with the faces their materials draw, through their own
// winding, or not at all with `cast_shadows` false; both culling paths, and every light kind
// whose views differ in handedness (a point light's cube faces are rendered mirrored). A closed
// box mirrored by a negative scale shadows the floor exactly as the plain box does (its far
// faces never reached the map); a box that does not cast leaves the floor as lit as with no box
// at all; a single-sided sheet whose front faces point away from the light casts nothing, and
// the same sheet two-sided casts.
#[test]
fn casters_cast_with_the_faces_their_materials_draw_or_not_at_all() {
    use piazza::render::gpu_cull::CullingMode;
    let gpu = GpuTest::new();
    let lights = [
        ("directional", Light::directional(Vec3::new(-1.0, -1.0, 0.0), Vec3::ONE, 3.0)),
        ("point", Light::point(Vec3::new(1.2, 2.5, 0.0), 20.0, Vec3::ONE, 30.0)),
    ];
    let box_at = |sx: f32, x: f32| {
        Mat4::from_scale_rotation_translation(Vec3::new(sx, 2.0, 0.5), Default::default(), Vec3::new(x, 1.0, 0.0))
    };
    // A sheet at y = 1 over the floor, facing down (away from the light).
    let centre = Vec3::new(0.0, 1.0, 0.0);
    let sheet = Mat4::from_translation(centre)
        * Mat4::from_rotation_x(180f32.to_radians())
        * Mat4::from_scale(Vec3::splat(0.5));
    for mode in [CullingMode::Gpu, CullingMode::Cpu] {
        for (name, light) in lights {
            // The second object: its world, whether it casts, and its material's culling.
            let render = |world: Mat4, casts: bool, mesh: &str, cull: Cull| {
                gpu.render(128, 128, |r| {
                    r.set_culling_mode(mode);
                    let mut scene = tall_box(r, light)?;
                    let mut m = grey();
                    m.cull = cull;
                    scene.objects[1] = object(r, mesh, world, &m)?;
                    scene.objects[1].cast_shadows = casts;
                    Ok(scene)
                })
            };
            let probe = |frame: &mut Rendered, p: Vec3| {
                let img = frame.linear("hdr");
                lum_at(frame, &img, p)
            };
            let shadow_at = Vec3::new(-0.9, 0.0, 0.0);
            // Where the light through the sheet's centre meets the floor.
            let hit = match light.kind {
                LightKind::Directional => centre + light.direction / -light.direction.y * centre.y,
                _ => light.position + (centre - light.position) * (light.position.y / (light.position.y - centre.y)),
            };
            // No second object near: the box far outside the light's reach and the view.
            let mut open = render(box_at(0.5, 500.0), true, "cube", Cull::Back);
            let (open_box, open_sheet) = (probe(&mut open, shadow_at), probe(&mut open, hit));
            let mut plain = render(box_at(0.5, 0.0), true, "cube", Cull::Back);
            let mut mirrored = render(box_at(-0.5, 0.0), true, "cube", Cull::Back);
            let mut no_caster = render(box_at(0.5, 0.0), false, "cube", Cull::Back);
            let mut single = render(sheet, true, "plane", Cull::Back);
            let mut double = render(sheet, true, "plane", Cull::None);
            let (shadow, uncast) = (probe(&mut plain, shadow_at), probe(&mut no_caster, shadow_at));
            let (one_sided, two_sided) = (probe(&mut single, hit), probe(&mut double, hit));
            let what = format!("{name}, {mode:?} culling");
            println!(
                "{what}: open floor {open_box:.4} / {open_sheet:.4}; box {shadow:.4}, non-caster {uncast:.4}; \
                 sheet one-sided {one_sided:.4}, two-sided {two_sided:.4}"
            );
            assert!(open_box > 5.0 * shadow, "{what}: the box shadows the floor ({shadow} against {open_box})");
            let (a, b) = (plain.linear("hdr"), mirrored.linear("hdr"));
            let worst = a.texels.iter().zip(&b.texels).map(|(a, b)| (*a - *b).abs().max_element()).fold(0.0, f32::max);
            assert!(worst < 1e-4, "{what}: the mirrored box changed the image by {worst}");
            assert!(
                (uncast - open_box).abs() < 0.02 * open_box,
                "{what}: a non-caster shadows ({uncast} against {open_box})"
            );
            assert!(
                (one_sided - open_sheet).abs() < 0.02 * open_sheet,
                "{what}: a sheet facing away casts ({one_sided} against {open_sheet})"
            );
            assert!(
                open_sheet > 5.0 * two_sided,
                "{what}: the two-sided sheet casts ({two_sided} against {open_sheet})"
            );
        }
    }
}
