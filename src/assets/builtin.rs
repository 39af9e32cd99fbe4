//! Built-in meshes (`builtin:cube|sphere|plane|cylinder|cone|torus`): unit-sized (they fit the box
//! [-0.5, 0.5]^3), centred on the origin, with normals, UVs (origin top-left) and tangents.
//!
//! Every shape is a parametric surface sampled on a grid. Winding is not written by hand: each
//! triangle is oriented so its geometric normal agrees with the surface normal (counter-clockwise
//! seen from outside), and triangles that collapse at a pole or apex are dropped.

use super::mesh::{MeshData, Vertex};
use glam::{Vec2, Vec3};
use std::f32::consts::{PI, TAU};

/// The names `builtin:NAME` accepts, in the order docs list them.
pub const BUILTIN_NAMES: [&str; 6] = ["cube", "sphere", "plane", "cylinder", "cone", "torus"];

/// Torus proportions: tube centre radius and tube radius, so the outer radius is 0.5.
const TORUS_MAJOR: f32 = 0.35;
const TORUS_MINOR: f32 = 0.15;

/// Builds the built-in mesh `name` (without the `builtin:` prefix), or `None` if there is none.
pub fn builtin_mesh(name: &str) -> Option<MeshData> {
    let mut b = Builder::default();
    match name {
        "cube" => cube(&mut b),
        "sphere" => sphere(&mut b),
        "plane" => plane(&mut b),
        "cylinder" => cylinder(&mut b),
        "cone" => cone(&mut b),
        "torus" => torus(&mut b),
        _ => return None,
    }
    Some(MeshData::new(format!("builtin:{name}"), b.vertices, b.indices))
}

/// One sample of a parametric surface: where it is, which way it faces, and the surface's
/// derivatives along u and v (their length does not matter; only their direction does).
struct Sample {
    position: Vec3,
    normal: Vec3,
    dp_du: Vec3,
    dp_dv: Vec3,
}

#[derive(Default)]
struct Builder {
    vertices: Vec<Vertex>,
    indices: Vec<u32>,
}

impl Builder {
    /// Samples `f` at (segs_u + 1) x (segs_v + 1) grid points over u, v in [0, 1] and stitches
    /// them into triangles. UVs are the grid parameters scaled by `uv_scale`.
    fn surface(&mut self, segs_u: u32, segs_v: u32, uv_scale: Vec2, f: impl Fn(f32, f32) -> Sample) {
        let base = self.vertices.len() as u32;
        for j in 0..=segs_v {
            for i in 0..=segs_u {
                let (u, v) = (i as f32 / segs_u as f32, j as f32 / segs_v as f32);
                let s = f(u, v);
                self.vertices.push(vertex(&s, Vec2::new(u, v) * uv_scale));
            }
        }
        let row = segs_u + 1;
        for j in 0..segs_v {
            for i in 0..segs_u {
                let a = base + j * row + i;
                let (b, c, d) = (a + 1, a + row + 1, a + row);
                self.triangle(a, b, c);
                self.triangle(a, c, d);
            }
        }
    }

    fn triangle(&mut self, a: u32, b: u32, c: u32) {
        let p = |i: u32| Vec3::from(self.vertices[i as usize].position);
        let n = |i: u32| Vec3::from(self.vertices[i as usize].normal);
        let geometric = (p(b) - p(a)).cross(p(c) - p(a));
        if geometric.length_squared() < 1e-12 {
            return; // collapsed at a pole, an apex or a disc centre
        }
        if geometric.dot(n(a) + n(b) + n(c)) >= 0.0 {
            self.indices.extend([a, b, c]);
        } else {
            self.indices.extend([a, c, b]);
        }
    }
}

/// Tangent along +u, made orthogonal to the normal; `w` is +1 when the bitangent
/// `cross(normal, tangent)` points "up" the texture (towards smaller v, as the origin is top-left),
/// which is what a green-up normal map expects.
fn vertex(s: &Sample, uv: Vec2) -> Vertex {
    let n = s.normal.normalize();
    let t = (s.dp_du - n * n.dot(s.dp_du)).normalize_or(n.any_orthonormal_vector());
    let w = if n.cross(t).dot(-s.dp_dv) < 0.0 { -1.0 } else { 1.0 };
    Vertex {
        position: s.position.into(),
        normal: n.into(),
        uv: uv.into(),
        tangent: t.extend(w).into(),
        ..Vertex::default()
    }
}

