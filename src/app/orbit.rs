//! The orbit camera: turns around a pivot at a distance; drags orbit and pan, the wheel zooms,
//! and framing puts a bounding sphere in view. Pure maths on glam types.

use super::fly::{forward_of, look_rotation, yaw_pitch, LOOK_RADIANS_PER_PIXEL, PITCH_LIMIT};
use glam::{Mat4, Vec2, Vec3};

/// Distance multiplier per wheel step towards the pivot.
pub const ZOOM_STEP: f32 = 0.85;
/// The nearest the camera comes to the pivot: well inside a micrometre-sized model's sphere.
const MIN_DISTANCE: f32 = 1e-7;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orbit {
    pub pivot: Vec3,
    pub distance: f32,
    pub yaw: f32,
    pub pitch: f32,
}

impl Orbit {
    /// The orbit camera where `world` puts it, turning around the point `distance` ahead.
    pub fn from_world(world: &Mat4, distance: f32) -> Orbit {
        let forward = forward_of(world).normalize_or(Vec3::NEG_Z);
        let (yaw, pitch) = yaw_pitch(forward);
        let distance = distance.max(MIN_DISTANCE);
        Orbit { pivot: world.w_axis.truncate() + forward * distance, distance, yaw, pitch }
    }

    pub fn forward(&self) -> Vec3 {
        look_rotation(self.yaw, self.pitch) * Vec3::NEG_Z
    }

    pub fn eye(&self) -> Vec3 {
        self.pivot - self.forward() * self.distance
    }

    /// World from camera.
    pub fn world(&self) -> Mat4 {
        Mat4::from_rotation_translation(look_rotation(self.yaw, self.pitch), self.eye())
    }

    /// Turns around the pivot: dragging right swings the camera left around it, so the scene
    /// appears to turn with the mouse.
    pub fn rotate(&mut self, pixels: Vec2) {
        self.yaw -= pixels.x * LOOK_RADIANS_PER_PIXEL;
        self.pitch = (self.pitch - pixels.y * LOOK_RADIANS_PER_PIXEL).clamp(-PITCH_LIMIT, PITCH_LIMIT);
    }

    /// Moves camera and pivot in the view plane so that the point under the cursor at the
    /// pivot's depth follows the cursor (`viewport_height` pixels span the vertical `fov_y`).
    pub fn pan(&mut self, pixels: Vec2, viewport_height: f32, fov_y: f32) {
        let world_per_pixel = 2.0 * self.distance * (fov_y * 0.5).tan() / viewport_height.max(1.0);
        let rotation = look_rotation(self.yaw, self.pitch);
        let right = rotation * Vec3::X;
        let up = rotation * Vec3::Y;
        self.pivot += (-right * pixels.x + up * pixels.y) * world_per_pixel;
    }

    /// Each wheel step away from the user moves [`ZOOM_STEP`] of the way closer.
    pub fn zoom(&mut self, wheel: f32) {
        self.distance = (self.distance * ZOOM_STEP.powf(wheel)).max(MIN_DISTANCE);
    }

    /// Keeps the heading and moves back until a sphere at `center` of `radius` fits the
    /// vertical field of view.
    pub fn frame(&mut self, center: Vec3, radius: f32, fov_y: f32) {
        self.pivot = center;
        self.distance = framing_distance(radius, fov_y);
    }
}

/// How far from its centre a camera with vertical field of view `fov_y` sees a whole sphere.
pub fn framing_distance(radius: f32, fov_y: f32) -> f32 {
    (radius / (fov_y.clamp(0.01, 3.1) * 0.5).sin()).max(MIN_DISTANCE)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn look_at(eye: Vec3, target: Vec3) -> Mat4 {
        Mat4::look_at_rh(eye, target, Vec3::Y).inverse()
    }

    #[test]
    fn starting_from_a_scene_camera_keeps_its_view() {
        let world = look_at(Vec3::new(0.0, 3.0, 14.0), Vec3::new(0.0, 1.5, 0.0));
        let orbit = Orbit::from_world(&world, 10.0);
        assert!(orbit.world().abs_diff_eq(world, 1e-4));
        assert!((orbit.eye() - orbit.pivot).length() - 10.0 < 1e-4);
    }

    #[test]
    fn orbiting_keeps_the_pivot_centred_at_the_same_distance() {
        let mut orbit = Orbit::from_world(&look_at(Vec3::new(0.0, 2.0, 8.0), Vec3::ZERO), 8.0_f32.hypot(2.0));
        let pivot = orbit.pivot;
        orbit.rotate(Vec2::new(250.0, -80.0));
        assert!(orbit.pivot.abs_diff_eq(pivot, 1e-5));
        assert!(((orbit.eye() - pivot).length() - orbit.distance).abs() < 1e-4);
        let to_pivot = (pivot - orbit.eye()).normalize();
        assert!(to_pivot.abs_diff_eq(forward_of(&orbit.world()), 1e-4), "the pivot stays in the centre");
        assert!(orbit.eye().x < -1.0, "dragging right swings the camera to the left: {}", orbit.eye());
    }

    #[test]
    fn panning_moves_the_pivot_with_the_cursor_and_keeps_the_heading() {
        let mut orbit = Orbit::from_world(&Mat4::IDENTITY, 10.0);
        let fov = 60f32.to_radians();
        let (yaw, pitch) = (orbit.yaw, orbit.pitch);
        // Dragging right by half the viewport height moves the scene right: the camera goes left
        // by half the visible height at the pivot's depth.
        orbit.pan(Vec2::new(50.0, 0.0), 100.0, fov);
        let half_height = 10.0 * (fov * 0.5).tan();
        assert!(orbit.pivot.abs_diff_eq(Vec3::new(-half_height, 0.0, -10.0), 1e-4), "{}", orbit.pivot);
        assert_eq!((orbit.yaw, orbit.pitch), (yaw, pitch));
    }

    #[test]
    fn zooming_in_then_out_returns_and_never_passes_the_pivot() {
        let mut orbit = Orbit::from_world(&Mat4::IDENTITY, 10.0);
        orbit.zoom(3.0);
        assert!(orbit.distance < 10.0);
        orbit.zoom(-3.0);
        assert!((orbit.distance - 10.0).abs() < 1e-4);
        orbit.zoom(10_000.0);
        assert!(orbit.distance > 0.0);
    }

    #[test]
    fn framing_fits_the_bounding_sphere_in_the_field_of_view() {
        let mut orbit = Orbit::from_world(&Mat4::IDENTITY, 1.0);
        let fov = 60f32.to_radians();
        orbit.frame(Vec3::new(5.0, 0.0, 0.0), 3.0, fov);
        assert_eq!(orbit.pivot, Vec3::new(5.0, 0.0, 0.0));
        // The sphere's tangent from the eye makes exactly half the field of view with the axis.
        let half_angle = (3.0 / orbit.distance).asin();
        assert!((half_angle - fov * 0.5).abs() < 1e-5);
    }
}
