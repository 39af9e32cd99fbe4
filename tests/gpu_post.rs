//! SSAO, sky, fog, tonemapping and the LDR post chain, measured on pixels.

use glam::{Mat4, Quat, Vec3, Vec4};
use piazza::assets::builtin_mesh;
use piazza::render::scene_input::{Shader, SsaoSettings};
use piazza::render::{CameraView, DrawObject, Light, Material, RenderScene, Renderer};
use piazza::scene::{Fog, FogMode, PostEffect, TonemapOperator};
use piazza::testing::pixels::luminance;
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

/// A unit cube resting on a wide floor, seen from the front and above; ambient light only
/// unless `sun` is given.
fn box_on_floor(r: &mut Renderer, ssao: bool, ambient: f32, sun: bool) -> VkResult<RenderScene> {
    let grey = Material::plain(Vec3::splat(0.7), 0.9, 0.0);
    let floor = object(r, "plane", Mat4::from_scale(Vec3::splat(20.0)), &grey)?;
    let cube = object(r, "cube", Mat4::from_translation(Vec3::new(0.0, 0.5, 0.0)), &grey)?;
    Ok(RenderScene {
        camera: CameraView::look_at(Vec3::new(0.0, 1.6, 3.0), Vec3::new(0.0, 0.3, 0.0), 50.0),
        objects: vec![floor, cube],
        lights: if sun { vec![Light::directional(Vec3::new(-0.3, -1.0, -0.5), Vec3::ONE, 3.0)] } else { vec![] },
        ambient: Vec3::splat(ambient),
        sky_color: Vec3::new(0.3, 0.4, 0.6),
        ssao: ssao.then_some(SsaoSettings { samples: 32, radius: 0.5, half_res: false }),
        tonemap: TonemapOperator::None,
        ..RenderScene::default()
    })
}

#[test]
fn ssao_darkens_the_inside_corner_of_a_box_on_a_floor() {
    let gpu = GpuTest::new();
    let mut frame = gpu.render(160, 120, |r| box_on_floor(r, true, 1.0, false));
    let ao = frame.linear("ao");
    // Where the box's front face meets the floor, and open floor well in front of it.
    let (cx, cy) = frame.project(Vec3::new(0.0, 0.02, 0.55));
    let (ox, oy) = frame.project(Vec3::new(1.6, 0.0, -1.0));
    assert!(ox < 160.0 && oy < 120.0, "the open-floor probe is on screen");
    let corner = (0..7)
        .flat_map(|dy| (0..7).map(move |dx| (dx, dy)))
        .map(|(dx, dy)| ao.at(cx as u32 + dx - 3, cy as u32 + dy - 3).x)
        .fold(1.0, f32::min);
    let open = ao.patch_mean_around(ox as u32, oy as u32, 3).x;
    assert!(open > 0.9, "open floor is barely occluded: {open}");
    assert!(corner < open - 0.15, "the crease ({corner}) should be darker than open floor ({open})");
}

