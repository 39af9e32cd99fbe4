//! Frustum culling on the CPU: six planes from a view-projection matrix, a per-box test and a
//! branchless batch culler over structure-of-arrays boxes. No Vulkan here.
//!
//! Planes come from the rows of the view-projection matrix (Gribb and Hartmann, "Fast Extraction
//! of Viewing Frustum Planes from the World-View-Projection Matrix", 2001). A world point `p` is
//! inside when its clip position `c = M p` satisfies `-w <= x <= w`, `-w <= y <= w` and Vulkan's
//! `0 <= z <= w`; each inequality is linear in `p`, so each is a plane made of rows of `M`:
//!
//! | plane  | inequality | plane coefficients        |
//! |--------|------------|---------------------------|
//! | left   | `x >= -w`  | `row3 + row0`             |
//! | right  | `x <=  w`  | `row3 - row0`             |
//! | bottom | `y >= -w`  | `row3 + row1`             |
//! | top    | `y <=  w`  | `row3 - row1`             |
//! | near   | `z <=  w`  | `row3 - row2` (reverse-Z: depth 1 at near) |
//! | far    | `z >=  0`  | `row2` alone (reverse-Z: depth 0 at far)   |
//!
//! Two departures from the OpenGL version of the paper: Vulkan's clip depth is 0..1, so the
//! `z >= 0` plane is `row2` alone, not `row3 + row2`; and with reverse-Z (our convention) that
//! plane is the *far* one and `row3 - row2` is the near one. A matrix with ordinary depth gives
//! the same six planes with the names of the last two swapped, so culling is right either way.
//! An infinite far plane (`perspective_infinite_reverse_rh`) makes `row2 = (0, 0, 0, near)`: a
//! "plane" with no normal. It is replaced by one every point passes ([`ALWAYS_INSIDE`]).
//! Orthographic matrices have `row3 = (0, 0, 0, 1)` and the same extraction gives their box.

#![allow(
    clippy::neg_cmp_op_on_partial_ord,
    reason = "`!(d < 0.0)` keeps a box when d is NaN; `d >= 0.0` would cull it (see `Frustum::intersects`)"
)]

use glam::{Mat4, Vec3, Vec4, Vec4Swizzles};

use crate::assets::mesh::Aabb;
use crate::render::scene_input::CameraView;

/// A plane `n . p + d = 0` stored as `(n.x, n.y, n.z, d)` with unit `n` pointing into the
/// frustum, so `n . p + d` is the signed distance of `p` from the plane, positive inside.
pub type Plane = Vec4;

/// Indices into [`Frustum::planes`].
pub const LEFT: usize = 0;
pub const RIGHT: usize = 1;
pub const BOTTOM: usize = 2;
pub const TOP: usize = 3;
pub const NEAR: usize = 4;
pub const FAR: usize = 5;

/// Stands in for a degenerate plane (an infinite far plane): every point is 1 unit inside.
pub const ALWAYS_INSIDE: Plane = Vec4::new(0.0, 0.0, 0.0, 1.0);

/// A raw plane whose normal is this small relative to its offset has gone to infinity (an
/// infinite far plane gives an exact zero; rounding in `P * V` leaves ~1e-10). Treating a very
/// distant finite plane as degenerate only keeps more boxes, so the threshold cannot cull wrongly.
const DEGENERATE_RATIO: f32 = 1e-7;

/// The six planes of a view volume, normalised and pointing inwards.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frustum {
    /// In the order [`LEFT`], [`RIGHT`], [`BOTTOM`], [`TOP`], [`NEAR`], [`FAR`].
    pub planes: [Plane; 6],
}

