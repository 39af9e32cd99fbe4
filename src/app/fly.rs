//! The fly camera: a position and a heading (yaw, pitch) moved by keys and turned by the mouse.
//! Pure maths on glam types; speeds are world units per second, so motion does not depend on
//! the frame rate.

use glam::{EulerRot, Mat4, Quat, Vec2, Vec3};

/// Radians turned per pixel of mouse motion.
pub const LOOK_RADIANS_PER_PIXEL: f32 = 0.003;
/// How much faster Shift moves.
pub const FAST_FACTOR: f32 = 4.0;
/// Speed multiplier per wheel step.
pub const WHEEL_SPEED_STEP: f32 = 1.25;
/// Kept short of straight up or down, where yaw stops meaning anything.
pub const PITCH_LIMIT: f32 = 89.0 * std::f32::consts::PI / 180.0;
/// Speeds span a micrometre-sized part to a continent: f32 positions resolve both.
const MIN_SPEED: f32 = 1e-7;
const MAX_SPEED: f32 = 1e7;

/// The rotation of a camera with heading `yaw` (about +Y) and `pitch` (about its X), the order
/// the scene format's Euler convention (docs/scene-format.md) uses, with no roll.
pub fn look_rotation(yaw: f32, pitch: f32) -> Quat {
    Quat::from_euler(EulerRot::YXZ, yaw, pitch, 0.0)
}

/// The yaw and pitch that look along `forward` (inverse of [`look_rotation`] applied to -Z).
pub fn yaw_pitch(forward: Vec3) -> (f32, f32) {
    let f = forward.normalize_or(Vec3::NEG_Z);
    ((-f.x).atan2(-f.z), f.y.clamp(-1.0, 1.0).asin().clamp(-PITCH_LIMIT, PITCH_LIMIT))
}

/// The view direction of a camera's world matrix (cameras look down local -Z).
pub fn forward_of(world: &Mat4) -> Vec3 {
    world.transform_vector3(Vec3::NEG_Z)
}

/// What one frame asks of the fly camera.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FlyInput {
    /// Held movement keys: x right, y up (world), z forward; each -1, 0 or 1.
    pub axes: Vec3,
    pub fast: bool,
    /// Mouse motion with the look button held, pixels (+x right, +y down).
    pub look: Vec2,
    /// Wheel steps (+ away from the user).
    pub wheel: f32,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fly {
    pub position: Vec3,
    pub yaw: f32,
    pub pitch: f32,
    /// World units per second.
    pub speed: f32,
}

impl Fly {
    /// The fly camera where `world` (world from camera) puts it; roll is dropped.
    pub fn from_world(world: &Mat4, speed: f32) -> Fly {
        let (yaw, pitch) = yaw_pitch(forward_of(world));
        Fly { position: world.w_axis.truncate(), yaw, pitch, speed: speed.clamp(MIN_SPEED, MAX_SPEED) }
    }

    pub fn rotation(&self) -> Quat {
        look_rotation(self.yaw, self.pitch)
    }

    pub fn forward(&self) -> Vec3 {
        self.rotation() * Vec3::NEG_Z
    }

    /// World from camera.
    pub fn world(&self) -> Mat4 {
        Mat4::from_rotation_translation(self.rotation(), self.position)
    }

    /// Turns by mouse motion: right turns right, down looks down.
    pub fn look(&mut self, pixels: Vec2) {
        self.yaw -= pixels.x * LOOK_RADIANS_PER_PIXEL;
        self.pitch = (self.pitch - pixels.y * LOOK_RADIANS_PER_PIXEL).clamp(-PITCH_LIMIT, PITCH_LIMIT);
    }

    /// Each wheel step multiplies the speed by [`WHEEL_SPEED_STEP`].
    pub fn change_speed(&mut self, wheel: f32) {
        self.speed = (self.speed * WHEEL_SPEED_STEP.powf(wheel)).clamp(MIN_SPEED, MAX_SPEED);
    }