// SSAO and the lighting resolve run only where geometry was drawn (a read-only depth test before
// the shader); the sky's pixels keep the targets' clear values, which must be what the shaders
// wrote there before: AO 1, and radiance 0 with coverage 0 for the composite. The half-resolution
// sample pass, which cannot test against the full-size depth, marks the sky itself, and both
// paths give the same occlusion.
#[test]
fn passes_bounded_to_geometry_leave_the_sky_unoccluded_and_unlit_at_either_resolution() {
    let gpu = GpuTest::new();
    let render = |half_res: bool| {
        gpu.render(160, 120, |r| {
            let mut scene = box_on_floor(r, true, 1.0, true)?;
            // Looking over the floor's far edge: the top rows see sky.
            scene.camera = CameraView::look_at(Vec3::new(0.0, 1.0, 3.0), Vec3::new(0.0, 0.9, 0.0), 60.0);
            scene.ssao = Some(SsaoSettings { samples: 32, radius: 0.5, half_res });
            Ok(scene)
        })
    };
    let (mut full, mut half) = (render(false), render(true));
    let (depth, ao_full, ao_half, hdr) =
        (full.linear("depth"), full.linear("ao"), half.linear("ao"), full.linear("hdr"));
    let sky: Vec<(u32, u32)> =
        (0..120).flat_map(|y| (0..160).map(move |x| (x, y))).filter(|&(x, y)| depth.at(x, y).x <= 0.0).collect();
    let ground: Vec<(u32, u32)> =
        (0..120).flat_map(|y| (0..160).map(move |x| (x, y))).filter(|&(x, y)| depth.at(x, y).x > 0.0).collect();
    assert!(sky.len() > 1000 && ground.len() > 1000, "{} sky and {} geometry pixels", sky.len(), ground.len());
    for &(x, y) in &sky {
        assert_eq!(ao_full.at(x, y).x, 1.0, "full-resolution AO of the sky at ({x}, {y})");
        assert_eq!(ao_half.at(x, y).x, 1.0, "half-resolution AO of the sky at ({x}, {y})");
        assert_eq!(hdr.at(x, y), Vec4::ZERO, "the resolve left the sky at ({x}, {y}) for the composite");
    }
    let mean = |ao: &LinearImage| ground.iter().map(|&(x, y)| ao.at(x, y).x).sum::<f32>() / ground.len() as f32;
    let (m_full, m_half) = (mean(&ao_full), mean(&ao_half));
    let occluded = ground.iter().filter(|&&(x, y)| ao_full.at(x, y).x < 0.9).count();
    println!("geometry AO mean: full {m_full:.4}, half {m_half:.4}; {occluded} pixels below 0.9");
    assert!(occluded > 50, "the box's crease is occluded");
    assert!((m_full - m_half).abs() < 0.02, "full {m_full} against half {m_half}");
    assert!(ground.iter().all(|&(x, y)| hdr.at(x, y).w == 1.0), "every geometry pixel was resolved");
}

#[test]
fn ssao_never_touches_direct_light() {
    let gpu = GpuTest::new();
    let mut on = gpu.render(160, 120, |r| box_on_floor(r, true, 0.0, true));
    let mut off = gpu.render(160, 120, |r| box_on_floor(r, false, 0.0, true));
    assert_eq!(
        on.pixels("output").bytes,
        off.pixels("output").bytes,
        "with no ambient light, SSAO must change nothing"
    );
}

#[test]
fn blurred_ao_does_not_bleed_across_a_silhouette() {
    // A sphere far in front of a wall: nothing occludes the wall, so wall pixels right beside the
    // silhouette must be as open as wall pixels far from it.
    let gpu = GpuTest::new();
    let mut frame = gpu.render(160, 120, |r| {
        let grey = Material::plain(Vec3::splat(0.7), 0.9, 0.0);
        let wall =
            object(r, "plane", Mat4::from_rotation_x(90f32.to_radians()) * Mat4::from_scale(Vec3::splat(40.0)), &grey)?;
        let sphere = object(r, "sphere", Mat4::from_translation(Vec3::new(0.0, 0.0, 6.0)), &grey)?;
        Ok(RenderScene {
            camera: CameraView::look_at(Vec3::new(0.0, 0.0, 9.0), Vec3::ZERO, 40.0),
            objects: vec![wall, sphere],
            ambient: Vec3::ONE,
            ssao: Some(SsaoSettings { samples: 32, radius: 0.5, half_res: false }),
            ..RenderScene::default()
        })
    });
    let ao = frame.linear("ao");
    let (cx, cy) = frame.project(Vec3::new(0.0, 0.0, 6.0));
    let (ex, _) = frame.project(Vec3::new(0.5, 0.0, 6.0));
    let beside = ao.patch_mean_around(ex as u32 + 3, cy as u32, 2).x;
    let far = ao.patch_mean_around(150, 10, 3).x;
    assert!(cx < ex);
    assert!((beside - far).abs() < 0.05, "wall beside the silhouette {beside} vs far wall {far}");
}

