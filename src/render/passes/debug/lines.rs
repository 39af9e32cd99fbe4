//! Debug line geometry, built on the CPU each frame as a line list: object axes, world AABBs,
//! light gizmos and view volumes. Pure maths (no Vulkan), unit-tested.

use crate::assets::Aabb;
use crate::render::scene_input::{Light, LightKind};
use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec3, Vec4};

/// One end of a debug line (`glsl/debug/lines.vert`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct LineVertex {
    /// World position, w = 1.
    pub position: Vec4,
    /// Linear RGBA.
    pub color: Vec4,
}

const _: () = assert!(std::mem::size_of::<LineVertex>() == 32);

pub const RED: Vec4 = Vec4::new(1.0, 0.05, 0.05, 1.0);
pub const GREEN: Vec4 = Vec4::new(0.05, 1.0, 0.05, 1.0);
pub const BLUE: Vec4 = Vec4::new(0.1, 0.2, 1.0, 1.0);
/// World AABBs.
pub const BOUNDS: Vec4 = Vec4::new(1.0, 0.85, 0.0, 1.0);
/// The frozen culling frustum and other cameras.
pub const FRUSTUM: Vec4 = Vec4::new(1.0, 0.2, 1.0, 1.0);
/// Cascade colours, nearest first (also the cascades view's tint, `glsl/debug/views.frag`).
pub const CASCADE_COLORS: [Vec4; 4] = [
    Vec4::new(1.0, 0.15, 0.15, 1.0),
    Vec4::new(0.15, 1.0, 0.15, 1.0),
    Vec4::new(0.2, 0.4, 1.0, 1.0),
    Vec4::new(1.0, 1.0, 0.15, 1.0),
];

/// Segments of a circle in a light gizmo.
const CIRCLE_SEGMENTS: usize = 32;

/// A growing list of line segments (two vertices each).
#[derive(Clone, Debug, Default)]
pub struct LineList {
    pub vertices: Vec<LineVertex>,
}

impl LineList {
    pub fn clear(&mut self) {
        self.vertices.clear();
    }

    pub fn line(&mut self, a: Vec3, b: Vec3, color: Vec4) {
        self.vertices.push(LineVertex { position: a.extend(1.0), color });
        self.vertices.push(LineVertex { position: b.extend(1.0), color });
    }

    /// The twelve edges of `aabb` (nothing for an empty box).
    pub fn aabb(&mut self, aabb: &Aabb, color: Vec4) {
        if aabb.is_empty() || !(aabb.min.is_finite() && aabb.max.is_finite()) {
            return;
        }
        let corner = |i: usize| {
            Vec3::new(
                if i & 1 == 0 { aabb.min.x } else { aabb.max.x },
                if i & 2 == 0 { aabb.min.y } else { aabb.max.y },
                if i & 4 == 0 { aabb.min.z } else { aabb.max.z },
            )
        };
        self.box_edges(corner, color);
    }

    /// The twelve edges of a box whose corner `i` has bit 0 for +x, bit 1 for +y, bit 2 for +z.
    fn box_edges(&mut self, corner: impl Fn(usize) -> Vec3, color: Vec4) {
        for i in 0..8 {
            for bit in [1, 2, 4] {
                if i & bit == 0 {
                    self.line(corner(i), corner(i | bit), color);
                }
            }
        }
    }

    /// An object's axes from its origin: the columns of `world` (X red, Y green, Z blue), so
    /// each is as long as the object's scale along it (a unit mesh pokes out by half).
    pub fn axes(&mut self, world: &Mat4) {
        let origin = world.w_axis.truncate();
        for (axis, color) in [(world.x_axis, RED), (world.y_axis, GREEN), (world.z_axis, BLUE)] {
            self.line(origin, origin + axis.truncate(), color);
        }
    }

    /// The edges of the volume `view_proj` maps to clip space (Vulkan depth 0..1). A corner at
    /// infinity (an infinite far plane) is pulled in to `max_distance` from the near corner.
    pub fn frustum(&mut self, view_proj: &Mat4, color: Vec4, max_distance: f32) {
        let inverse = view_proj.inverse();
        let unproject = |x: f32, y: f32, z: f32| {
            let p = inverse * Vec4::new(x, y, z, 1.0);
            if p.w.abs() > 1e-12 {
                Some(p.truncate() / p.w)
            } else {
                None
            }
        };
        let corners: Vec<Vec3> = (0..8)
            .map(|i| {
                let x = if i & 1 == 0 { -1.0 } else { 1.0 };
                let y = if i & 2 == 0 { -1.0 } else { 1.0 };
                let z = if i & 4 == 0 { 0.0 } else { 1.0 };
                let near = unproject(x, y, 1.0).unwrap_or(Vec3::ZERO);
                match unproject(x, y, z) {
                    Some(p) if (p - near).length() <= max_distance => p,
                    Some(p) => near + (p - near).normalize_or_zero() * max_distance,
                    None => {
                        // Reverse-Z far plane at infinity: along the ray through a nearer depth.
                        let mid = unproject(x, y, 0.5).unwrap_or(near);
                        near + (mid - near).normalize_or_zero() * max_distance
                    }
                }
            })
            .collect();
        self.box_edges(|i| corners[i], color);
    }

