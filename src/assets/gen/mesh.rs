//! A small mesh builder for the generator: quads, boxes and surfaces of revolution with UVs and
//! normals, written as OBJ text with fixed decimals so the bytes are the same on every run.

use glam::{Mat4, Vec2, Vec3};
use std::collections::HashMap;
use std::fmt::Write;

/// Texture-space metres: box-mapped UVs advance by one every `UV_METRES` metres, so every model
/// shares one texel density and a material's `uv_scale` means the same thing on all of them.
pub const UV_METRES: f32 = 2.0;

#[derive(Clone, Copy, Debug)]
pub struct Vert {
    pub p: Vec3,
    pub n: Vec3,
    /// Top-left origin (ours); flipped to OBJ's bottom-left when written.
    pub uv: Vec2,
}

/// Triangles with per-vertex position, normal and UV (no sharing: flat faces stay flat).
#[derive(Default, Clone)]
pub struct MeshBuilder {
    verts: Vec<Vert>,
    tris: Vec<[u32; 3]>,
}

/// Box-mapped UV for a point on a face with normal `n`: u runs to the right and v down as the
/// face is seen from outside, so tangents agree in handedness across a model.
pub fn box_uv(p: Vec3, n: Vec3) -> Vec2 {
    let a = n.abs();
    let uv = if a.y >= a.x && a.y >= a.z {
        if n.y > 0.0 {
            Vec2::new(p.x, p.z)
        } else {
            Vec2::new(p.x, -p.z)
        }
    } else if a.x >= a.z {
        if n.x > 0.0 {
            Vec2::new(-p.z, -p.y)
        } else {
            Vec2::new(p.z, -p.y)
        }
    } else if n.z > 0.0 {
        Vec2::new(p.x, -p.y)
    } else {
        Vec2::new(-p.x, -p.y)
    };
    uv / UV_METRES
}

impl MeshBuilder {
    pub fn new() -> MeshBuilder {
        MeshBuilder::default()
    }

    pub fn triangle_count(&self) -> usize {
        self.tris.len()
    }

    pub fn vert(&mut self, p: Vec3, n: Vec3, uv: Vec2) -> u32 {
        self.verts.push(Vert { p, n: n.normalize_or_zero(), uv });
        (self.verts.len() - 1) as u32
    }

    pub fn tri(&mut self, a: u32, b: u32, c: u32) {
        self.tris.push([a, b, c]);
    }

    /// A flat quad `a b c d`, counter-clockwise seen from the side it faces, box-mapped.
    pub fn quad(&mut self, a: Vec3, b: Vec3, c: Vec3, d: Vec3) {
        let n = (b - a).cross(c - a).normalize_or_zero();
        let n = if n == Vec3::ZERO { (c - a).cross(d - a).normalize_or_zero() } else { n };
        let i = [a, b, c, d].map(|p| self.vert(p, n, box_uv(p, n)));
        self.tri(i[0], i[1], i[2]);
        self.tri(i[0], i[2], i[3]);
    }

    /// A quad with explicit UVs and per-corner normals (curved surfaces).
    pub fn quad_uv(&mut self, p: [Vec3; 4], n: [Vec3; 4], uv: [Vec2; 4]) {
        let i: Vec<u32> = (0..4).map(|k| self.vert(p[k], n[k], uv[k])).collect();
        // A quad touching the axis has one corner doubled: keep only its non-degenerate half.
        let area = |a: usize, b: usize, c: usize| (p[b] - p[a]).cross(p[c] - p[a]).length();
        if area(0, 1, 2) > 1e-9 {
            self.tri(i[0], i[1], i[2]);
        }
        if area(0, 2, 3) > 1e-9 {
            self.tri(i[0], i[2], i[3]);
        }
    }

    /// An axis-aligned box from `min` to `max`, all six faces outward.
    pub fn cuboid(&mut self, min: Vec3, max: Vec3) {
        let (x0, y0, z0) = (min.x, min.y, min.z);
        let (x1, y1, z1) = (max.x, max.y, max.z);
        let v = Vec3::new;
        self.quad(v(x0, y0, z1), v(x1, y0, z1), v(x1, y1, z1), v(x0, y1, z1)); // +Z
        self.quad(v(x1, y0, z0), v(x0, y0, z0), v(x0, y1, z0), v(x1, y1, z0)); // -Z
        self.quad(v(x1, y0, z1), v(x1, y0, z0), v(x1, y1, z0), v(x1, y1, z1)); // +X
        self.quad(v(x0, y0, z0), v(x0, y0, z1), v(x0, y1, z1), v(x0, y1, z0)); // -X
        self.quad(v(x0, y1, z1), v(x1, y1, z1), v(x1, y1, z0), v(x0, y1, z0)); // +Y
        self.quad(v(x0, y0, z0), v(x1, y0, z0), v(x1, y0, z1), v(x0, y0, z1)); // -Y
    }