#[test]
fn sky_fills_empty_pixels_with_a_vertical_gradient_and_not_geometry() {
    let gpu = GpuTest::new();
    let zenith = Vec3::new(0.1, 0.2, 0.6);
    let mut frame = gpu.render(96, 96, |r| {
        let cube = object(r, "cube", Mat4::IDENTITY, &unlit(Vec3::new(1.0, 0.0, 0.0)))?;
        Ok(RenderScene {
            camera: CameraView::look_at(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, 60.0),
            objects: vec![cube],
            sky_color: zenith,
            tonemap: TonemapOperator::None,
            ..RenderScene::default()
        })
    });
    let out = frame.linear("output");
    let top = out.at(2, 0).truncate();
    let horizon = out.at(2, 48).truncate();
    assert!(
        (top.z - zenith.z).abs() < (horizon.z - zenith.z).abs(),
        "the top ({top}) is nearer the zenith colour than the horizon ({horizon})"
    );
    assert!(horizon.x > top.x, "the horizon is paler: {horizon} vs {top}");
    assert!((out.at(2, 0) - out.at(93, 0)).abs().max_element() < 0.01, "a level camera's sky is the same across a row");
    let cube = out.at(48, 48);
    assert!(cube.x > 0.9 && cube.y < 0.05, "geometry is not sky: {cube}");
}

#[test]
fn cube_map_faces_are_oriented_by_direction() {
    // Six coloured faces in Vulkan's order (+X, -X, +Y, -Y, +Z, -Z): looking along each axis
    // shows that face's colour. This pins the face order and orientation.
    let colors: [[u8; 4]; 6] = [
        [255, 0, 0, 255],
        [0, 255, 255, 255],
        [0, 255, 0, 255],
        [255, 0, 255, 255],
        [0, 0, 255, 255],
        [255, 255, 0, 255],
    ];
    let faces: Vec<u8> = colors.iter().flat_map(|c| c.iter().copied().cycle().take(4 * 4 * 4)).collect();
    let gpu = GpuTest::new();
    let axes = [Vec3::X, Vec3::NEG_X, Vec3::Y, Vec3::NEG_Y, Vec3::Z, Vec3::NEG_Z];
    for (face, axis) in axes.iter().enumerate() {
        let mut frame = gpu.render(16, 16, |r| {
            let sky = r.add_cube_map(&piazza::render::materials::TextureUpload {
                name: "six faces",
                width: 4,
                height: 4,
                srgb: false,
                levels: vec![&faces],
            })?;
            // A camera looking down `axis` (its local -Z), with any up that is not parallel.
            let up = if axis.y.abs() > 0.5 { Vec3::Z } else { Vec3::Y };
            let world = Mat4::look_at_rh(Vec3::ZERO, *axis, up).inverse();
            Ok(RenderScene {
                camera: CameraView { world, ..CameraView::default() },
                skybox: Some(sky),
                tonemap: TonemapOperator::None,
                ..RenderScene::default()
            })
        });
        let centre = frame.pixels("output").bytes[(8 * 16 + 8) * 4..][..3].to_vec();
        assert_eq!(centre, colors[face][..3], "looking along {axis} should show face {face}");
    }
}

/// A long floor under light from straight above, seen at a low angle.
fn receding_floor(r: &mut Renderer, fog: Option<Fog>) -> VkResult<RenderScene> {
    let floor = object(
        r,
        "plane",
        Mat4::from_scale(Vec3::new(20.0, 1.0, 400.0)),
        &Material::plain(Vec3::splat(0.5), 1.0, 0.0),
    )?;
    Ok(RenderScene {
        camera: CameraView::look_at(Vec3::new(0.0, 1.0, 0.0), Vec3::new(0.0, 0.6, -10.0), 50.0),
        objects: vec![floor],
        lights: vec![Light::directional(Vec3::NEG_Y, Vec3::ONE, 1.0)],
        fog,
        tonemap: TonemapOperator::None,
        ..RenderScene::default()
    })
}

#[test]
fn fog_moves_the_floor_toward_its_colour_with_distance() {
    let gpu = GpuTest::new();
    let fog_color = Vec3::new(0.9, 0.3, 0.1);
    let fog = Fog { mode: FogMode::Exponential { density: 0.08 }, color: fog_color, height: None };
    let mut foggy = gpu.render(64, 128, |r| receding_floor(r, Some(fog)));
    let mut clear = gpu.render(64, 128, |r| receding_floor(r, None));
    let (f, c) = (foggy.linear("output"), clear.linear("output"));
    // Rows from the bottom (near) up towards the horizon (far), all on the floor.
    let rows = [127u32, 110, 95, 85, 78];
    let towards_fog: Vec<f32> =
        rows.iter().map(|&y| (f.patch_mean(8, y, 48, 1).truncate() - fog_color).length()).collect();
    for w in towards_fog.windows(2) {
        assert!(w[1] < w[0], "distance to the fog colour shrinks with depth: {towards_fog:?}");
    }
    let plain: Vec<Vec4> = rows.iter().map(|&y| c.patch_mean(8, y, 48, 1)).collect();
    for p in &plain {
        assert!((luminance(*p) - luminance(plain[0])).abs() < 0.02, "without fog the floor is even: {plain:?}");
    }
}

