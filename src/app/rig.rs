//! The viewer's camera: the fly and orbit controllers, which one is active, switching between
//! them without a jump, and framing the scene. Input arrives as plain data ([`FrameInput`]) so
//! this stays testable without a window.

use super::fly::{Fly, FlyInput};
use super::keymap::Action;
use super::orbit::{framing_distance, Orbit};
use crate::render::scene_input::CameraView;
use crate::scene::camera::Projection;
use glam::{Mat4, Vec2, Vec3};

/// Which controller drives the camera.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ControllerKind {
    Fly,
    Orbit,
}

impl ControllerKind {
    pub fn name(self) -> &'static str {
        match self {
            ControllerKind::Fly => "fly",
            ControllerKind::Orbit => "orbit",
        }
    }
}

/// A bounding sphere of the scene: what F frames and what sets the default speeds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneSphere {
    pub center: Vec3,
    pub radius: f32,
}

/// One frame of input, gathered from the window (or an input script).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrameInput {
    /// Seconds since the previous frame.
    pub dt: f32,
    /// Held movement keys: x right, y up, z forward.
    pub axes: Vec3,
    pub fast: bool,
    /// Mouse motion this frame and the drag action it performs, if a button is held.
    pub drag: Option<(Action, Vec2)>,
    pub wheel: f32,
    pub viewport_height: f32,
}

pub struct CameraRig {
    pub kind: ControllerKind,
    fly: Fly,
    orbit: Orbit,
    projection: Projection,
    sphere: SceneSphere,
}

/// A fly speed that crosses the scene in a few seconds, whatever its scale.
fn default_speed(sphere: SceneSphere) -> f32 {
    sphere.radius * 0.3
}

impl CameraRig {
    /// Starts at `world` (a scene camera), turning around the point in front of it nearest the
    /// scene's centre when orbiting.
    pub fn new(kind: ControllerKind, world: &Mat4, projection: Projection, sphere: SceneSphere) -> CameraRig {
        let mut rig = CameraRig {
            kind,
            fly: Fly::from_world(world, default_speed(sphere)),
            orbit: Orbit::from_world(world, 1.0),
            projection,
            sphere,
        };
        rig.reset_to(world, projection);
        rig
    }

    /// Jumps to a scene camera (C), keeping the controller kind and the fly speed.
    pub fn reset_to(&mut self, world: &Mat4, projection: Projection) {
        self.projection = projection;
        self.fly = Fly::from_world(world, self.fly.speed);
        self.orbit = Orbit::from_world(world, self.pivot_distance(world));
    }

    /// How far ahead of `world` the orbit pivot goes: the depth of the scene's centre along the
    /// view, or the scene's radius when the centre is behind the camera.
    fn pivot_distance(&self, world: &Mat4) -> f32 {
        let eye = world.w_axis.truncate();
        let forward = super::fly::forward_of(world).normalize_or(Vec3::NEG_Z);
        let depth = (self.sphere.center - eye).dot(forward);
        if depth > self.sphere.radius * 1e-3 {
            depth
        } else {
            self.sphere.radius
        }
    }

    /// Fly to orbit and back, from where the camera is now (no jump).
    pub fn switch(&mut self) {
        let world = self.world();
        self.kind = match self.kind {
            ControllerKind::Fly => {
                self.orbit = Orbit::from_world(&world, self.pivot_distance(&world));
                ControllerKind::Orbit
            }
            ControllerKind::Orbit => {
                self.fly = Fly::from_world(&world, self.fly.speed);
                ControllerKind::Fly
            }
        };
    }

    /// Puts the whole scene in view, keeping the heading (F). Both controllers end up at the
    /// same view, so a later switch does not jump.
    pub fn frame_scene(&mut self) {
        let (yaw, pitch) = match self.kind {
            ControllerKind::Fly => (self.fly.yaw, self.fly.pitch),
            ControllerKind::Orbit => (self.orbit.yaw, self.orbit.pitch),
        };
        let distance = framing_distance(self.sphere.radius, self.fov_y());
        self.orbit = Orbit { pivot: self.sphere.center, distance, yaw, pitch };
        self.fly = Fly { position: self.orbit.eye(), yaw, pitch, speed: self.fly.speed };
    }

    /// A new scene's bounds after a reload (the camera stays where it is).
    pub fn set_sphere(&mut self, sphere: SceneSphere) {
        self.sphere = sphere;
    }

    fn fov_y(&self) -> f32 {
        match self.projection {
            Projection::Perspective { fov_y, .. } => fov_y,
            // An orthographic view has no angle; 60 degrees gives a sensible framing distance.
            Projection::Orthographic { .. } => 60f32.to_radians(),
        }
    }

