//! The built-in first scene: a lit sphere and a turning cube on a ground plane under a low sun.
//! It stands in for the scene file wherever one is not given (and for tests of the first frame).

use crate::assets::builtin_mesh;
use crate::render::scene_input::{CameraView, DrawObject, Light, Material, MaterialId, MeshId, RenderScene};
use crate::render::Renderer;
use crate::vk::{VkError, VkResult};
use glam::{Mat4, Quat, Vec3};

/// Degrees per second the cube turns, so `--time` visibly moves it.
const CUBE_SPIN_DEG_PER_S: f32 = 20.0;

/// The demo's meshes and materials, uploaded once.
#[derive(Clone, Copy, Debug)]
pub struct DemoMeshes {
    plane: MeshId,
    sphere: MeshId,
    cube: MeshId,
    ground: MaterialId,
    red: MaterialId,
    gold: MaterialId,
}

pub fn upload_demo_meshes(renderer: &mut Renderer) -> VkResult<DemoMeshes> {
    let mut mesh = |name: &str| {
        let data =
            builtin_mesh(name).ok_or_else(|| VkError::Unknown { kind: "built-in mesh", id: name.to_string() })?;
        renderer.add_mesh(&data)
    };
    let (plane, sphere, cube) = (mesh("plane")?, mesh("sphere")?, mesh("cube")?);
    Ok(DemoMeshes {
        plane,
        sphere,
        cube,
        ground: renderer.add_material("ground", &Material::plain(Vec3::new(0.55, 0.5, 0.45), 0.9, 0.0))?,
        red: renderer.add_material("red", &Material::plain(Vec3::new(0.8, 0.12, 0.1), 0.35, 0.0))?,
        gold: renderer.add_material("gold", &Material::plain(Vec3::new(1.0, 0.78, 0.34), 0.3, 1.0))?,
    })
}

/// Uploads the built-in meshes the demo uses and returns the scene at `time` seconds.
pub fn demo_scene(renderer: &mut Renderer, time: f32) -> VkResult<RenderScene> {
    Ok(demo_scene_at(&upload_demo_meshes(renderer)?, time))
}

/// The demo at `time` seconds: only the cube moves.
pub fn demo_scene_at(m: &DemoMeshes, time: f32) -> RenderScene {
    let spin = Quat::from_rotation_y((CUBE_SPIN_DEG_PER_S * time).to_radians() + 0.6);
    RenderScene {
        camera: CameraView::look_at(Vec3::new(0.0, 2.2, 6.0), Vec3::new(0.0, 0.6, 0.0), 45.0),
        objects: vec![
            DrawObject {
                mesh: m.plane,
                world: Mat4::from_scale(Vec3::new(12.0, 1.0, 12.0)),
                material: m.ground,
                index_range: None,
                cast_shadows: true,
            },
            DrawObject {
                mesh: m.sphere,
                world: Mat4::from_scale_rotation_translation(
                    Vec3::splat(1.6),
                    Quat::IDENTITY,
                    Vec3::new(-0.9, 0.8, 0.0),
                ),
                material: m.red,
                index_range: None,
                cast_shadows: true,
            },
            DrawObject {
                mesh: m.cube,
                world: Mat4::from_scale_rotation_translation(Vec3::splat(1.2), spin, Vec3::new(1.3, 0.6, -0.4)),
                material: m.gold,
                index_range: None,
                cast_shadows: true,
            },
        ],
        // A low sun from the right and behind the camera, and a warm point light between them.
        lights: vec![
            Light::directional(Vec3::new(-0.6, -0.55, -0.55), Vec3::new(1.0, 0.92, 0.8), 3.0),
            Light::point(Vec3::new(0.2, 0.5, 1.2), 3.0, Vec3::new(1.0, 0.6, 0.3), 2.0),
        ],
        ambient: Vec3::new(0.08, 0.09, 0.12),
        sky_color: Vec3::new(0.25, 0.35, 0.55),
        ..RenderScene::default()
    }
}