/// 17 unlit quads with radiance 0, 1, .., 16 in a row, tonemapped with `op`.
fn ramp(gpu: &GpuTest, op: TonemapOperator) -> Vec<f32> {
    let mut frame = gpu.render(170, 10, |r| {
        let mut objects = Vec::new();
        for i in 0..17 {
            let m = unlit(Vec3::splat(i as f32));
            let world = Mat4::from_scale_rotation_translation(
                Vec3::new(1.0, 1.0, 1.0),
                Quat::from_rotation_x(90f32.to_radians()),
                Vec3::new(i as f32 - 8.0, 0.0, 0.0),
            );
            objects.push(object(r, "plane", world, &m)?);
        }
        let camera = CameraView {
            world: Mat4::from_translation(Vec3::new(0.0, 0.0, 10.0)),
            projection: piazza::scene::Projection::Orthographic { height: 1.0, near: 0.1, far: 100.0 },
        };
        Ok(RenderScene { camera, objects, tonemap: op, ..RenderScene::default() })
    });
    let out = frame.linear("output");
    (0..17).map(|i| luminance(out.at(i * 10 + 5, 5))).collect()
}

#[test]
fn every_tonemap_operator_is_monotonic_within_0_1_and_none_clamps() {
    let gpu = GpuTest::new();
    use TonemapOperator::*;
    for op in [Reinhard, Aces, Agx, Uncharted2, KhronosNeutral] {
        let v = ramp(&gpu, op);
        assert!(v[0] < 0.01, "{op:?}: black stays black: {v:?}");
        for w in v.windows(2) {
            assert!(w[1] >= w[0] - 1e-3, "{op:?} is not monotonic: {v:?}");
        }
        assert!(v.iter().all(|&x| (0.0..=1.0).contains(&x)), "{op:?}: {v:?}");
        assert!(v[16] > v[1], "{op:?} compresses but keeps order: {v:?}");
    }
    let none = ramp(&gpu, None);
    assert!((none[1] - 1.0).abs() < 0.01 && (none[16] - 1.0).abs() < 0.01, "none clamps: {none:?}");
}

/// The box on the floor with `post`, lit and tonemapped.
fn post_render(gpu: &GpuTest, post: Vec<PostEffect>) -> (LinearImage, Vec<u8>, piazza::testing::Rendered) {
    let mut frame = gpu.render(160, 120, move |r| {
        let mut s = box_on_floor(r, false, 0.2, true)?;
        s.tonemap = TonemapOperator::Aces;
        s.post = post;
        Ok(s)
    });
    let img = frame.linear("output");
    let bytes = frame.pixels("output").bytes;
    (img, bytes, frame)
}

/// Sum of squared 4-neighbour Laplacians of luminance: local contrast.
fn laplacian_energy(img: &LinearImage) -> f32 {
    let l = |x: u32, y: u32| luminance(img.at(x, y));
    let mut e = 0.0;
    for y in 1..img.height - 1 {
        for x in 1..img.width - 1 {
            let lap = 4.0 * l(x, y) - l(x - 1, y) - l(x + 1, y) - l(x, y - 1) - l(x, y + 1);
            e += lap * lap;
        }
    }
    e
}