impl Frustum {
    /// Extracts the planes of `view_projection` (clip from world) by Gribb-Hartmann for Vulkan's
    /// 0..1 clip depth, named for reverse-Z; works for perspective and orthographic matrices.
    pub fn from_view_projection(view_projection: &Mat4) -> Frustum {
        let m = view_projection;
        let (r0, r1, r2, r3) = (m.row(0), m.row(1), m.row(2), m.row(3));
        let raw = [r3 + r0, r3 - r0, r3 + r1, r3 - r1, r3 - r2, r2];
        Frustum { planes: raw.map(normalise_plane) }
    }

    /// The frustum of `camera` drawn at `aspect` (width / height).
    pub fn from_camera(camera: &CameraView, aspect: f32) -> Frustum {
        Frustum::from_view_projection(&camera.view_projection(aspect))
    }

    /// Whether the far plane is real (false for an infinite far plane, which is skipped).
    pub fn has_far_plane(&self) -> bool {
        self.planes[FAR] != ALWAYS_INSIDE
    }

    /// Whether `aabb` may be visible: false only when one plane has the whole box outside, so a
    /// visible box is never rejected. Boxes near a frustum corner that no single plane separates
    /// pass too (the plane test's inherent false positives). Empty boxes are rejected; a box
    /// with infinite or NaN coordinates is kept wherever the arithmetic cannot say "outside".
    pub fn intersects(&self, aabb: &Aabb) -> bool {
        if aabb.is_empty() {
            return false;
        }
        // The p-vertex: the corner furthest along the plane normal. If even it is outside, all
        // eight corners are (Greene 1994; equivalent to Arvo's centre/extent form with |n|).
        self.planes.iter().all(|p| {
            let n = p.xyz();
            let pv = Vec3::select(n.cmpge(Vec3::ZERO), aabb.max, aabb.min);
            !(n.dot(pv) + p.w < 0.0)
        })
    }

    /// Whether a sphere may be visible: its centre is no more than `radius` outside every plane.
    pub fn intersects_sphere(&self, center: Vec3, radius: f32) -> bool {
        self.planes.iter().all(|p| !(p.xyz().dot(center) + p.w < -radius))
    }

    /// Writes into `visible` (cleared first) the index of every box in `boxes` that may be
    /// visible; the same answers as [`Frustum::intersects`], computed without branches per box.
    /// Indices are `u32` (draw indices), so `boxes` holds at most `u32::MAX` boxes.
    pub fn visible_indices(&self, boxes: &AabbSoa, visible: &mut Vec<u32>) {
        visible.clear();
        let n = boxes.len();
        visible.resize(n, 0);
        // The p-vertex picks max or min per axis by the sign of the plane's normal, which is the
        // same for every box: choose the arrays once per plane and the inner loop is pure FMA.
        let sources = self.planes.map(|p| {
            (
                p,
                pick(p.x, &boxes.min_x, &boxes.max_x),
                pick(p.y, &boxes.min_y, &boxes.max_y),
                pick(p.z, &boxes.min_z, &boxes.max_z),
            )
        });
        let mut count = 0;
        let mut inside = [false; CHUNK];
        let mut start = 0;
        while start < n {
            let end = n.min(start + CHUNK);
            let mask = &mut inside[..end - start];
            // Non-empty on every axis, as `!Aabb::is_empty` (NaN bounds count as non-empty).
            for (i, m) in mask.iter_mut().enumerate() {
                let k = start + i;
                *m = !(boxes.min_x[k] > boxes.max_x[k])
                    & !(boxes.min_y[k] > boxes.max_y[k])
                    & !(boxes.min_z[k] > boxes.max_z[k]);
            }
            for (p, xs, ys, zs) in &sources {
                let (xs, ys, zs) = (&xs[start..end], &ys[start..end], &zs[start..end]);
                for (((m, x), y), z) in mask.iter_mut().zip(xs).zip(ys).zip(zs) {
                    *m &= !(p.x * x + p.y * y + p.z * z + p.w < 0.0);
                }
            }
            // Branchless compaction: always write, advance only when visible.
            for (i, &m) in mask.iter().enumerate() {
                visible[count] = (start + i) as u32;
                count += m as usize;
            }
            start = end;
        }
        visible.truncate(count);
    }

