//! Triangulating one OBJ face: triangles as they are, quads split along their first diagonal as
//! tobj and most loaders do (the other one when that diagonal lies outside a concave quad), and
//! larger polygons by ear clipping in the polygon's best-fit plane, so concave outlines (a C, an
//! L, a ring cut open) keep their shape where a fan from one corner would cover the hollow.
//!
//! Written here rather than taken from `earcutr`: a face is one simple outline without holes, in
//! 3-D, and must always give n - 2 triangles wound as the face was (the renderer culls by
//! winding), even when it is degenerate or self-intersecting; earcut's 2-D, hole-aware sweep
//! drops triangles for such input and brings two dependencies for what is ~80 lines here.

use glam::{Vec2, Vec3};

/// The polygon's normal by Newell's method: the sum over edges of the cross products, which is
/// twice the vector area; it is robust for non-planar and nearly collinear outlines, where the
/// cross product at one corner is not.
pub fn newell_normal(points: &[Vec3]) -> Vec3 {
    let mut n = Vec3::ZERO;
    for (i, &p) in points.iter().enumerate() {
        let q = points[(i + 1) % points.len()];
        n += Vec3::new((p.y - q.y) * (p.z + q.z), (p.z - q.z) * (p.x + q.x), (p.x - q.x) * (p.y + q.y));
    }
    n
}

/// Triangles (as corner numbers into `points`, in the face's winding) covering the face with
/// corners `points`: always `points.len() - 2` of them (none for fewer than 3 corners).
pub fn triangulate(points: &[Vec3]) -> Vec<[usize; 3]> {
    match points.len() {
        0..=2 => Vec::new(),
        3 => vec![[0, 1, 2]],
        _ => {
            let flat = project(points);
            if points.len() == 4 && !quad_needs_other_diagonal(&flat) {
                vec![[0, 1, 2], [0, 2, 3]]
            } else {
                ear_clip(&flat)
            }
        }
    }
}

/// The corners in 2-D coordinates of the best-fit plane, oriented so the outline runs
/// counter-clockwise (the Newell normal points out of the plane towards the viewer).
fn project(points: &[Vec3]) -> Vec<Vec2> {
    let n = newell_normal(points).try_normalize().unwrap_or(Vec3::Z);
    let u = n.any_orthonormal_vector();
    let v = n.cross(u);
    points.iter().map(|&p| Vec2::new(p.dot(u), p.dot(v))).collect()
}

/// Twice the signed area of triangle `abc` (positive when counter-clockwise).
fn cross(a: Vec2, b: Vec2, c: Vec2) -> f32 {
    (b - a).perp_dot(c - a)
}

/// The fan (0,1,2),(0,2,3) is right when corners 1 and 3 lie on opposite sides of diagonal 0-2,
/// which holds for every convex quad: those stay exactly as every other loader splits them.
fn quad_needs_other_diagonal(q: &[Vec2]) -> bool {
    cross(q[0], q[1], q[2]) <= 0.0 || cross(q[0], q[2], q[3]) <= 0.0
}

fn inside_triangle(p: Vec2, a: Vec2, b: Vec2, c: Vec2) -> bool {
    cross(a, b, p) >= 0.0 && cross(b, c, p) >= 0.0 && cross(c, a, p) >= 0.0
}

/// O(n^2) ear clipping: repeatedly cut off a convex corner whose triangle holds no other
/// corner. When no such ear exists (a degenerate or self-intersecting outline), the flattest
/// convex-or-straight corner is cut anyway, so the face is always covered by n - 2 triangles.
fn ear_clip(p: &[Vec2]) -> Vec<[usize; 3]> {
    let mut ring: Vec<usize> = (0..p.len()).collect();
    let mut out = Vec::with_capacity(p.len() - 2);
    let mut start = 0;
    while ring.len() > 3 {
        let n = ring.len();
        let corner = |k: usize| (ring[(k + n - 1) % n], ring[k % n], ring[(k + 1) % n]);
        let is_ear = |k: usize| {
            let (a, b, c) = corner(k);
            cross(p[a], p[b], p[c]) > 0.0
                && ring.iter().all(|&o| {
                    // Corners at the same place as the ear's own (a slit's two sides) never block it.
                    o == a
                        || o == b
                        || o == c
                        || [a, b, c].iter().any(|&e| p[e] == p[o])
                        || !inside_triangle(p[o], p[a], p[b], p[c])
                })
        };
        let found = (0..n).map(|i| (start + i) % n).find(|&k| is_ear(k));
        let k = found.unwrap_or_else(|| {
            // No proper ear: cut the corner that turns least to the right (largest cross).
            (0..n)
                .max_by(|&i, &j| {
                    let (a, b, c) = corner(i);
                    let (d, e, f) = corner(j);
                    cross(p[a], p[b], p[c]).total_cmp(&cross(p[d], p[e], p[f]))
                })
                .unwrap_or(0)
        });
        let (a, b, c) = corner(k);
        out.push([a, b, c]);
        ring.remove(k % n);
        // Resume next to the cut: the neighbours are the corners whose ear status changed.
        start = (k + n - 2) % (n - 1);
    }
    out.push([ring[0], ring[1], ring[2]]);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area(points: &[Vec3], tris: &[[usize; 3]]) -> f32 {
        tris.iter().map(|t| (points[t[1]] - points[t[0]]).cross(points[t[2]] - points[t[0]]).z * 0.5).sum()
    }

    #[test]
    fn convex_quads_are_split_as_every_loader_splits_them() {
        let q = [Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y];
        assert_eq!(triangulate(&q), [[0, 1, 2], [0, 2, 3]]);
    }

    #[test]
    fn a_concave_quad_is_split_along_its_inside_diagonal() {
        // An arrowhead: corner 2 points back in, so diagonal 0-2 lies outside.
        let q = [Vec3::ZERO, Vec3::new(2.0, 1.0, 0.0), Vec3::new(0.5, 1.0, 0.0), Vec3::new(0.0, 2.0, 0.0)];
        let t = triangulate(&q);
        assert_eq!(t.len(), 2);
        let shoelace = newell_normal(&q).z * 0.5;
        assert!((area(&q, &t) - shoelace).abs() < 1e-6, "{t:?}");
        assert!(t.iter().all(|t| area(&q, &[*t]) > 0.0), "{t:?}");
    }

    #[test]
    fn random_and_self_intersecting_outlines_always_get_n_minus_2_valid_triangles() {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 40) as f32 / (1u64 << 24) as f32
        };
        for n in (4..200).step_by(7) {
            let points: Vec<Vec3> = (0..n).map(|_| Vec3::new(next(), next(), next() * 0.1)).collect();
            let t = triangulate(&points);
            assert_eq!(t.len(), n - 2, "{n} corners");
            assert!(t.iter().flatten().all(|&i| i < n));
            // Each corner is used, and no triangle repeats a corner.
            assert!(t.iter().all(|[a, b, c]| a != b && b != c && a != c));
            assert!((0..n).all(|i| t.iter().flatten().any(|&j| j == i)));
        }
    }

    #[test]
    fn a_degenerate_outline_still_gets_n_minus_2_triangles() {
        let line: Vec<Vec3> = (0..6).map(|i| Vec3::new(i as f32, 0.0, 0.0)).collect();
        assert_eq!(triangulate(&line).len(), 4);
        let same = [Vec3::ONE; 5];
        assert_eq!(triangulate(&same).len(), 3);
    }
}
