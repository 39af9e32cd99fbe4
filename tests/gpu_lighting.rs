//! The deferred frame, measured on pixels: PBR response, normal maps, light falloff, many lights.

use glam::{Mat4, Vec3, Vec4};
use piazza::assets::builtin_mesh;
use piazza::render::materials::TextureUpload;
use piazza::render::{CameraView, DrawObject, Light, LightKind, Material, RenderScene, Renderer};
use piazza::testing::pixels::luminance;
use piazza::testing::{GpuTest, LinearImage};
use piazza::vk::VkResult;

const W: u32 = 128;
const H: u32 = 128;

fn object(renderer: &mut Renderer, mesh: &str, world: Mat4, material: &Material) -> VkResult<DrawObject> {
    let mesh = renderer.add_mesh(&builtin_mesh(mesh).unwrap())?;
    let material = renderer.add_material("test", material)?;
    Ok(DrawObject { mesh, world, material, index_range: None, cast_shadows: true })
}

fn scene(camera: CameraView, objects: Vec<DrawObject>, lights: Vec<Light>) -> RenderScene {
    RenderScene { camera, objects, lights, ..RenderScene::default() }
}

/// A unit-radius sphere at the origin seen from +Z, lit from the camera's side so the specular
/// highlight sits at the centre of the image.
fn sphere_hdr(gpu: &GpuTest, material: Material) -> LinearImage {
    let mut frame = gpu.render(W, H, |r| {
        let sphere = object(r, "sphere", Mat4::from_scale(Vec3::splat(2.0)), &material)?;
        let camera = CameraView::look_at(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, 45.0);
        Ok(scene(camera, vec![sphere], vec![Light::directional(Vec3::new(0.0, 0.0, -1.0), Vec3::ONE, 2.0)]))
    });
    frame.linear("hdr")
}

/// Peak luminance at the centre, and how many pixels are above half of it.
fn highlight(img: &LinearImage) -> (f32, usize) {
    let peak = luminance(img.patch_mean_around(W / 2, H / 2, 2));
    let width = img.texels.iter().filter(|&&c| luminance(c) > 0.5 * peak).count();
    (peak, width)
}

#[test]
fn specular_highlight_widens_and_dims_as_roughness_rises() {
    let gpu = GpuTest::new();
    let results: Vec<(f32, usize)> = [0.25, 0.5, 0.8]
        .iter()
        .map(|&r| highlight(&sphere_hdr(&gpu, Material::plain(Vec3::splat(0.02), r, 0.0))))
        .collect();
    for pair in results.windows(2) {
        assert!(pair[1].0 < pair[0].0, "peak should fall with roughness: {results:?}");
        assert!(pair[1].1 > pair[0].1, "highlight should widen with roughness: {results:?}");
    }
}

#[test]
fn metals_tint_their_highlight_and_dielectrics_do_not() {
    let gpu = GpuTest::new();
    let orange = Vec3::new(1.0, 0.5, 0.1);
    let ratio = |c: Vec4| c.x / c.z.max(1e-6);
    let metal = sphere_hdr(&gpu, Material::plain(orange, 0.3, 1.0)).patch_mean_around(W / 2, H / 2, 2);
    let dielectric = sphere_hdr(&gpu, Material::plain(orange, 0.3, 0.0)).patch_mean_around(W / 2, H / 2, 2);
    assert!(ratio(metal) > 5.0, "a metal's highlight takes its albedo (r/b = 10): {metal}");
    assert!(ratio(dielectric) < 2.0, "a dielectric's highlight stays white: {dielectric}");
}

/// A 4x4 tangent-space normal map whose every texel leans toward +X (tangent direction).
fn tilted_normal_map(renderer: &mut Renderer) -> VkResult<piazza::render::TextureId> {
    let n = Vec3::new(0.6, 0.0, 0.8);
    let texel = [((n.x * 0.5 + 0.5) * 255.0) as u8, 128, ((n.z * 0.5 + 0.5) * 255.0) as u8, 255];
    let pixels: Vec<u8> = texel.iter().copied().cycle().take(4 * 4 * 4).collect();
    renderer.add_texture(&TextureUpload {
        name: "tilted normals",
        width: 4,
        height: 4,
        srgb: false,
        levels: vec![&pixels],
    })
}