    /// A surface of revolution about +Y: `profile` is (radius, height) from bottom to top, each
    /// segment its own ring of quads (crisp mouldings); a zero radius closes a cap.
    pub fn lathe(&mut self, profile: &[(f32, f32)], segments: u32) {
        let circumference = std::f32::consts::TAU * profile.iter().map(|p| p.0).fold(0.0, f32::max);
        let mut v_along = 0.0;
        for w in profile.windows(2) {
            let ((r0, y0), (r1, y1)) = (w[0], w[1]);
            let len = Vec2::new(r1 - r0, y1 - y0).length();
            if len <= 0.0 {
                continue;
            }
            // The profile normal points away from the axis, rotated from the segment's direction.
            let (nr, ny) = ((y1 - y0) / len, -(r1 - r0) / len);
            for s in 0..segments {
                let a0 = s as f32 / segments as f32 * std::f32::consts::TAU;
                let a1 = (s + 1) as f32 / segments as f32 * std::f32::consts::TAU;
                let dir = |a: f32| Vec3::new(a.sin(), 0.0, a.cos());
                let (d0, d1) = (dir(a0), dir(a1));
                let p =
                    [d0 * r0 + Vec3::Y * y0, d1 * r0 + Vec3::Y * y0, d1 * r1 + Vec3::Y * y1, d0 * r1 + Vec3::Y * y1];
                let n =
                    [d0 * nr + Vec3::Y * ny, d1 * nr + Vec3::Y * ny, d1 * nr + Vec3::Y * ny, d0 * nr + Vec3::Y * ny];
                let u0 = s as f32 / segments as f32 * circumference / UV_METRES;
                let u1 = (s + 1) as f32 / segments as f32 * circumference / UV_METRES;
                let (v0, v1) = (-v_along / UV_METRES, -(v_along + len) / UV_METRES);
                let uv = [Vec2::new(u0, v0), Vec2::new(u1, v0), Vec2::new(u1, v1), Vec2::new(u0, v1)];
                self.quad_uv(p, n, uv);
            }
            v_along += len;
        }
    }

    /// A closed cylinder about +Y from `y0` to `y1`.
    pub fn cylinder(&mut self, r: f32, y0: f32, y1: f32, segments: u32) {
        self.lathe(&[(0.0, y0), (r, y0), (r, y1), (0.0, y1)], segments);
    }

    /// Appends `other` moved by `m` (normals by its inverse transpose).
    pub fn append(&mut self, other: &MeshBuilder, m: Mat4) {
        let nm = m.inverse().transpose();
        let base = self.verts.len() as u32;
        let flip = m.determinant() < 0.0;
        for v in &other.verts {
            self.verts.push(Vert {
                p: m.transform_point3(v.p),
                n: nm.transform_vector3(v.n).normalize_or_zero(),
                uv: v.uv,
            });
        }
        for t in &other.tris {
            let t = if flip { [t[0], t[2], t[1]] } else { *t };
            self.tris.push(t.map(|i| i + base));
        }
    }

    /// OBJ text: `v`, `vt` (V flipped to OBJ's bottom-left origin), `vn`, `f v/vt/vn`, all with
    /// five decimals so the file is byte-stable.
    pub fn to_obj(&self, header: &str) -> String {
        let mut s = String::with_capacity(self.verts.len() * 96);
        for line in header.lines() {
            let _ = writeln!(s, "# {line}");
        }
        let _ = writeln!(s, "# {} triangles", self.tris.len());
        let fix = |x: f32| if x.abs() < 5e-6 { 0.0 } else { x };
        // Positions, UVs and normals are each written once and shared by index, which keeps the
        // flat-shaded models (four corners per quad) small.
        let mut tables: [(Vec<String>, HashMap<String, usize>); 3] = Default::default();
        let mut intern = |table: usize, text: String| -> usize {
            let (list, index) = &mut tables[table];
            *index.entry(text.clone()).or_insert_with(|| {
                list.push(text);
                list.len()
            })
        };
        let refs: Vec<[usize; 3]> = self
            .verts
            .iter()
            .map(|v| {
                [
                    intern(0, format!("v {:.5} {:.5} {:.5}", fix(v.p.x), fix(v.p.y), fix(v.p.z))),
                    intern(1, format!("vt {:.5} {:.5}", fix(v.uv.x), fix(1.0 - v.uv.y))),
                    intern(2, format!("vn {:.4} {:.4} {:.4}", fix(v.n.x), fix(v.n.y), fix(v.n.z))),
                ]
            })
            .collect();
        for (list, _) in &tables {
            for line in list {
                s.push_str(line);
                s.push('\n');
            }
        }
        for t in &self.tris {
            let [a, b, c] = t.map(|i| refs[i as usize]);
            let _ = writeln!(s, "f {}/{}/{} {}/{}/{} {}/{}/{}", a[0], a[1], a[2], b[0], b[1], b[2], c[0], c[1], c[2]);
        }
        s
    }
}
