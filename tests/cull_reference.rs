//! Frustum culling against a brute-force reference: the exact intersection of the box and the
//! frustum by the separating-axis theorem, in f64. Two convex polyhedra are disjoint exactly
//! when some axis among the face normals of either and the cross products of an edge of one with
//! an edge of the other separates their projections, so the reference has no false answers.
//!
//! The culler may keep boxes the reference rejects (the plane test cannot see separation by an
//! edge-cross axis: boxes beyond a frustum corner) but must never reject one the reference keeps.
//! Run with `--nocapture` to see the false-positive rates.

use glam::{DVec3, Mat4, Vec3};
use piazza::assets::mesh::Aabb;
use piazza::render::cull::{AabbSoa, Frustum};

/// The frustum as a polyhedron: corners unprojected from NDC through the inverse matrix.
struct Reference {
    corners: [DVec3; 8],
    axes: Vec<DVec3>,
    /// Per face: centre, inward unit normal and shortest edge, to place boxes just outside it.
    faces: Vec<(DVec3, DVec3, f64)>,
}

impl Reference {
    fn new(view_projection: &Mat4) -> Reference {
        let inv = view_projection.as_dmat4().inverse();
        // Corner i: bit 0 picks x = +-1, bit 1 y = +-1, bit 2 Vulkan depth 0 or 1.
        let corners: [DVec3; 8] = std::array::from_fn(|i| {
            let bit = |b: usize| (i >> b) & 1 == 1;
            let ndc = DVec3::new(if bit(0) { 1.0 } else { -1.0 }, if bit(1) { 1.0 } else { -1.0 }, bit(2) as u8 as f64);
            inv.project_point3(ndc)
        });
        let centroid = corners.iter().sum::<DVec3>() / 8.0;
        let mut edges = Vec::new();
        for i in 0..8 {
            for b in 0..3 {
                if i & (1 << b) == 0 {
                    edges.push(corners[i | (1 << b)] - corners[i]);
                }
            }
        }
        let mut faces = Vec::new();
        for b in 0..3 {
            for side in [0, 1 << b] {
                let quad: Vec<DVec3> = (0..8).filter(|i| i & (1 << b) == side).map(|i| corners[i]).collect();
                let normal = (quad[1] - quad[0]).cross(quad[2] - quad[0]).normalize();
                let centre = quad.iter().sum::<DVec3>() / 4.0;
                let inward = if normal.dot(centroid - centre) > 0.0 { normal } else { -normal };
                // The diagonals are longer than the edges, so the closest pair is the shortest edge.
                let pairs = (0..4).flat_map(|i| (i + 1..4).map(move |j| (i, j)));
                let shortest = pairs.map(|(i, j)| quad[i].distance(quad[j])).fold(f64::INFINITY, f64::min);
                faces.push((centre, inward, shortest));
            }
        }
        let mut axes = vec![DVec3::X, DVec3::Y, DVec3::Z];
        axes.extend(faces.iter().map(|f| f.1));
        for box_axis in [DVec3::X, DVec3::Y, DVec3::Z] {
            axes.extend(edges.iter().map(|e| box_axis.cross(*e)).filter(|a| a.length_squared() > 1e-18));
        }
        Reference { corners, axes, faces }
    }

    /// Exactly whether the box and the frustum share a point (touching counts).
    fn intersects(&self, b: &Aabb) -> bool {
        let (c, e) = (b.center().as_dvec3(), b.half_extent().as_dvec3());
        self.axes.iter().all(|a| {
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for p in &self.corners {
                lo = lo.min(p.dot(*a));
                hi = hi.max(p.dot(*a));
            }
            let (mid, r) = (c.dot(*a), e.dot(a.abs()));
            !(mid + r < lo || mid - r > hi)
        })
    }
}

/// The seed's test, the known wrong answer: visible if any corner is inside the clip volume.
fn any_corner_inside(vp: &Mat4, b: &Aabb) -> bool {
    (0..8).any(|i| {
        let p = Vec3::select(glam::BVec3::new(i & 1 != 0, i & 2 != 0, i & 4 != 0), b.max, b.min);
        let c = *vp * p.extend(1.0);
        c.x.abs() <= c.w && c.y.abs() <= c.w && c.z >= 0.0 && c.z <= c.w
    })
}

/// SplitMix64: a seeded, deterministic generator without a dependency.
struct Rng(u64);
impl Rng {
    fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
    fn log_range(&mut self, lo: f64, hi: f64) -> f64 {
        (self.range(lo.ln(), hi.ln())).exp()
    }
    fn direction(&mut self) -> DVec3 {
        loop {
            let v = DVec3::new(self.range(-1.0, 1.0), self.range(-1.0, 1.0), self.range(-1.0, 1.0));
            if (1e-3..=1.0).contains(&v.length_squared()) {
                return v.normalize();
            }
        }
    }
}