#[test]
fn normal_map_tilted_toward_x_is_brighter_lit_from_x() {
    let gpu = GpuTest::new();
    let lit_from = |dir: f32| {
        let mut frame = gpu.render(W, H, |r| {
            let mut m = Material::plain(Vec3::splat(0.8), 0.9, 0.0);
            m.maps.normal = Some(tilted_normal_map(r)?);
            let plane = object(r, "plane", Mat4::from_scale(Vec3::splat(4.0)), &m)?;
            let camera = CameraView::look_at(Vec3::new(0.0, 3.0, 0.01), Vec3::ZERO, 60.0);
            // Grazing light from +X (or -X): shines along -X (or +X) and down.
            let light = Light::directional(Vec3::new(-dir, -0.5, 0.0), Vec3::ONE, 2.0);
            Ok(scene(camera, vec![plane], vec![light]))
        });
        luminance(frame.linear("hdr").patch_mean_around(W / 2, H / 2, 16))
    };
    let (from_x, from_minus_x) = (lit_from(1.0), lit_from(-1.0));
    assert!(from_x > 1.5 * from_minus_x, "lit from +X {from_x}, from -X {from_minus_x}");
}

/// A floor seen from above, lit by `lights`; returns the HDR image.
fn floor(gpu: &GpuTest, lights: Vec<Light>) -> LinearImage {
    let mut frame = gpu.render(W, H, move |r| {
        let plane =
            object(r, "plane", Mat4::from_scale(Vec3::splat(20.0)), &Material::plain(Vec3::splat(0.8), 0.8, 0.0))?;
        let camera = CameraView::look_at(Vec3::new(0.0, 12.0, 0.01), Vec3::ZERO, 60.0);
        Ok(scene(camera, vec![plane], lights))
    });
    frame.linear("hdr")
}

/// Where a floor point (x, 0, z) lands in the 60-degree top-down view above.
fn floor_pixel(x: f32, z: f32) -> (u32, u32) {
    let half = 12.0 * (30f32).to_radians().tan();
    ((((x / half) * 0.5 + 0.5) * W as f32) as u32, (((z / half) * 0.5 + 0.5) * H as f32) as u32)
}

#[test]
fn a_spot_light_adds_nothing_outside_its_outer_cone() {
    let gpu = GpuTest::new();
    let fill = Light::directional(Vec3::new(0.3, -1.0, 0.2), Vec3::ONE, 0.5);
    let cone = LightKind::Spot { range: 30.0, inner_angle: 15f32.to_radians(), outer_angle: 25f32.to_radians() };
    let mut spot = Light::new(cone, Vec3::new(0.0, 4.0, 0.0), Vec3::NEG_Y, Vec3::ONE, 40.0);
    (spot.shadow_bias, spot.shadow_normal_bias) = (0.02, 1.8);
    let without = floor(&gpu, vec![fill]);
    let with = floor(&gpu, vec![fill, spot]);
    let outer_radius = 4.0 * 25f32.to_radians().tan();
    let (cx, cy) = floor_pixel(0.0, 0.0);
    assert!(luminance(with.at(cx, cy)) > luminance(without.at(cx, cy)) + 0.5, "the spot lights its centre");
    let mut checked = 0;
    for y in 0..H {
        for x in 0..W {
            let half = 12.0 * (30f32).to_radians().tan();
            let (fx, fz) = ((x as f32 + 0.5) / W as f32 * 2.0 - 1.0, (y as f32 + 0.5) / H as f32 * 2.0 - 1.0);
            let r = (fx * fx + fz * fz).sqrt() * half;
            if r > outer_radius * 1.1 {
                assert_eq!(with.at(x, y), without.at(x, y), "pixel ({x}, {y}) at r = {r} is outside the cone");
                checked += 1;
            }
        }
    }
    assert!(checked > 1000);
}

#[test]
fn a_point_light_reaches_zero_at_its_range() {
    let gpu = GpuTest::new();
    let range = 5.0;
    let light = Light::point(Vec3::new(0.0, 1.0, 0.0), range, Vec3::ONE, 10.0);
    let img = floor(&gpu, vec![light]);
    let lum = |x: f32| {
        let (px, py) = floor_pixel(x, 0.0);
        luminance(img.at(px, py))
    };
    // Distance from the light to the floor point (x, 0, 0) is sqrt(x^2 + 1).
    assert!(lum(0.0) > 0.5, "under the light: {}", lum(0.0));
    assert!(lum(3.0) > 0.0, "inside the range: {}", lum(3.0));
    assert!(lum(4.0) < lum(3.0));
    assert_eq!(lum(5.5), 0.0, "beyond the range the light adds exactly nothing");
}