    /// Like [`Frustum::visible_indices`] for bounding spheres: cheaper, keeps more.
    pub fn visible_sphere_indices(&self, spheres: &SphereSoa, visible: &mut Vec<u32>) {
        visible.clear();
        let n = spheres.len();
        visible.resize(n, 0);
        let mut count = 0;
        let mut inside = [false; CHUNK];
        let mut start = 0;
        while start < n {
            let end = n.min(start + CHUNK);
            let mask = &mut inside[..end - start];
            mask.fill(true);
            let (xs, ys, zs, rs) =
                (&spheres.x[start..end], &spheres.y[start..end], &spheres.z[start..end], &spheres.radius[start..end]);
            for p in &self.planes {
                for ((((m, x), y), z), r) in mask.iter_mut().zip(xs).zip(ys).zip(zs).zip(rs) {
                    *m &= !(p.x * x + p.y * y + p.z * z + p.w < -r);
                }
            }
            for (i, &m) in mask.iter().enumerate() {
                visible[count] = (start + i) as u32;
                count += m as usize;
            }
            start = end;
        }
        visible.truncate(count);
    }
}

/// The p-vertex coordinate array for a normal component `c`: `hi` (max) when `c >= 0`.
fn pick<'a>(c: f32, lo: &'a [f32], hi: &'a [f32]) -> &'a [f32] {
    if c >= 0.0 {
        hi
    } else {
        lo
    }
}

/// Boxes per batch step: six arrays of 256 floats stay in L1 while the six planes run over them.
const CHUNK: usize = 256;

/// Normalises a raw Gribb-Hartmann plane so `n . p + d` is a distance; a plane without a usable
/// normal (infinite far plane) becomes [`ALWAYS_INSIDE`].
fn normalise_plane(raw: Vec4) -> Plane {
    let len = raw.xyz().length();
    // Written so NaN also lands in the degenerate branch.
    if !(len > raw.w.abs() * DEGENERATE_RATIO) || len == 0.0 {
        return ALWAYS_INSIDE;
    }
    raw / len
}

/// World boxes as structure-of-arrays, the layout [`Frustum::visible_indices`] streams through.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct AabbSoa {
    pub min_x: Vec<f32>,
    pub min_y: Vec<f32>,
    pub min_z: Vec<f32>,
    pub max_x: Vec<f32>,
    pub max_y: Vec<f32>,
    pub max_z: Vec<f32>,
}

impl AabbSoa {
    pub fn with_capacity(n: usize) -> AabbSoa {
        let v = || Vec::with_capacity(n);
        AabbSoa { min_x: v(), min_y: v(), min_z: v(), max_x: v(), max_y: v(), max_z: v() }
    }

    pub fn len(&self) -> usize {
        self.min_x.len()
    }

    pub fn is_empty(&self) -> bool {
        self.min_x.is_empty()
    }

    pub fn clear(&mut self) {
        for v in [&mut self.min_x, &mut self.min_y, &mut self.min_z, &mut self.max_x, &mut self.max_y, &mut self.max_z]
        {
            v.clear();
        }
    }

    pub fn push(&mut self, b: &Aabb) {
        self.min_x.push(b.min.x);
        self.min_y.push(b.min.y);
        self.min_z.push(b.min.z);
        self.max_x.push(b.max.x);
        self.max_y.push(b.max.y);
        self.max_z.push(b.max.z);
    }

    /// Replaces box `i` (ignored beyond the end).
    pub fn set(&mut self, i: usize, b: &Aabb) {
        if i < self.len() {
            (self.min_x[i], self.min_y[i], self.min_z[i]) = (b.min.x, b.min.y, b.min.z);
            (self.max_x[i], self.max_y[i], self.max_z[i]) = (b.max.x, b.max.y, b.max.z);
        }
    }

