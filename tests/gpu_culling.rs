//! Frustum culling is invisible: the same image with and without it, with far fewer draws.

use glam::{Mat4, Quat, Vec3};
use piazza::assets::builtin_mesh;
use piazza::render::{CameraView, DrawObject, Light, Material, RenderScene, Renderer};
use piazza::testing::GpuTest;
use piazza::vk::VkResult;

/// 400 objects on a grid all around the camera (most behind or beside it), a few straddling
/// the near plane and one huge box enclosing the camera.
fn crowd(renderer: &mut Renderer) -> VkResult<RenderScene> {
    let cube = renderer.add_mesh(&builtin_mesh("cube").unwrap())?;
    let sphere = renderer.add_mesh(&builtin_mesh("sphere").unwrap())?;
    let warm = renderer.add_material("warm", &Material::plain(Vec3::new(0.8, 0.4, 0.2), 0.5, 0.0))?;
    let cool = renderer.add_material("cool", &Material::plain(Vec3::new(0.2, 0.4, 0.8), 0.5, 0.0))?;
    let mut objects = Vec::new();
    for i in 0..20 {
        for j in 0..20 {
            let p = Vec3::new(i as f32 * 3.0 - 28.5, ((i * 7 + j * 3) % 5) as f32 - 2.0, j as f32 * 3.0 - 28.5);
            let (mesh, material) = if (i + j) % 2 == 0 { (cube, warm) } else { (sphere, cool) };
            let world =
                Mat4::from_scale_rotation_translation(Vec3::splat(1.5), Quat::from_rotation_y((i * j) as f32), p);
            objects.push(DrawObject { mesh, world, material, index_range: None, cast_shadows: true });
        }
    }
    // Straddling the near plane (0.1) right in front of the camera.
    objects.push(DrawObject {
        mesh: cube,
        world: Mat4::from_translation(Vec3::new(0.6, 0.0, -0.1)),
        material: warm,
        index_range: None,
        cast_shadows: true,
    });
    // A huge box with the camera inside it: seen from within (its back faces are culled), it must
    // still pass the frustum test.
    objects.push(DrawObject {
        mesh: cube,
        world: Mat4::from_scale(Vec3::splat(500.0)),
        material: cool,
        index_range: None,
        cast_shadows: true,
    });
    Ok(RenderScene {
        camera: CameraView::look_at(Vec3::new(0.2, 0.5, 0.3), Vec3::new(0.0, 0.0, -10.0), 50.0),
        objects,
        lights: vec![Light::directional(Vec3::new(-0.4, -1.0, -0.3), Vec3::ONE, 3.0)],
        ambient: Vec3::splat(0.1),
        sky_color: Vec3::new(0.3, 0.4, 0.6),
        ..RenderScene::default()
    })
}

#[test]
fn culling_draws_far_less_and_changes_no_pixel() {
    let gpu = GpuTest::new();
    let mut culled = gpu.render(160, 90, crowd);
    let mut all = gpu.render(160, 90, |r| {
        r.set_culling(false);
        crowd(r)
    });
    let (c, a) = (culled.report.gbuffer, all.report.gbuffer);
    assert_eq!(a.draws, 402, "without culling every object is drawn");
    assert_eq!(c.draws + c.culled, 402);
    assert!(c.draws * 4 < a.draws, "culling kept {} of {} draws", c.draws, a.draws);
    assert_eq!(culled.pixels("output").bytes, all.pixels("output").bytes, "culling changed the image");
}