#[test]
fn two_hundred_fifty_six_lights_render_and_each_adds_light() {
    let gpu = GpuTest::new();
    let lights = |n: usize| -> Vec<Light> {
        (0..n)
            .map(|i| {
                let a = i as f32 * 2.399_963; // golden angle: an even spread
                let r = 0.5 + 8.0 * ((i as f32 + 0.5) / 256.0).sqrt();
                Light::point(Vec3::new(r * a.cos(), 1.0, r * a.sin()), 4.0, Vec3::ONE, 0.3)
            })
            .collect()
    };
    let mean = |img: &LinearImage| img.texels.iter().map(|&c| luminance(c)).sum::<f32>() / img.texels.len() as f32;
    let brightness: Vec<f32> = [16, 64, 256].iter().map(|&n| mean(&floor(&gpu, lights(n)))).collect();
    assert!(brightness[0] > 0.0);
    assert!(brightness[0] < brightness[1] && brightness[1] < brightness[2], "{brightness:?}");
}

#[test]
fn unlit_materials_show_their_albedo_whatever_the_lights() {
    let gpu = GpuTest::new();
    let albedo = Vec3::new(0.2, 0.6, 0.3);
    let mut m = Material::plain(albedo, 0.5, 0.0);
    m.shader = piazza::render::scene_input::Shader::Unlit;
    let img = sphere_hdr(&gpu, m);
    let centre = img.at(W / 2, H / 2).truncate();
    let edge = img.at(W / 2 + 20, H / 2 + 20).truncate();
    assert!((centre - albedo).abs().max_element() < 2e-3, "centre {centre} under a bright light");
    assert!((edge - albedo).abs().max_element() < 2e-3, "edge {edge}: no shading at grazing angles");
}

/// A floor under 200 small point and spot lights scattered over it, some behind the camera.
fn scattered_lights(r: &mut Renderer) -> VkResult<RenderScene> {
    let floor = object(r, "plane", Mat4::from_scale(Vec3::splat(60.0)), &Material::plain(Vec3::splat(0.7), 0.6, 0.0))?;
    let cube =
        object(r, "cube", Mat4::from_translation(Vec3::new(0.0, 0.5, -4.0)), &Material::plain(Vec3::ONE, 0.3, 0.0))?;
    let mut lights = Vec::new();
    for i in 0..200u32 {
        // A deterministic scatter over x in [-20, 20], z in [-30, 10].
        let (a, b) = ((i * 37 % 200) as f32 / 200.0, (i * 91 % 200) as f32 / 200.0);
        let position = Vec3::new(a * 40.0 - 20.0, 0.6, b * 40.0 - 30.0);
        let color = Vec3::new(0.5 + a * 0.5, 0.6, 1.0 - a * 0.5);
        let mut light = Light::point(position, 2.5, color, 4.0);
        if i % 5 == 0 {
            light.kind = LightKind::Spot { range: 3.0, inner_angle: 0.35, outer_angle: 0.6 };
            light.direction = Vec3::new(0.0, -1.0, 0.2).normalize();
        }
        lights.push(light);
    }
    let camera = CameraView::look_at(Vec3::new(0.0, 3.0, 6.0), Vec3::new(0.0, 0.0, -6.0), 60.0);
    Ok(RenderScene { ambient: Vec3::splat(0.02), ..scene(camera, vec![floor, cube], lights) })
}

#[test]
fn light_tiles_draw_the_same_image_as_looping_over_every_light_for_far_less_work() {
    let gpu = GpuTest::new();
    let mut frame = gpu.render(320, 192, scattered_lights);
    let tiled = frame.pixels("hdr");
    let tiles = frame.renderer.light_tiles();
    let (entries, tiles) = (tiles.total_entries(), tiles.tiles_x * tiles.tiles_y);
    frame.renderer.set_light_culling(false);
    frame.renderer.render_and_wait(&frame.scene).unwrap();
    let every = frame.pixels("hdr");
    let all_entries = frame.renderer.light_tiles().total_entries();
    assert_eq!(all_entries, 200 * tiles as usize, "without culling every tile lists every light");
    println!("light tiles: {entries} entries over {tiles} tiles, {all_entries} without culling");
    assert!(entries * 4 < all_entries, "binning should leave most lights out of most tiles: {entries}");
    assert!(tiled.bytes == every.bytes, "skipped lights must add exactly nothing: the HDR images differ");
    let lit = LinearImage::from(&tiled).texels.iter().filter(|&&c| luminance(c) > 0.1).count();
    assert!(lit > 500, "the scattered lights light the floor ({lit} bright pixels)");
}