    /// A circle of `radius` around `center` in the plane spanned by unit `u` and `v`.
    fn circle(&mut self, center: Vec3, u: Vec3, v: Vec3, radius: f32, color: Vec4) {
        let at = |k: usize| {
            let a = k as f32 / CIRCLE_SEGMENTS as f32 * std::f32::consts::TAU;
            center + (u * a.cos() + v * a.sin()) * radius
        };
        for k in 0..CIRCLE_SEGMENTS {
            self.line(at(k), at(k + 1), color);
        }
    }

    /// A light's gizmo in its own colour: an arrow along a directional light's direction (from
    /// its position), a cone out to a spot light's range at its outer angle, three great circles
    /// of a point light's range.
    pub fn light(&mut self, light: &Light) {
        let c = light.color.max_element();
        let color = if c > 0.0 { (light.color / c).extend(1.0) } else { Vec4::ONE };
        let dir = light.direction.normalize_or(Vec3::NEG_Y);
        let (u, v) = dir.any_orthonormal_pair();
        let p = light.position;
        match light.kind {
            LightKind::Directional => {
                let tip = p + dir * 2.0;
                self.line(p, tip, color);
                for side in [u, -u, v, -v] {
                    self.line(tip, tip - dir * 0.4 + side * 0.15, color);
                }
                self.circle(p, u, v, 0.25, color);
            }
            LightKind::Spot { range, outer_angle, .. } => {
                let angle = outer_angle.clamp(0.0, 1.55);
                let (end, radius) = (p + dir * range * angle.cos(), range * angle.sin());
                for side in [u, -u, v, -v] {
                    self.line(p, end + side * radius, color);
                }
                self.circle(end, u, v, radius, color);
                self.line(p, p + dir * range, color);
            }
            LightKind::Point { range } => {
                self.circle(p, Vec3::X, Vec3::Y, range, color);
                self.circle(p, Vec3::Y, Vec3::Z, range, color);
                self.circle(p, Vec3::Z, Vec3::X, range, color);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_box_has_twelve_edges_on_its_faces() {
        let mut l = LineList::default();
        let b = Aabb { min: Vec3::new(-1.0, 0.0, 2.0), max: Vec3::new(1.0, 3.0, 4.0) };
        l.aabb(&b, BOUNDS);
        assert_eq!(l.vertices.len(), 24);
        for pair in l.vertices.chunks(2) {
            let (a, b2) = (pair[0].position.truncate(), pair[1].position.truncate());
            // Each edge runs along exactly one axis.
            assert_eq!((a - b2).abs().cmpgt(Vec3::ZERO).bitmask().count_ones(), 1);
            assert!(a.cmpge(b.min).all() && a.cmple(b.max).all());
        }
        l.clear();
        l.aabb(&Aabb::EMPTY, BOUNDS);
        assert!(l.vertices.is_empty());
    }

    #[test]
    fn axes_follow_the_transform_columns() {
        let mut l = LineList::default();
        let world = Mat4::from_translation(Vec3::new(1.0, 2.0, 3.0)) * Mat4::from_scale(Vec3::splat(2.0));
        l.axes(&world);
        assert_eq!(l.vertices[1].position.truncate(), Vec3::new(3.0, 2.0, 3.0));
        assert_eq!(l.vertices[1].color, RED);
        assert_eq!(l.vertices[5].position.truncate(), Vec3::new(1.0, 2.0, 5.0));
    }

    #[test]
    fn a_frustum_outline_reaches_its_near_and_far_planes() {
        let camera = crate::render::CameraView::look_at(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, 60.0);
        let mut l = LineList::default();
        l.frustum(&camera.view_projection(1.0), FRUSTUM, 1e6);
        assert_eq!(l.vertices.len(), 24);
        let zs: Vec<f32> = l.vertices.iter().map(|v| v.position.z).collect();
        let (min, max) = zs.iter().fold((f32::MAX, f32::MIN), |(a, b), &z| (a.min(z), b.max(z)));
        assert!((max - 4.9).abs() < 1e-3, "near plane at 0.1 in front of the eye: {max}");
        assert!((min - (5.0 - 500.0)).abs() < 0.5, "far plane at 500: {min}");
        l.clear();
        l.frustum(&camera.view_projection(1.0), FRUSTUM, 10.0);
        assert!(l.vertices.iter().all(|v| v.position.z > 5.0 - 10.2));
    }

    #[test]
    fn a_point_light_sphere_lies_at_its_range() {
        let mut l = LineList::default();
        let light = Light::point(Vec3::new(0.0, 1.0, 0.0), 3.0, Vec3::new(2.0, 1.0, 0.0), 1.0);
        l.light(&light);
        assert_eq!(l.vertices.len(), 3 * CIRCLE_SEGMENTS * 2);
        for v in &l.vertices {
            assert!(((v.position.truncate() - light.position).length() - 3.0).abs() < 1e-4);
            assert_eq!(v.color, Vec4::new(1.0, 0.5, 0.0, 1.0));
        }
    }
}