fn plane(b: &mut Builder) {
    b.surface(1, 1, Vec2::ONE, |u, v| Sample {
        position: Vec3::new(u - 0.5, 0.0, v - 0.5),
        normal: Vec3::Y,
        dp_du: Vec3::X,
        dp_dv: Vec3::Z,
    });
}

fn cube(b: &mut Builder) {
    // (normal, +u axis); +v runs along cross(u, normal) so every face's tangent frame is
    // right-handed and its texture reads upright from outside.
    let faces = [
        (Vec3::X, -Vec3::Z),
        (-Vec3::X, Vec3::Z),
        (Vec3::Y, Vec3::X),
        (-Vec3::Y, Vec3::X),
        (Vec3::Z, Vec3::X),
        (-Vec3::Z, -Vec3::X),
    ];
    for (n, t) in faces {
        let d = t.cross(n);
        b.surface(1, 1, Vec2::ONE, |u, v| Sample {
            position: n * 0.5 + t * (u - 0.5) + d * (v - 0.5),
            normal: n,
            dp_du: t,
            dp_dv: d,
        });
    }
}

/// Longitude around +Y, measured so that +u runs counter-clockwise seen from above.
fn around_y(u: f32) -> (Vec3, Vec3) {
    let theta = u * TAU;
    let radial = Vec3::new(theta.sin(), 0.0, theta.cos());
    let along = Vec3::new(theta.cos(), 0.0, -theta.sin());
    (radial, along)
}

fn sphere(b: &mut Builder) {
    b.surface(48, 24, Vec2::ONE, |u, v| {
        let (radial, along) = around_y(u);
        let phi = v * PI; // 0 at the north pole, so the texture's top row is the top
        let n = radial * phi.sin() + Vec3::Y * phi.cos();
        Sample { position: n * 0.5, normal: n, dp_du: along, dp_dv: radial * phi.cos() - Vec3::Y * phi.sin() }
    });
}

/// A disc of radius 0.5 at height `y` facing `normal_y` (+1 or -1), textured by planar mapping.
fn disc(b: &mut Builder, y: f32, normal_y: f32) {
    b.surface(48, 1, Vec2::ONE, |u, v| {
        let (radial, along) = around_y(u);
        let p = radial * (0.5 * v) + Vec3::Y * y;
        Sample { position: p, normal: Vec3::Y * normal_y, dp_du: along, dp_dv: radial }
    });
    // Planar UVs instead of polar ones, so a texture on the cap is not pinched at its centre.
    let first = b.vertices.len() - 49 * 2;
    for vtx in &mut b.vertices[first..] {
        let p = Vec3::from(vtx.position);
        vtx.uv = [p.x + 0.5, p.z * normal_y + 0.5];
        let t = Vec3::X;
        let dp_dv = Vec3::Z * normal_y;
        let n = Vec3::from(vtx.normal);
        let w = if n.cross(t).dot(-dp_dv) < 0.0 { -1.0 } else { 1.0 };
        vtx.tangent = t.extend(w).into();
    }
}

fn cylinder(b: &mut Builder) {
    b.surface(48, 1, Vec2::ONE, |u, v| {
        let (radial, along) = around_y(u);
        Sample { position: radial * 0.5 + Vec3::Y * (0.5 - v), normal: radial, dp_du: along, dp_dv: -Vec3::Y }
    });
    disc(b, 0.5, 1.0);
    disc(b, -0.5, -1.0);
}

fn cone(b: &mut Builder) {
    // Height 1, base radius 0.5: the side's normal leans up by atan(r / h).
    b.surface(48, 8, Vec2::ONE, |u, v| {
        let (radial, along) = around_y(u);
        Sample {
            position: radial * (0.5 * v) + Vec3::Y * (0.5 - v),
            normal: radial + Vec3::Y * 0.5,
            dp_du: along,
            dp_dv: radial * 0.5 - Vec3::Y,
        }
    });
    disc(b, -0.5, -1.0);
}

