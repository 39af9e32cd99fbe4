//! Data-driven behaviours: motion written in the scene file, no Rust needed. Each is a function
//! of the object's rest transform and the scene time, so any time can be rendered directly and
//! `--time T` is reproducible regardless of the steps taken to get there.

use super::hierarchy::{Hierarchy, NodeId};
use super::transform::Transform;
use glam::{Quat, Vec3};

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Behaviour {
    /// Turns about `axis` (the object's own, after its rest rotation) at `speed` degrees/second.
    Spin { axis: Vec3, speed: f32 },
    /// Circles `center` (parent space) about `axis` at `speed` degrees/second, at the radius the
    /// rest position gives.
    Orbit { center: Vec3, axis: Vec3, speed: f32 },
    /// Moves `amplitude` units along `axis` and back, `speed` degrees of phase per second.
    Bob { axis: Vec3, amplitude: f32, speed: f32, phase: f32 },
    /// Keeps -Z pointed at another object (resolved when the scene loads).
    LookAtTarget { target: NodeId, up: Vec3 },
}

impl Behaviour {
    /// The local transform at time `t` seconds, from `current` (the rest pose after the
    /// behaviours before this one).
    pub fn apply(&self, current: Transform, t: f64) -> Transform {
        let degrees = |speed: f32| ((speed as f64 * t) % 360.0) as f32;
        let mut out = current;
        match *self {
            Behaviour::Spin { axis, speed } => {
                out.rotation =
                    (current.rotation * Quat::from_axis_angle(axis, degrees(speed).to_radians())).normalize();
            }
            Behaviour::Orbit { center, axis, speed } => {
                let turn = Quat::from_axis_angle(axis, degrees(speed).to_radians());
                out.position = center + turn * (current.position - center);
            }
            Behaviour::Bob { axis, amplitude, speed, phase } => {
                let angle = (degrees(speed) + phase).to_radians();
                out.position = current.position + axis * amplitude * angle.sin();
            }
            Behaviour::LookAtTarget { .. } => {} // needs world positions: see `apply_look_at`
        }
        out
    }
}

/// Runs every object's behaviours at time `t`: `rest` holds each object's rest transform.
pub fn apply_behaviours(h: &mut Hierarchy, objects: &[(NodeId, Transform, Vec<Behaviour>)], t: f64) {
    for (node, rest, behaviours) in objects {
        let local = behaviours.iter().fold(*rest, |cur, b| b.apply(cur, t));
        // Scale was validated at load and behaviours never change it, so this cannot fail.
        let _ = h.set_local(*node, local);
    }
    // Look-at last, so it sees where its target has moved to at this time.
    for (node, _, behaviours) in objects {
        for b in behaviours {
            if let Behaviour::LookAtTarget { target, up } = *b {
                let p = h.position(target);
                h.look_at(*node, p, up);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spin_turns_at_degrees_per_second() {
        let b = Behaviour::Spin { axis: Vec3::Y, speed: 90.0 };
        let t = b.apply(Transform::IDENTITY, 1.0);
        assert!((t.rotation * Vec3::NEG_Z - Vec3::NEG_X).length() < 1e-5);
    }

    #[test]
    fn orbit_keeps_its_radius_and_comes_back() {
        let rest = Transform { position: Vec3::new(3.0, 1.0, 0.0), ..Transform::IDENTITY };
        let b = Behaviour::Orbit { center: Vec3::new(1.0, 1.0, 0.0), axis: Vec3::Y, speed: 45.0 };
        let quarter = b.apply(rest, 2.0).position;
        assert!((quarter - Vec3::new(1.0, 1.0, -2.0)).length() < 1e-5, "{quarter}");
        assert!((b.apply(rest, 8.0).position - rest.position).length() < 1e-4);
    }

    #[test]
    fn bob_peaks_at_a_quarter_cycle() {
        let b = Behaviour::Bob { axis: Vec3::Y, amplitude: 0.5, speed: 180.0, phase: 0.0 };
        assert!((b.apply(Transform::IDENTITY, 0.5).position.y - 0.5).abs() < 1e-6);
        assert!(b.apply(Transform::IDENTITY, 1.0).position.y.abs() < 1e-5);
    }

    #[test]
    fn look_at_target_follows_a_moving_target() {
        let mut h = Hierarchy::new();
        let eye = h.add(None, Transform::IDENTITY).unwrap();
        let rest = Transform { position: Vec3::new(0.0, 0.0, -5.0), ..Transform::IDENTITY };
        let target = h.add(None, rest).unwrap();
        let objects = vec![
            (target, rest, vec![Behaviour::Orbit { center: Vec3::ZERO, axis: Vec3::Y, speed: 90.0 }]),
            (eye, Transform::IDENTITY, vec![Behaviour::LookAtTarget { target, up: Vec3::Y }]),
        ];
        apply_behaviours(&mut h, &objects, 1.0);
        let to_target = (h.position(target) - h.position(eye)).normalize();
        assert!((h.forward(eye) - to_target).length() < 1e-4);
    }
}