#[test]
fn sharpen_raises_local_contrast_with_strength_and_zero_is_identity() {
    let gpu = GpuTest::new();
    let (plain, plain_bytes, _) = post_render(&gpu, vec![]);
    let (zero, zero_bytes, _) = post_render(&gpu, vec![PostEffect::Sharpen { strength: 0.0 }]);
    let (half, _, _) = post_render(&gpu, vec![PostEffect::Sharpen { strength: 0.5 }]);
    let (full, _, _) = post_render(&gpu, vec![PostEffect::Sharpen { strength: 1.0 }]);
    let max_diff = plain_bytes.iter().zip(&zero_bytes).map(|(a, b)| a.abs_diff(*b)).max().unwrap();
    assert!(max_diff <= 1, "strength 0 changed a pixel by {max_diff}");
    let (e0, e1, e2) = (laplacian_energy(&zero), laplacian_energy(&half), laplacian_energy(&full));
    assert!(e0 < e1 && e1 < e2, "local contrast should rise with strength: {e0} {e1} {e2}");
    let _ = plain;
}

#[test]
fn edges_outline_silhouettes_and_creases_but_not_flat_faces() {
    let gpu = GpuTest::new();
    let black = Vec3::ZERO;
    let (img, _, frame) = post_render(&gpu, vec![PostEffect::Edges { threshold: 0.1, color: black }]);
    let is_line = |c: Vec4| c.truncate().max_element() < 0.01;
    // The cube's top front edge (a crease between two faces) and its left silhouette.
    let (tx, ty) = frame.project(Vec3::new(0.0, 1.0, 0.5));
    let (lx, ly) = frame.project(Vec3::new(-0.5, 0.5, 0.5));
    let near = |x: f32, y: f32| {
        (-2..=2).any(|d: i32| {
            is_line(img.at(x as u32, (y as i32 + d) as u32)) || is_line(img.at((x as i32 + d) as u32, y as u32))
        })
    };
    assert!(near(tx, ty), "no line on the crease at ({tx}, {ty})");
    assert!(near(lx, ly), "no line on the silhouette at ({lx}, {ly})");
    // The middle of the front face, open floor and the sky have none.
    let (fx, fy) = frame.project(Vec3::new(0.0, 0.5, 0.5));
    for (x, y) in [(fx as u32, fy as u32), (10, 110), (150, 110), (80, 1)] {
        for dy in 0..3 {
            for dx in 0..3 {
                assert!(!is_line(img.at(x + dx, y + dy)), "a line inside a flat face at ({}, {})", x + dx, y + dy);
            }
        }
    }
}

/// A white unlit quad tilted on a black backdrop (the only edge in view is the quad's), at
/// `size` pixels square, with `post` after an identity tonemap.
fn staircase(gpu: &GpuTest, size: u32, post: Vec<PostEffect>) -> piazza::testing::gpu::Rendered {
    gpu.render(size, size, move |r| {
        let white = object(
            r,
            "plane",
            Mat4::from_rotation_z(0.3) * Mat4::from_rotation_x(90f32.to_radians()) * Mat4::from_scale(Vec3::splat(3.0)),
            &unlit(Vec3::ONE),
        )?;
        let backdrop = Mat4::from_translation(Vec3::new(0.0, 0.0, -1.0))
            * Mat4::from_rotation_x(90f32.to_radians())
            * Mat4::from_scale(Vec3::splat(50.0));
        let black = object(r, "plane", backdrop, &unlit(Vec3::ZERO))?;
        Ok(RenderScene {
            camera: CameraView::look_at(Vec3::new(1.5, 1.5, 4.0), Vec3::new(1.5, 1.5, 0.0), 40.0),
            objects: vec![white, black],
            tonemap: TonemapOperator::None,
            post,
            ..RenderScene::default()
        })
    })
}

#[test]
fn fxaa_smooths_a_diagonal_staircase_and_leaves_flat_regions_alone() {
    let gpu = GpuTest::new();
    let (aliased, smoothed) =
        (staircase(&gpu, 64, vec![]).linear("output"), staircase(&gpu, 64, vec![PostEffect::Fxaa]).linear("output"));
    let intermediate = |img: &LinearImage| img.texels.iter().filter(|c| c.x > 0.05 && c.x < 0.95).count();
    assert_eq!(intermediate(&aliased), 0, "without FXAA the unlit edge is a hard staircase");
    assert!(intermediate(&smoothed) > 20, "FXAA made {} intermediate pixels", intermediate(&smoothed));
    let corner = |img: &LinearImage| img.patch_mean(0, 0, 8, 8);
    assert_eq!(corner(&aliased), corner(&smoothed), "a flat region is unchanged");
}