    /// Applies one frame of input to the active controller.
    pub fn update(&mut self, input: &FrameInput) {
        let fov_y = self.fov_y();
        match self.kind {
            ControllerKind::Fly => {
                let mut fly_input =
                    FlyInput { axes: input.axes, fast: input.fast, look: Vec2::ZERO, wheel: input.wheel };
                match input.drag {
                    Some((Action::Look, d)) => fly_input.look = d,
                    Some((Action::Pan, d)) => {
                        // Panning a fly camera slides it in the view plane like the orbit pan,
                        // at the depth of the scene's centre.
                        let mut orbit = Orbit::from_world(&self.fly.world(), self.pivot_distance(&self.fly.world()));
                        orbit.pan(d, input.viewport_height, fov_y);
                        self.fly.position = orbit.eye();
                    }
                    _ => {}
                }
                self.fly.update(&fly_input, input.dt);
            }
            ControllerKind::Orbit => {
                match input.drag {
                    Some((Action::Orbit, d)) => self.orbit.rotate(d),
                    Some((Action::Pan, d)) => self.orbit.pan(d, input.viewport_height, fov_y),
                    _ => {}
                }
                if input.wheel != 0.0 {
                    self.orbit.zoom(input.wheel);
                }
            }
        }
    }

    /// World from camera of the active controller.
    pub fn world(&self) -> Mat4 {
        match self.kind {
            ControllerKind::Fly => self.fly.world(),
            ControllerKind::Orbit => self.orbit.world(),
        }
    }

    pub fn view(&self) -> CameraView {
        CameraView { world: self.world(), projection: self.projection }
    }

    pub fn fly_speed(&self) -> f32 {
        self.fly.speed
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rig(kind: ControllerKind) -> CameraRig {
        let world = Mat4::look_at_rh(Vec3::new(0.0, 3.0, 14.0), Vec3::new(0.0, 1.5, 0.0), Vec3::Y).inverse();
        let projection = Projection::Perspective { fov_y: 60f32.to_radians(), near: 0.1, far: 500.0 };
        CameraRig::new(kind, &world, projection, SceneSphere { center: Vec3::ZERO, radius: 5.0 })
    }

    #[test]
    fn switching_controllers_does_not_move_the_camera() {
        let mut r = rig(ControllerKind::Fly);
        r.update(&FrameInput { dt: 0.3, axes: Vec3::new(1.0, 0.0, 1.0), ..FrameInput::default() });
        let before = r.world();
        r.switch();
        assert_eq!(r.kind, ControllerKind::Orbit);
        assert!(r.world().abs_diff_eq(before, 1e-4));
        r.update(&FrameInput { drag: Some((Action::Orbit, Vec2::new(40.0, 10.0))), ..FrameInput::default() });
        let before = r.world();
        r.switch();
        assert!(r.world().abs_diff_eq(before, 1e-4));
    }

    #[test]
    fn the_orbit_pivot_starts_at_the_scene_centre_depth() {
        let r = rig(ControllerKind::Orbit);
        let eye = r.world().w_axis.truncate();
        assert!((r.orbit.distance - (Vec3::ZERO - eye).dot(r.orbit.forward())).abs() < 1e-4);
    }

    #[test]
    fn framing_puts_the_scene_centre_straight_ahead_at_the_fitting_distance() {
        for kind in [ControllerKind::Fly, ControllerKind::Orbit] {
            let mut r = rig(kind);
            r.update(&FrameInput { dt: 1.0, axes: Vec3::new(3.0, 2.0, -5.0), ..FrameInput::default() });
            r.frame_scene();
            let world = r.world();
            let eye = world.w_axis.truncate();
            let to_centre = (Vec3::ZERO - eye).normalize();
            assert!(to_centre.abs_diff_eq(super::super::fly::forward_of(&world), 1e-4), "{kind:?}");
            assert!((eye.length() - framing_distance(5.0, 60f32.to_radians())).abs() < 1e-3, "{kind:?}");
        }
    }

    #[test]
    fn look_drags_do_nothing_to_the_orbit_camera_and_orbit_drags_nothing_to_fly() {
        let mut r = rig(ControllerKind::Orbit);
        let before = r.world();
        r.update(&FrameInput { drag: Some((Action::Look, Vec2::new(50.0, 0.0))), ..FrameInput::default() });
        assert_eq!(r.world(), before);
        let mut r = rig(ControllerKind::Fly);
        let before = r.world();
        r.update(&FrameInput { drag: Some((Action::Orbit, Vec2::new(50.0, 0.0))), ..FrameInput::default() });
        assert_eq!(r.world(), before);
    }

    #[test]
    fn the_wheel_zooms_orbit_and_speeds_up_fly() {
        let mut r = rig(ControllerKind::Orbit);
        let d = r.orbit.distance;
        r.update(&FrameInput { wheel: 1.0, ..FrameInput::default() });
        assert!(r.orbit.distance < d);
        let mut r = rig(ControllerKind::Fly);
        let s = r.fly_speed();
        r.update(&FrameInput { wheel: 1.0, ..FrameInput::default() });
        assert!(r.fly_speed() > s);
    }
}
