//! A local transform (position, rotation, scale) and the small pieces of maths around it.

use glam::{Mat3, Mat4, Quat, Vec3};

/// Translation, rotation and scale relative to the parent, applied scale first, then rotation,
/// then translation (as Unity's Transform does).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    pub position: Vec3,
    pub rotation: Quat,
    pub scale: Vec3,
}

impl Default for Transform {
    fn default() -> Self {
        Transform::IDENTITY
    }
}

impl Transform {
    pub const IDENTITY: Transform = Transform { position: Vec3::ZERO, rotation: Quat::IDENTITY, scale: Vec3::ONE };

    /// The matrix that maps this node's space into its parent's.
    pub fn matrix(&self) -> Mat4 {
        Mat4::from_scale_rotation_translation(self.scale, self.rotation, self.position)
    }

    /// Decomposes `m` into scale, rotation and translation. Exact when `m` has no shear; with
    /// shear (a rotated child under a non-uniformly scaled parent) the closest rotation is kept
    /// and the shear is lost, which is the documented limit of keep-world re-parenting.
    pub fn from_matrix(m: &Mat4) -> Transform {
        let (scale, rotation, position) = m.to_scale_rotation_translation();
        Transform { position, rotation: rotation.normalize(), scale }
    }
}

/// Euler angles in degrees `[x, y, z]` as Unity applies them: z first, then x, then y (glam's
/// `EulerRot::YXZ` with the angles passed as (y, x, z)). Negative x pitches down.
pub fn quat_from_euler_degrees(degrees: Vec3) -> Quat {
    let r = degrees * (std::f32::consts::PI / 180.0);
    Quat::from_euler(glam::EulerRot::YXZ, r.y, r.x, r.z)
}

/// The inverse of [`quat_from_euler_degrees`]: `[x, y, z]` in degrees.
pub fn euler_degrees_from_quat(q: Quat) -> Vec3 {
    let (y, x, z) = q.to_euler(glam::EulerRot::YXZ);
    Vec3::new(x, y, z) * (180.0 / std::f32::consts::PI)
}

/// The rotation that makes local -Z point along `forward` with local +Y as close to `up` as it
/// can be. When `forward` is (anti)parallel to `up`, the answer is the limit of pitching the
/// default orientation up or down: looking straight down keeps local +Y towards world -Z, looking
/// straight up keeps it towards +Z. `None` when `forward` has no direction.
pub fn look_rotation(forward: Vec3, up: Vec3) -> Option<Quat> {
    let f = forward.try_normalize()?;
    let mut right = f.cross(up);
    if right.length_squared() < 1e-10 {
        // Parallel to up: pick the up a pitch of +-90 degrees from the default pose would have.
        let fallback = if f.y >= 0.0 { Vec3::Z } else { Vec3::NEG_Z };
        right = f.cross(fallback);
    }
    let x = right.normalize();
    let z = -f;
    let y = z.cross(x);
    Some(Quat::from_mat3(&Mat3::from_cols(x, y, z)).normalize())
}

/// Whether a scale has a zero (or nearly zero) component, which would make the node's matrix
/// singular: nothing could be parented under it and its normals would be undefined.
pub fn is_degenerate_scale(scale: Vec3) -> bool {
    !scale.is_finite() || scale.abs().min_element() < 1e-8
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).abs().max_element() < 1e-5
    }

    #[test]
    fn negative_x_pitches_forward_down() {
        let q = quat_from_euler_degrees(Vec3::new(-30.0, 0.0, 0.0));
        let f = q * Vec3::NEG_Z;
        assert!(f.y < -0.49 && f.y > -0.51, "{f}");
    }

    #[test]
    fn positive_y_turns_forward_towards_minus_x() {
        // Right-handed, +Y up: yawing +90 degrees turns -Z into -X.
        let q = quat_from_euler_degrees(Vec3::new(0.0, 90.0, 0.0));
        assert!(close(q * Vec3::NEG_Z, Vec3::NEG_X));
    }

    #[test]
    fn euler_order_is_z_then_x_then_y() {
        let e = Vec3::new(20.0, 30.0, 40.0);
        let r = |v: f32| v.to_radians();
        let expected = Quat::from_rotation_y(r(e.y)) * Quat::from_rotation_x(r(e.x)) * Quat::from_rotation_z(r(e.z));
        let got = quat_from_euler_degrees(e);
        assert!(got.dot(expected).abs() > 1.0 - 1e-6);
        assert!((euler_degrees_from_quat(got) - e).abs().max_element() < 1e-3);
    }

    #[test]
    fn transform_matrix_matches_hand_computed_matrix() {
        // Scale (2, 3, 4), 90 degrees about Y, then translate (1, 2, 3).
        let t = Transform {
            position: Vec3::new(1.0, 2.0, 3.0),
            rotation: Quat::from_rotation_y(std::f32::consts::FRAC_PI_2),
            scale: Vec3::new(2.0, 3.0, 4.0),
        };
        let expected = Mat4::from_cols_array(&[
            0.0, 0.0, -2.0, 0.0, // x axis: scaled 2, rotated onto -Z
            0.0, 3.0, 0.0, 0.0, // y axis
            4.0, 0.0, 0.0, 0.0, // z axis: scaled 4, rotated onto +X
            1.0, 2.0, 3.0, 1.0,
        ]);
        assert!(t.matrix().abs_diff_eq(expected, 1e-6), "{}", t.matrix());
    }

    #[test]
    fn look_rotation_points_minus_z_at_target_with_y_up() {
        let q = look_rotation(Vec3::new(1.0, 0.0, 0.0), Vec3::Y).unwrap();
        assert!(close(q * Vec3::NEG_Z, Vec3::X));
        assert!(close(q * Vec3::Y, Vec3::Y));
    }

    #[test]
    fn look_rotation_straight_down_and_up_is_the_pitch_limit() {
        let down = look_rotation(Vec3::NEG_Y, Vec3::Y).unwrap();
        assert!(close(down * Vec3::NEG_Z, Vec3::NEG_Y));
        assert!(close(down * Vec3::Y, Vec3::NEG_Z));
        let pitched = quat_from_euler_degrees(Vec3::new(-90.0, 0.0, 0.0));
        assert!(down.dot(pitched).abs() > 1.0 - 1e-5);
        let up = look_rotation(Vec3::Y, Vec3::Y).unwrap();
        assert!(close(up * Vec3::NEG_Z, Vec3::Y));
        assert!(close(up * Vec3::Y, Vec3::Z));
        assert!(look_rotation(Vec3::ZERO, Vec3::Y).is_none());
    }

    #[test]
    fn zero_and_non_finite_scales_are_degenerate_but_negative_is_not() {
        assert!(is_degenerate_scale(Vec3::new(1.0, 0.0, 1.0)));
        assert!(is_degenerate_scale(Vec3::new(f32::NAN, 1.0, 1.0)));
        assert!(!is_degenerate_scale(Vec3::new(-1.0, 2.0, 0.5)));
    }
}