struct Camera {
    eye: Vec3,
    forward: Vec3,
    near: f32,
    far: f32,
    view_projection: Mat4,
}

/// A random camera: perspective (reverse-Z, finite far) or orthographic (reverse-Z).
fn random_camera(rng: &mut Rng) -> Camera {
    let eye = (DVec3::new(rng.range(-50.0, 50.0), rng.range(-50.0, 50.0), rng.range(-50.0, 50.0))).as_vec3();
    // A quarter look along a world axis, so boxes can be thin along the view axis.
    let axis_aligned = rng.unit() < 0.25;
    let forward = if axis_aligned { -Vec3::Z } else { rng.direction().as_vec3() };
    let up = if axis_aligned {
        Vec3::Y
    } else {
        loop {
            let u = rng.direction().as_vec3();
            if u.cross(forward).length() > 0.1 {
                break u;
            }
        }
    };
    let view = Mat4::look_at_rh(eye, eye + forward, up);
    let near = rng.log_range(0.01, 2.0) as f32;
    let far = near * rng.log_range(10.0, 1e4) as f32;
    let aspect = rng.range(0.5, 2.5) as f32;
    let projection = if rng.unit() < 0.8 {
        Mat4::perspective_rh(rng.range(10.0, 150.0).to_radians() as f32, aspect, far, near)
    } else {
        let h = rng.log_range(0.5, 100.0) as f32;
        Mat4::orthographic_rh(-h * aspect, h * aspect, -h, h, far, near)
    };
    Camera { eye, forward, near, far, view_projection: projection * view }
}

fn cube(centre: Vec3, half: Vec3) -> Aabb {
    Aabb { min: centre - half, max: centre + half }
}

/// Boxes a wrong culler gets wrong, for one camera.
fn adversarial_boxes(cam: &Camera, reference: &Reference, rng: &mut Rng) -> Vec<Aabb> {
    let (eye, fwd) = (cam.eye, cam.forward);
    let mut boxes = Vec::new();
    // Camera inside a box, from smaller than the near distance (truly invisible) to huge.
    for half in [0.3 * cam.near, 2.0 * cam.near, 10.0, 1e4] {
        boxes.push(cube(eye + fwd * 0.1 * cam.near, Vec3::splat(half)));
    }
    // Straddling the near plane, thin and thick.
    let near_point = eye + fwd * cam.near;
    for half in [Vec3::splat(1e-3 * cam.near), Vec3::new(0.01, 0.01, cam.near), Vec3::splat(cam.near * 3.0)] {
        boxes.push(cube(near_point, half));
    }
    // Huge: the bounds of the frustum's corners, and far beyond them.
    let corners = Aabb::from_points(reference.corners.iter().map(|c| c.as_vec3()));
    boxes.push(corners);
    boxes.push(cube(corners.center(), corners.half_extent() * 10.0));
    // Behind the camera, near and far.
    for d in [0.5, 5.0, 500.0] {
        boxes.push(cube(eye - fwd * (d + 1.0), Vec3::splat(d * 0.5)));
    }
    // Thin along the view axis, on it and off to the side: zero width, one far-long segment.
    for side in [0.0, 0.5, 5.0, 50.0] {
        let off = rng.direction().as_vec3().cross(fwd).normalize_or_zero() * side;
        boxes.push(Aabb::from_points([eye + off + fwd * cam.near * 0.5, eye + off + fwd * cam.far * 1.5]));
    }
    // Just outside and just inside each plane, at the middle of its face: a box small against
    // the face, by a margin of 1% of the box plus ~100 f32 ulps of the coordinates.
    for (centre, inward, shortest) in &reference.faces {
        let half = Vec3::splat(0.05 * *shortest as f32);
        let support = half.dot(inward.abs().as_vec3());
        let margin = 0.01 * half.x + 1e-5 * centre.as_vec3().abs().max_element();
        for margin in [margin, -margin] {
            boxes.push(cube(centre.as_vec3() - inward.as_vec3() * (support + margin), half));
        }
    }
    boxes
}

/// A box somewhere around the camera, log-uniform in distance and size, sometimes flat.
fn random_box(cam: &Camera, rng: &mut Rng) -> Aabb {
    let distance = rng.log_range(0.01, cam.far as f64 * 2.0);
    let centre = cam.eye.as_dvec3() + rng.direction() * distance;
    let mut half = DVec3::new(rng.log_range(1e-3, 1.0), rng.log_range(1e-3, 1.0), rng.log_range(1e-3, 1.0))
        * rng.log_range(0.01, cam.far as f64 * 0.3);
    if rng.unit() < 0.1 {
        half[(rng.unit() * 3.0) as usize % 3] = 0.0;
    }
    cube(centre.as_vec3(), half.as_vec3())
}