fn torus(b: &mut Builder) {
    b.surface(48, 24, Vec2::new(3.0, 1.0), |u, v| {
        let (radial, along) = around_y(u);
        let phi = v * TAU; // 0 on the outer equator, rising over the top first
        let n = radial * phi.cos() + Vec3::Y * phi.sin();
        Sample {
            position: radial * TORUS_MAJOR + n * TORUS_MINOR,
            normal: n,
            dp_du: along,
            dp_dv: radial * -phi.sin() + Vec3::Y * phi.cos(),
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all() -> Vec<MeshData> {
        BUILTIN_NAMES.iter().map(|n| builtin_mesh(n).expect(n)).collect()
    }

    #[test]
    fn unknown_name_is_none() {
        assert!(builtin_mesh("teapot").is_none());
    }

    #[test]
    fn every_builtin_fits_the_unit_box_and_is_centred() {
        for m in all() {
            assert!(m.aabb.min.cmpge(Vec3::splat(-0.5 - 1e-5)).all(), "{}: {:?}", m.name, m.aabb);
            assert!(m.aabb.max.cmple(Vec3::splat(0.5 + 1e-5)).all(), "{}: {:?}", m.name, m.aabb);
            assert!(m.aabb.center().length() < 1e-4, "{} is off-centre: {:?}", m.name, m.aabb);
            assert!(m.triangle_count() > 0 && m.indices.len() % 3 == 0);
        }
    }

    #[test]
    fn frames_are_unit_and_orthogonal() {
        for m in all() {
            for v in &m.vertices {
                let n = Vec3::from(v.normal);
                let t = Vec3::from_slice(&v.tangent[..3]);
                assert!((n.length() - 1.0).abs() < 1e-4, "{}: normal {n}", m.name);
                assert!((t.length() - 1.0).abs() < 1e-4, "{}: tangent {t}", m.name);
                assert!(n.dot(t).abs() < 1e-4, "{}: n.t = {}", m.name, n.dot(t));
                assert!(v.tangent[3] == 1.0 || v.tangent[3] == -1.0);
            }
        }
    }

    #[test]
    fn triangles_wind_counter_clockwise_seen_from_outside() {
        // Convex shapes: the outward direction is away from the centre. The torus is not convex,
        // but its outward direction is away from the tube's centre circle.
        for m in all() {
            for tri in m.indices.chunks(3) {
                let p: Vec<Vec3> = tri.iter().map(|&i| Vec3::from(m.vertices[i as usize].position)).collect();
                let geometric = (p[1] - p[0]).cross(p[2] - p[0]);
                let centroid = (p[0] + p[1] + p[2]) / 3.0;
                let outward = if m.name == "builtin:torus" {
                    let ring = Vec3::new(centroid.x, 0.0, centroid.z).normalize() * TORUS_MAJOR;
                    centroid - ring
                } else if m.name == "builtin:plane" {
                    Vec3::Y
                } else {
                    centroid
                };
                assert!(geometric.dot(outward) > 0.0, "{}: triangle {tri:?} faces inward", m.name);
            }
        }
    }

    #[test]
    fn plane_faces_up_with_right_handed_tangent_frame() {
        let m = builtin_mesh("plane").unwrap();
        for v in &m.vertices {
            assert_eq!(v.normal, [0.0, 1.0, 0.0]);
            assert_eq!(v.tangent, [1.0, 0.0, 0.0, 1.0]);
        }
        // UV origin is top-left: the far edge (-Z) is the texture's top row (v = 0).
        let far = m.vertices.iter().find(|v| v.position[2] < 0.0 && v.position[0] < 0.0).unwrap();
        assert_eq!(far.uv, [0.0, 0.0]);
    }

    #[test]
    fn cube_faces_read_upright_from_outside() {
        // On every side face, v grows downwards (-Y), so an image is not upside down.
        let m = builtin_mesh("cube").unwrap();
        for quad in m.vertices.chunks(4) {
            let n = Vec3::from(quad[0].normal);
            if n.y.abs() > 0.5 {
                continue;
            }
            let top = quad.iter().find(|v| v.position[1] > 0.0).unwrap();
            assert_eq!(top.uv[1], 0.0, "face {n} has its texture upside down");
        }
    }
}
