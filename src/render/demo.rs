//! The built-in first scene: a lit sphere and a turning cube on a ground plane under a low sun.
//! It stands in for the scene file wherever one is not given (and for tests of the first frame).

use super::scene_input::{CameraView, DrawObject, MeshId, RenderScene, Sun};
use super::Renderer;
use crate::assets::builtin_mesh;
use crate::vk::{VkError, VkResult};
use glam::{Mat4, Quat, Vec3};

/// Degrees per second the cube turns, so `--time` visibly moves it.
const CUBE_SPIN_DEG_PER_S: f32 = 20.0;

/// The demo's meshes, uploaded once.
#[derive(Clone, Copy, Debug)]
pub struct DemoMeshes {
    plane: MeshId,
    sphere: MeshId,
    cube: MeshId,
}

pub fn upload_demo_meshes(renderer: &mut Renderer) -> VkResult<DemoMeshes> {
    let mut mesh = |name: &str| {
        let data = builtin_mesh(name).ok_or_else(|| VkError::Other(format!("no built-in mesh {name}")))?;
        renderer.add_mesh(&data)
    };
    Ok(DemoMeshes { plane: mesh("plane")?, sphere: mesh("sphere")?, cube: mesh("cube")? })
}

/// Uploads the built-in meshes the demo uses and returns the scene at `time` seconds.
pub fn demo_scene(renderer: &mut Renderer, time: f32) -> VkResult<RenderScene> {
    Ok(demo_scene_at(&upload_demo_meshes(renderer)?, time))
}

/// The demo at `time` seconds: only the cube moves.
pub fn demo_scene_at(meshes: &DemoMeshes, time: f32) -> RenderScene {
    let DemoMeshes { plane, sphere, cube } = *meshes;
    let spin = Quat::from_rotation_y((CUBE_SPIN_DEG_PER_S * time).to_radians() + 0.6);
    RenderScene {
        camera: CameraView::look_at(Vec3::new(0.0, 2.2, 6.0), Vec3::new(0.0, 0.6, 0.0), 45.0),
        objects: vec![
            DrawObject {
                mesh: plane,
                world: Mat4::from_scale(Vec3::new(12.0, 1.0, 12.0)),
                albedo: Vec3::new(0.55, 0.5, 0.45),
                roughness: 0.9,
                metallic: 0.0,
            },
            DrawObject {
                mesh: sphere,
                world: Mat4::from_scale_rotation_translation(
                    Vec3::splat(1.6),
                    Quat::IDENTITY,
                    Vec3::new(-0.9, 0.8, 0.0),
                ),
                albedo: Vec3::new(0.8, 0.12, 0.1),
                roughness: 0.35,
                metallic: 0.0,
            },
            DrawObject {
                mesh: cube,
                world: Mat4::from_scale_rotation_translation(Vec3::splat(1.2), spin, Vec3::new(1.3, 0.6, -0.4)),
                albedo: Vec3::new(0.85, 0.65, 0.25),
                roughness: 0.5,
                metallic: 0.0,
            },
        ],
        // A low sun from the right and behind the camera: lit faces right, shading to the left.
        sun: Sun {
            direction: Vec3::new(-0.6, -0.55, -0.55).normalize(),
            color: Vec3::new(1.0, 0.92, 0.8),
            intensity: 3.0,
        },
        ambient: Vec3::new(0.08, 0.09, 0.12),
        sky_color: Vec3::new(0.25, 0.35, 0.55),
        exposure: 1.0,
    }
}
