//! What a frame draws, as plain data: the scene module (or a test) fills it, the renderer reads
//! it. No handles but mesh ids from [`Renderer::add_mesh`](super::Renderer::add_mesh).

use glam::{Mat4, Vec3};

/// A mesh the renderer has uploaded.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct MeshId(pub usize);

/// The camera: a right-handed view looking down its local -Z, and a vertical field of view.
#[derive(Clone, Copy, Debug)]
pub struct CameraView {
    /// World from camera (the camera object's world matrix; its inverse is the view matrix).
    pub world: Mat4,
    /// Full vertical angle, radians.
    pub fov_y: f32,
    pub near: f32,
    pub far: f32,
}

impl CameraView {
    /// A camera at `eye` looking at `target`, +Y up.
    pub fn look_at(eye: Vec3, target: Vec3, fov_y_degrees: f32) -> CameraView {
        CameraView {
            world: Mat4::look_at_rh(eye, target, Vec3::Y).inverse(),
            fov_y: fov_y_degrees.to_radians(),
            near: 0.1,
            far: 500.0,
        }
    }

    pub fn view(&self) -> Mat4 {
        self.world.inverse()
    }

    /// Reverse-Z perspective for Vulkan's 0..1 depth: depth 1 at `near`, 0 at `far`. The
    /// negative-height viewport makes NDC +Y up, so no Y flip here.
    pub fn projection(&self, aspect: f32) -> Mat4 {
        Mat4::perspective_rh(self.fov_y, aspect, self.far, self.near)
    }

    pub fn view_projection(&self, aspect: f32) -> Mat4 {
        self.projection(aspect) * self.view()
    }

    pub fn position(&self) -> Vec3 {
        self.world.w_axis.truncate()
    }
}

/// One mesh instance with a plain material.
#[derive(Clone, Copy, Debug)]
pub struct DrawObject {
    pub mesh: MeshId,
    pub world: Mat4,
    /// Linear RGB.
    pub albedo: Vec3,
    pub roughness: f32,
    pub metallic: f32,
}

/// A directional light: it shines along `direction` (the light's local -Z in world space).
#[derive(Clone, Copy, Debug)]
pub struct Sun {
    pub direction: Vec3,
    /// Linear RGB.
    pub color: Vec3,
    pub intensity: f32,
}

#[derive(Clone, Debug)]
pub struct RenderScene {
    pub camera: CameraView,
    pub objects: Vec<DrawObject>,
    pub sun: Sun,
    /// Ambient light, linear RGB x intensity.
    pub ambient: Vec3,
    /// What shows where nothing is drawn, linear RGB.
    pub sky_color: Vec3,
    pub exposure: f32,
}