    pub fn get(&self, i: usize) -> Option<Aabb> {
        let (&x0, &y0, &z0) = (self.min_x.get(i)?, self.min_y.get(i)?, self.min_z.get(i)?);
        let (&x1, &y1, &z1) = (self.max_x.get(i)?, self.max_y.get(i)?, self.max_z.get(i)?);
        Some(Aabb { min: Vec3::new(x0, y0, z0), max: Vec3::new(x1, y1, z1) })
    }
}

impl FromIterator<Aabb> for AabbSoa {
    fn from_iter<I: IntoIterator<Item = Aabb>>(iter: I) -> AabbSoa {
        let mut soa = AabbSoa::default();
        for b in iter {
            soa.push(&b);
        }
        soa
    }
}

/// Bounding spheres as structure-of-arrays (the cheaper, looser alternative to boxes).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SphereSoa {
    pub x: Vec<f32>,
    pub y: Vec<f32>,
    pub z: Vec<f32>,
    pub radius: Vec<f32>,
}

impl SphereSoa {
    pub fn len(&self) -> usize {
        self.x.len()
    }

    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// The sphere through the box's corners (centre, half-diagonal).
    pub fn push_aabb(&mut self, b: &Aabb) {
        let (c, r) = (b.center(), b.half_extent().length());
        self.x.push(c.x);
        self.y.push(c.y);
        self.z.push(c.z);
        self.radius.push(r);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn boxed(min: [f32; 3], max: [f32; 3]) -> Aabb {
        Aabb { min: Vec3::from(min), max: Vec3::from(max) }
    }

    fn close(a: Vec4, b: Vec4) -> bool {
        (a - b).abs().max_element() < 1e-5
    }

    /// Camera at the origin looking down -Z, 90 degrees, square, near 1, far 100, reverse-Z:
    /// the side planes are `x >= z`, `x <= -z`, ... and depth runs from z = -1 to z = -100.
    fn square_frustum() -> Frustum {
        Frustum::from_view_projection(&Mat4::perspective_rh(90f32.to_radians(), 1.0, 100.0, 1.0))
    }

    #[test]
    fn reverse_z_perspective_planes_match_hand_derived_values() {
        let f = square_frustum();
        let s = std::f32::consts::FRAC_1_SQRT_2;
        assert!(close(f.planes[LEFT], Vec4::new(s, 0.0, -s, 0.0)), "{:?}", f.planes[LEFT]);
        assert!(close(f.planes[RIGHT], Vec4::new(-s, 0.0, -s, 0.0)), "{:?}", f.planes[RIGHT]);
        assert!(close(f.planes[BOTTOM], Vec4::new(0.0, s, -s, 0.0)), "{:?}", f.planes[BOTTOM]);
        assert!(close(f.planes[TOP], Vec4::new(0.0, -s, -s, 0.0)), "{:?}", f.planes[TOP]);
        // Reverse-Z: near is row3 - row2 (z <= -1), far is row2 alone (z >= -100).
        assert!(close(f.planes[NEAR], Vec4::new(0.0, 0.0, -1.0, -1.0)), "{:?}", f.planes[NEAR]);
        assert!(close(f.planes[FAR], Vec4::new(0.0, 0.0, 1.0, 100.0)), "{:?}", f.planes[FAR]);
        assert!(f.has_far_plane());
    }

    #[test]
    fn boxes_are_kept_or_culled_by_where_they_lie() {
        let f = square_frustum();
        let cases = [
            ("in front", boxed([-1.0, -1.0, -11.0], [1.0, 1.0, -9.0]), true),
            ("behind the camera", boxed([-1.0, -1.0, 9.0], [1.0, 1.0, 11.0]), false),
            ("beyond far", boxed([-1.0, -1.0, -103.0], [1.0, 1.0, -101.0]), false),
            ("straddling near", boxed([-0.1, -0.1, -2.0], [0.1, 0.1, 2.0]), true),
            ("between camera and near", boxed([-0.1, -0.1, -0.9], [0.1, 0.1, -0.5]), false),
            ("containing the camera", boxed([-5.0, -5.0, -5.0], [5.0, 5.0, 5.0]), true),
            ("containing the frustum", boxed([-1e4, -1e4, -1e4], [1e4, 1e4, 1e4]), true),
            ("left of the left plane", boxed([-30.0, -1.0, -11.0], [-12.0, 1.0, -9.0]), false),
            ("above the top plane", boxed([-1.0, 12.0, -11.0], [1.0, 30.0, -9.0]), false),
            ("a flat sliver on the view axis", boxed([0.0, 0.0, -50.0], [0.0, 0.0, -20.0]), true),
            ("a point inside", boxed([0.5, 0.5, -5.0], [0.5, 0.5, -5.0]), true),
            ("touching the left plane from outside", boxed([-20.0, 0.0, -10.0], [-10.0, 0.0, -10.0]), true),
            ("empty", Aabb::EMPTY, false),
            ("infinite", boxed([f32::NEG_INFINITY; 3], [f32::INFINITY; 3]), true),
        ];
        for (name, b, expected) in cases {
            assert_eq!(f.intersects(&b), expected, "{name}: {b:?}");
        }
    }

    #[test]
    fn box_beyond_a_corner_is_a_known_false_positive() {
        // Outside the far-left edge (x = z = -100) along the bisector of the two outward normals:
        // each plane alone has part of the box inside, yet no point of the box is in the frustum
        // (z >= -100 needs x >= -100, but the box ends at x = -100.85).
        let b = boxed([-102.85, -1.0, -101.77], [-100.85, 1.0, -99.77]);
        assert!(square_frustum().intersects(&b));
    }

    #[test]
    fn infinite_far_plane_is_skipped_and_distant_boxes_kept() {
        let f = Frustum::from_view_projection(&Mat4::perspective_infinite_reverse_rh(1.2, 1.5, 0.1));
        assert!(!f.has_far_plane());
        assert_eq!(f.planes[FAR], ALWAYS_INSIDE);
        assert!(close(f.planes[NEAR], Vec4::new(0.0, 0.0, -1.0, -0.1)), "{:?}", f.planes[NEAR]);
        assert!(f.intersects(&boxed([-1.0, -1.0, -1e7], [1.0, 1.0, -1e7 + 2.0])));
        assert!(!f.intersects(&boxed([-1.0, -1.0, 1.0], [1.0, 1.0, 3.0])));
        // Ordinary-depth infinite projections degenerate in the other slot; culling still works.
        let g = Frustum::from_view_projection(&Mat4::perspective_infinite_rh(1.2, 1.5, 0.1));
        assert_eq!(g.planes[NEAR], ALWAYS_INSIDE);
        assert!(g.intersects(&boxed([-1.0, -1.0, -1e7], [1.0, 1.0, -1e7 + 2.0])));
        assert!(!g.intersects(&boxed([-1.0, -1.0, 1.0], [1.0, 1.0, 3.0])));
        assert!(!g.intersects(&boxed([-1.0, -1.0, -0.09], [1.0, 1.0, -0.05])));
    }

    #[test]
    fn reverse_z_orthographic_planes_bound_its_box() {
        // Reverse-Z: glam's near argument takes the far distance and vice versa.
        let f = Frustum::from_view_projection(&Mat4::orthographic_rh(-2.0, 2.0, -1.0, 1.0, 50.0, 0.5));
        assert!(close(f.planes[LEFT], Vec4::new(1.0, 0.0, 0.0, 2.0)), "{:?}", f.planes[LEFT]);
        assert!(close(f.planes[TOP], Vec4::new(0.0, -1.0, 0.0, 1.0)), "{:?}", f.planes[TOP]);
        assert!(close(f.planes[NEAR], Vec4::new(0.0, 0.0, -1.0, -0.5)), "{:?}", f.planes[NEAR]);
        assert!(close(f.planes[FAR], Vec4::new(0.0, 0.0, 1.0, 50.0)), "{:?}", f.planes[FAR]);
        assert!(f.intersects(&boxed([1.9, 0.9, -49.9], [3.0, 3.0, -49.0])));
        assert!(!f.intersects(&boxed([2.1, 0.0, -10.0], [3.0, 0.5, -9.0])));
    }

    #[test]
    fn camera_transform_moves_the_frustum() {
        let cam = CameraView::look_at(Vec3::new(10.0, 0.0, 0.0), Vec3::new(10.0, 0.0, -1.0), 60.0);
        let f = Frustum::from_camera(&cam, 16.0 / 9.0);
        assert!(f.intersects(&boxed([9.0, -1.0, -21.0], [11.0, 1.0, -19.0])));
        // At z = -20 this camera sees |x - 10| <= 20 tan(30 deg) 16/9 = 20.5; one at the origin
        // looking the same way sees |x| <= 20.5: the box at x = -15 is only in the second.
        let b = boxed([-16.0, -1.0, -21.0], [-14.0, 1.0, -19.0]);
        assert!(!f.intersects(&b));
        let at_origin = CameraView::look_at(Vec3::ZERO, Vec3::new(0.0, 0.0, -1.0), 60.0);
        assert!(Frustum::from_view_projection(&at_origin.view_projection(16.0 / 9.0)).intersects(&b));
    }

    use crate::testing::Lcg;

    fn random_boxes(n: usize, seed: u64) -> Vec<Aabb> {
        let mut rng = Lcg(seed);
        let mut boxes: Vec<Aabb> = (0..n)
            .map(|_| {
                let c = Vec3::new(rng.range(-120.0, 120.0), rng.range(-120.0, 120.0), rng.range(-150.0, 50.0));
                let e = Vec3::new(rng.range(0.0, 20.0), rng.range(0.0, 20.0), rng.range(0.0, 20.0));
                Aabb { min: c - e, max: c + e }
            })
            .collect();
        boxes.extend([Aabb::EMPTY, boxed([f32::NEG_INFINITY; 3], [f32::INFINITY; 3]), boxed([f32::NAN; 3], [0.0; 3])]);
        boxes
    }

    #[test]
    fn batch_culler_agrees_with_per_box_test() {
        let cam = CameraView::look_at(Vec3::new(3.0, 2.0, 5.0), Vec3::new(-4.0, 0.0, -30.0), 70.0);
        for f in [square_frustum(), Frustum::from_view_projection(&cam.view_projection(1.7))] {
            // 1003 boxes: several chunks and a partial one.
            let boxes = random_boxes(1000, 7);
            let soa: AabbSoa = boxes.iter().copied().collect();
            let mut visible = Vec::new();
            f.visible_indices(&soa, &mut visible);
            let expected: Vec<u32> = (0..boxes.len() as u32).filter(|&i| f.intersects(&boxes[i as usize])).collect();
            assert_eq!(visible, expected);
            assert!(!visible.is_empty() && visible.len() < boxes.len() / 2, "{} of {}", visible.len(), boxes.len());
        }
    }

    #[test]
    fn bounding_spheres_keep_every_box_the_box_test_keeps() {
        let f = square_frustum();
        let boxes = random_boxes(2000, 11);
        let finite = &boxes[..2000];
        let mut spheres = SphereSoa::default();
        finite.iter().for_each(|b| spheres.push_aabb(b));
        let mut by_sphere = Vec::new();
        f.visible_sphere_indices(&spheres, &mut by_sphere);
        for (i, b) in finite.iter().enumerate() {
            assert_eq!(f.intersects_sphere(b.center(), b.half_extent().length()), by_sphere.contains(&(i as u32)));
            if f.intersects(b) {
                assert!(by_sphere.contains(&(i as u32)), "box {i} kept by the box test, culled by its sphere");
            }
        }
    }
}
