//! Every mesh lives in one pooled vertex and index buffer: a scene's meshes go up in one submit,
//! and growing the pool later keeps the meshes already in it.

use glam::{Mat4, Vec3};
use piazza::assets::builtin_mesh;
use piazza::render::{CameraView, DrawObject, Light, Material, RenderScene, Renderer};
use piazza::testing::GpuTest;
use piazza::vk::VkResult;

fn scene_of(objects: Vec<DrawObject>) -> RenderScene {
    RenderScene {
        camera: CameraView::look_at(Vec3::new(0.0, 1.0, 6.0), Vec3::ZERO, 50.0),
        objects,
        lights: vec![Light::directional(Vec3::new(-0.4, -1.0, -0.3), Vec3::ONE, 3.0)],
        ambient: Vec3::splat(0.1),
        sky_color: Vec3::new(0.3, 0.4, 0.6),
        ..RenderScene::default()
    }
}

/// A cube, a sphere and a torus side by side.
fn three(r: &mut Renderer) -> VkResult<RenderScene> {
    let material = r.add_material("grey", &Material::plain(Vec3::splat(0.6), 0.5, 0.0))?;
    let mut objects = Vec::new();
    for (i, name) in ["cube", "sphere", "torus"].into_iter().enumerate() {
        let mesh = r.add_mesh(&builtin_mesh(name).unwrap())?;
        let world = Mat4::from_translation(Vec3::new(i as f32 * 2.0 - 2.0, 0.0, 0.0));
        objects.push(DrawObject { mesh, world, material, index_range: None, cast_shadows: true });
    }
    Ok(scene_of(objects))
}

#[test]
fn a_scenes_meshes_upload_in_one_submit_and_survive_the_pool_growing() {
    let gpu = GpuTest::new();
    let mut before = gpu.render(96, 54, three);
    assert_eq!(before.renderer.mesh_pool().upload_submits, 1, "three meshes, one upload submit");
    assert_eq!(before.report.gbuffer.vertex_buffer_binds, 1);
    let image = before.pixels("output");

    // Far more vertices than the pool holds yet: it grows, copying the first three on the GPU.
    let mut rendered = before;
    let r = &mut rendered.renderer;
    let big = builtin_mesh("sphere").unwrap();
    let capacity = r.mesh_pool().vertex_capacity();
    let copies = capacity / big.vertices.len() as u64 + 2;
    for _ in 0..copies {
        r.add_mesh(&big).unwrap();
    }
    r.render_and_wait(&rendered.scene).unwrap();
    assert_eq!(rendered.renderer.mesh_pool().upload_submits, 2, "{copies} meshes more, one submit more");
    assert!(rendered.renderer.mesh_pool().vertex_capacity() > capacity, "the pool did not grow");
    let after = rendered.pixels("output");
    assert_eq!(image.bytes, after.bytes, "the first meshes changed when the pool grew");
    assert!(image.bytes.chunks_exact(4).any(|p| p[0] != image.bytes[0]), "nothing was drawn");
    gpu.assert_no_validation_errors();
}