    /// Moves for `dt` seconds: forward along the view (pitch included), up along world +Y.
    pub fn fly(&mut self, axes: Vec3, fast: bool, dt: f32) {
        let rotation = self.rotation();
        let direction = rotation * Vec3::X * axes.x + Vec3::Y * axes.y + rotation * Vec3::NEG_Z * axes.z;
        let speed = if fast { self.speed * FAST_FACTOR } else { self.speed };
        self.position += direction.normalize_or_zero() * speed * dt;
    }

    /// One frame of input, `dt` seconds long.
    pub fn update(&mut self, input: &FlyInput, dt: f32) {
        self.look(input.look);
        if input.wheel != 0.0 {
            self.change_speed(input.wheel);
        }
        self.fly(input.axes, input.fast, dt);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn look_at(eye: Vec3, target: Vec3) -> Mat4 {
        Mat4::look_at_rh(eye, target, Vec3::Y).inverse()
    }

    #[test]
    fn starting_from_a_scene_camera_reproduces_its_matrix() {
        let world = look_at(Vec3::new(0.0, 3.0, 14.0), Vec3::new(0.0, 1.5, 0.0));
        let fly = Fly::from_world(&world, 1.0);
        assert!(fly.world().abs_diff_eq(world, 1e-5), "{:?} vs {world:?}", fly.world());
        let world = look_at(Vec3::new(-4.0, 1.0, -2.0), Vec3::new(3.0, -2.0, 5.0));
        assert!(Fly::from_world(&world, 1.0).world().abs_diff_eq(world, 1e-5));
    }

    #[test]
    fn distance_moved_depends_on_time_not_on_frame_count() {
        let start = Fly::from_world(&Mat4::IDENTITY, 2.0);
        let (mut coarse, mut fine) = (start, start);
        let input = FlyInput { axes: Vec3::Z, ..FlyInput::default() };
        coarse.update(&input, 0.5);
        for _ in 0..50 {
            fine.update(&input, 0.01);
        }
        assert!(coarse.position.abs_diff_eq(fine.position, 1e-4));
        // Identity looks down -Z: forward for 0.5 s at 2 units/s is one unit along -Z.
        assert!(coarse.position.abs_diff_eq(Vec3::new(0.0, 0.0, -1.0), 1e-5), "{}", coarse.position);
    }

    #[test]
    fn shift_moves_faster_and_the_wheel_changes_speed() {
        let mut slow = Fly::from_world(&Mat4::IDENTITY, 1.0);
        let mut fast = slow;
        slow.fly(Vec3::X, false, 1.0);
        fast.fly(Vec3::X, true, 1.0);
        assert!((fast.position.x / slow.position.x - FAST_FACTOR).abs() < 1e-5);
        slow.change_speed(2.0);
        assert!((slow.speed - WHEEL_SPEED_STEP * WHEEL_SPEED_STEP).abs() < 1e-5);
        slow.change_speed(-1000.0);
        assert!(slow.speed >= MIN_SPEED);
    }

    #[test]
    fn looking_right_turns_right_and_pitch_stops_short_of_vertical() {
        let mut fly = Fly::from_world(&Mat4::IDENTITY, 1.0);
        fly.look(Vec2::new(100.0, 0.0));
        assert!(fly.forward().x > 0.1, "{}", fly.forward());
        fly.look(Vec2::new(0.0, -100_000.0));
        assert!((fly.pitch - PITCH_LIMIT).abs() < 1e-6);
        assert!(fly.forward().y < 1.0);
    }

    #[test]
    fn up_and_down_follow_world_y_whatever_the_pitch() {
        let mut fly = Fly::from_world(&look_at(Vec3::ZERO, Vec3::new(0.0, -1.0, -1.0)), 1.0);
        fly.fly(Vec3::Y, false, 1.0);
        assert!(fly.position.abs_diff_eq(Vec3::Y, 1e-5), "{}", fly.position);
    }
}