// FXAA runs in two halves, the second only where the first marked an edge in its depth mask.
// Against a CPU evaluation of FXAA's contrast test on the pass's input (`ldr_a`): every pixel
// the test calls flat leaves the pass byte for byte as it came in, and the pixels it calls edges
// are the ones that change (a margin of 10% around the threshold leaves float rounding out).
#[test]
fn fxaa_changes_exactly_the_pixels_its_contrast_test_calls_edges() {
    let gpu = GpuTest::new();
    let size = 96;
    let mut frame = staircase(&gpu, size, vec![PostEffect::Fxaa]);
    let (input, output) = (frame.linear("ldr_a"), frame.pixels("output"));
    let source = frame.pixels("ldr_a");
    let luma = |x: i32, y: i32| {
        let c = input.at(x.clamp(0, size as i32 - 1) as u32, y.clamp(0, size as i32 - 1) as u32);
        (0.299 * c.x + 0.587 * c.y + 0.114 * c.z).sqrt()
    };
    let (mut flat, mut edges, mut changed_edges) = (0, 0, 0);
    for y in 0..size as i32 {
        for x in 0..size as i32 {
            let l = [luma(x, y), luma(x, y - 1), luma(x, y + 1), luma(x - 1, y), luma(x + 1, y)];
            let (hi, lo) = (l.iter().copied().fold(0.0f32, f32::max), l.iter().copied().fold(1.0f32, f32::min));
            let threshold = (hi * 0.125).max(0.0312);
            let i = 4 * (y as usize * size as usize + x as usize);
            let changed = source.bytes[i..i + 3] != output.bytes[i..i + 3];
            if hi - lo < 0.9 * threshold {
                flat += 1;
                assert!(!changed, "flat pixel ({x}, {y}) changed");
            } else if hi - lo > 1.1 * threshold {
                edges += 1;
                changed_edges += changed as u32;
            }
        }
    }
    println!("{flat} flat pixels unchanged; {changed_edges} of {edges} edge pixels changed");
    assert!(flat > 5000 && edges > 50, "{flat} flat, {edges} edge pixels");
    assert!(changed_edges * 2 > edges, "only {changed_edges} of {edges} edge pixels changed");
}

#[test]
fn height_fog_is_thicker_low_down_than_high_up() {
    // A tall wall 30 m away, lit evenly; only height fog (the base mode's linear range lies far
    // beyond it): the wall's foot is nearer the fog colour than its top, and without height fog
    // both are the wall's own colour.
    let gpu = GpuTest::new();
    let fog_color = Vec3::new(0.9, 0.2, 0.1);
    let render = |height: Option<piazza::scene::HeightFog>| {
        let mut frame = gpu.render(64, 96, move |r| {
            let wall = object(
                r,
                "plane",
                Mat4::from_translation(Vec3::new(0.0, 10.0, -30.0))
                    * Mat4::from_rotation_x(90f32.to_radians())
                    * Mat4::from_scale(Vec3::splat(40.0)),
                &unlit(Vec3::splat(0.5)),
            )?;
            Ok(RenderScene {
                camera: CameraView::look_at(Vec3::new(0.0, 10.0, 0.0), Vec3::new(0.0, 10.0, -30.0), 60.0),
                objects: vec![wall],
                fog: Some(Fog { mode: FogMode::Linear { start: 1000.0, end: 2000.0 }, color: fog_color, height }),
                tonemap: TonemapOperator::None,
                ..RenderScene::default()
            })
        });
        frame.linear("output")
    };
    let to_fog = |img: &LinearImage, y: u32| (img.patch_mean(8, y, 48, 2).truncate() - fog_color).length();
    let foggy = render(Some(piazza::scene::HeightFog { base: 0.0, falloff: 0.25, density: 0.2 }));
    let clear = render(None);
    assert!(to_fog(&foggy, 90) < to_fog(&foggy, 4) - 0.05, "low {} vs high {}", to_fog(&foggy, 90), to_fog(&foggy, 4));
    assert!((to_fog(&clear, 90) - to_fog(&clear, 4)).abs() < 0.01, "no height fog: the wall is even");
}