#[derive(Default, Debug)]
struct Tally {
    boxes: usize,
    visible: usize,
    false_positives: usize,
    seed_false_negatives: usize,
}

/// Checks every box against the reference; returns counts for reporting.
fn check(cam: &Camera, reference: &Reference, boxes: &[Aabb], what: &str, tally: &mut Tally) {
    let frustum = Frustum::from_view_projection(&cam.view_projection);
    let soa: AabbSoa = boxes.iter().copied().collect();
    let mut batch = Vec::new();
    frustum.visible_indices(&soa, &mut batch);
    let mut batch = batch.into_iter().peekable();
    for (i, b) in boxes.iter().enumerate() {
        let (exact, kept) = (reference.intersects(b), frustum.intersects(b));
        assert!(
            !exact || kept,
            "{what} box {i} is visible but culled: {b:?}, view-projection {:?}",
            cam.view_projection
        );
        let in_batch = batch.next_if_eq(&(i as u32)).is_some();
        assert_eq!(in_batch, kept, "{what} box {i}: the batch culler disagrees with the per-box test");
        tally.boxes += 1;
        tally.visible += exact as usize;
        tally.false_positives += (kept && !exact) as usize;
        tally.seed_false_negatives += (exact && !any_corner_inside(&cam.view_projection, b)) as usize;
    }
}

#[test]
fn adversarial_boxes_are_never_culled_while_visible() {
    let mut rng = Rng(0x5EED);
    let mut tally = Tally::default();
    for _ in 0..200 {
        let cam = random_camera(&mut rng);
        let reference = Reference::new(&cam.view_projection);
        let boxes = adversarial_boxes(&cam, &reference, &mut rng);
        check(&cam, &reference, &boxes, "adversarial", &mut tally);
        // Just outside a face, at its middle, one plane separates: the plane test must cull it.
        let frustum = Frustum::from_view_projection(&cam.view_projection);
        let just_outside = &boxes[boxes.len() - 12..];
        for (face, pair) in just_outside.chunks(2).enumerate() {
            assert!(!reference.intersects(&pair[0]) && reference.intersects(&pair[1]), "face {face}");
            assert!(!frustum.intersects(&pair[0]), "face {face}: box just outside is kept: {:?}", pair[0]);
        }
    }
    println!("adversarial: {tally:?}");
    // The seed's corner test misses the camera-inside and straddling boxes; ours must not.
    assert!(tally.seed_false_negatives > 200, "{tally:?}");
}

#[test]
fn random_boxes_and_cameras_have_no_false_negatives() {
    let mut rng = Rng(42);
    let mut tally = Tally::default();
    for _ in 0..300 {
        let cam = random_camera(&mut rng);
        let reference = Reference::new(&cam.view_projection);
        let boxes: Vec<Aabb> = (0..400).map(|_| random_box(&cam, &mut rng)).collect();
        check(&cam, &reference, &boxes, "random", &mut tally);
    }
    let culled_exactly = tally.boxes - tally.visible;
    let rate = tally.false_positives as f64 / culled_exactly as f64;
    println!(
        "random: {} boxes, {} visible, {} false positives ({:.2}% of invisible boxes, {:.2}% of all); \
         seed's corner test misses {} ({:.2}% of visible)",
        tally.boxes,
        tally.visible,
        tally.false_positives,
        100.0 * rate,
        100.0 * tally.false_positives as f64 / tally.boxes as f64,
        tally.seed_false_negatives,
        100.0 * tally.seed_false_negatives as f64 / tally.visible as f64,
    );
    assert!(tally.visible > tally.boxes / 20 && culled_exactly > tally.boxes / 2, "{tally:?}");
    // Corner cases only: a culler that kept everything would fail this.
    assert!(rate < 0.1, "false-positive rate {rate}");
}

#[test]
fn infinite_far_plane_keeps_everything_a_finite_one_keeps() {
    let mut rng = Rng(7);
    for _ in 0..100 {
        let cam = random_camera(&mut rng);
        let fov = rng.range(20.0, 120.0).to_radians() as f32;
        let view = Mat4::look_at_rh(cam.eye, cam.eye + cam.forward, cam.forward.any_orthonormal_vector());
        let infinite =
            Frustum::from_view_projection(&(Mat4::perspective_infinite_reverse_rh(fov, 1.5, cam.near) * view));
        assert!(!infinite.has_far_plane());
        let finite = Camera { view_projection: Mat4::perspective_rh(fov, 1.5, cam.far, cam.near) * view, ..cam };
        let reference = Reference::new(&finite.view_projection);
        for _ in 0..200 {
            let b = random_box(&finite, &mut rng);
            assert!(!reference.intersects(&b) || infinite.intersects(&b), "{b:?}");
        }
    }
}
