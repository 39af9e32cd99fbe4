//! The transform hierarchy against hand-computed matrices and from-scratch recomputation.

use glam::{Mat4, Quat, Vec3};
use piazza::scene::{quat_from_euler_degrees, Hierarchy, HierarchyError, NodeId, Space, Transform};

/// A small deterministic generator, so property tests are reproducible without a crate.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn f(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * ((self.next() >> 40) as f32 / (1u64 << 24) as f32)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn transform(&mut self, uniform_scale: bool) -> Transform {
        let s = self.f(0.5, 2.0);
        let scale = if uniform_scale { Vec3::splat(s) } else { Vec3::new(s, self.f(0.5, 2.0), -self.f(0.5, 2.0)) };
        Transform {
            position: Vec3::new(self.f(-5.0, 5.0), self.f(-5.0, 5.0), self.f(-5.0, 5.0)),
            rotation: quat_from_euler_degrees(Vec3::new(
                self.f(-180.0, 180.0),
                self.f(-180.0, 180.0),
                self.f(-180.0, 180.0),
            )),
            scale,
        }
    }
}

/// World matrix computed from scratch: the chain of parents multiplied from the root down (the
/// same association order as the cache, so any difference is staleness, not rounding).
fn reference_world(h: &Hierarchy, id: NodeId) -> Mat4 {
    let mut chain = vec![id];
    while let Some(p) = h.parent(*chain.last().unwrap()) {
        chain.push(p);
    }
    chain.iter().rev().fold(Mat4::IDENTITY, |m, &n| m * h.local_matrix(n))
}

fn assert_close(a: Mat4, b: Mat4, what: &str) {
    let scale = 1.0 + b.to_cols_array().iter().fold(0.0f32, |m, x| m.max(x.abs()));
    assert!(a.abs_diff_eq(b, 1e-4 * scale), "{what}:\n{a}\nvs\n{b}");
}

fn t(position: Vec3) -> Transform {
    Transform { position, ..Transform::IDENTITY }
}

#[test]
fn child_world_matches_hand_computed_matrix() {
    let mut h = Hierarchy::new();
    let parent = h
        .add(
            None,
            Transform {
                position: Vec3::new(10.0, 0.0, 0.0),
                rotation: Quat::from_rotation_y(90f32.to_radians()),
                scale: Vec3::splat(2.0),
            },
        )
        .unwrap();
    let child = h.add(Some(parent), t(Vec3::new(1.0, 0.0, 0.0))).unwrap();
    // Local +X under a 90-degree yaw becomes world -Z, doubled by the scale, then offset.
    assert!((h.position(child) - Vec3::new(10.0, 0.0, -2.0)).length() < 1e-5, "{}", h.position(child));
    assert!((h.forward(child) - Vec3::NEG_X).length() < 1e-5);
}

#[test]
fn world_is_parent_times_local_at_every_depth() {
    let mut rng = Rng(0x9e3779b97f4a7c15);
    let mut h = Hierarchy::new();
    let mut ids = vec![h.add(None, rng.transform(false)).unwrap()];
    for _ in 0..200 {
        let parent = if rng.below(5) == 0 { None } else { Some(ids[rng.below(ids.len())]) };
        ids.push(h.add(parent, rng.transform(false)).unwrap());
    }
    for &id in &ids {
        let expected = match h.parent(id) {
            Some(p) => h.world_matrix(p) * h.local_matrix(id),
            None => h.local_matrix(id),
        };
        assert_close(h.world_matrix(id), expected, "world = parent x local");
    }
}

#[test]
fn dirty_flags_never_leave_a_stale_world_matrix() {
    let mut rng = Rng(12345);
    let mut h = Hierarchy::new();
    let mut ids = vec![h.add(None, rng.transform(true)).unwrap()];
    for _ in 0..60 {
        let parent = Some(ids[rng.below(ids.len())]);
        ids.push(h.add(parent, rng.transform(true)).unwrap());
    }
    for step in 0..2000 {
        let id = ids[rng.below(ids.len())];
        match rng.below(6) {
            0 => h.set_local(id, rng.transform(true)).unwrap(),
            1 => h.translate(id, Vec3::new(rng.f(-1.0, 1.0), 0.5, 0.0), Space::Local),
            2 => h.rotate(id, Quat::from_rotation_x(rng.f(-1.0, 1.0)), Space::World),
            3 => {
                let other = ids[rng.below(ids.len())];
                let _ = h.set_parent(id, Some(other), rng.below(2) == 0);
            }
            4 => h.set_position(id, Vec3::new(rng.f(-3.0, 3.0), 1.0, 2.0)),
            _ => {
                // Read a random node in the middle of changes, so caches are partly clean.
                let _ = h.world_matrix(ids[rng.below(ids.len())]);
            }
        }
        if step % 7 == 0 {
            for &n in &ids {
                assert_close(h.world_matrix(n), reference_world(&h, n), "cached world matrix");
            }
        }
    }
}

#[test]
fn reading_clean_world_matrices_recomputes_nothing() {
    let mut h = Hierarchy::new();
    let a = h.add(None, t(Vec3::X)).unwrap();
    let b = h.add(Some(a), t(Vec3::Y)).unwrap();
    let c = h.add(Some(b), t(Vec3::Z)).unwrap();
    let sibling = h.add(None, t(Vec3::ONE)).unwrap();
    for id in [a, b, c, sibling] {
        h.world_matrix(id);
    }
    let before = h.recompute_count();
    h.world_matrix(c);
    assert_eq!(h.recompute_count(), before);
    h.set_local_position(b, Vec3::new(0.0, 5.0, 0.0));
    h.world_matrix(c);
    h.world_matrix(sibling);
    assert_eq!(h.recompute_count(), before + 2, "only b and c were below the change");
}

#[test]
fn moving_a_parent_moves_its_children() {
    let mut h = Hierarchy::new();
    let parent = h.add(None, t(Vec3::ZERO)).unwrap();
    let child = h.add(Some(parent), t(Vec3::new(0.0, 1.0, 0.0))).unwrap();
    let grandchild = h.add(Some(child), t(Vec3::new(0.0, 1.0, 0.0))).unwrap();
    assert_eq!(h.position(grandchild), Vec3::new(0.0, 2.0, 0.0));
    h.set_local_position(parent, Vec3::new(3.0, 0.0, 0.0));
    assert_eq!(h.position(grandchild), Vec3::new(3.0, 2.0, 0.0));
}

#[test]
fn set_parent_keeping_world_leaves_world_matrix_unchanged() {
    let mut rng = Rng(777);
    for _ in 0..200 {
        let mut h = Hierarchy::new();
        // Uniformly scaled parents: the case where keep-world is exact.
        let p = h.add(None, rng.transform(true)).unwrap();
        let q = h.add(Some(p), rng.transform(true)).unwrap();
        let child = h.add(None, rng.transform(false)).unwrap();
        let before = h.world_matrix(child);
        h.set_parent(child, Some(q), true).unwrap();
        assert_close(h.world_matrix(child), before, "after set_parent(keep_world)");
        h.set_parent(child, None, true).unwrap();
        assert_close(h.world_matrix(child), before, "after unparenting");
    }
}

#[test]
fn set_parent_without_keeping_world_keeps_local() {
    let mut h = Hierarchy::new();
    let p = h.add(None, t(Vec3::new(5.0, 0.0, 0.0))).unwrap();
    let c = h.add(None, t(Vec3::new(1.0, 0.0, 0.0))).unwrap();
    h.set_parent(c, Some(p), false).unwrap();
    assert_eq!(h.local(c).position, Vec3::new(1.0, 0.0, 0.0));
    assert_eq!(h.position(c), Vec3::new(6.0, 0.0, 0.0));
    assert_eq!(h.children(p), &[c]);
    assert_eq!(h.roots(), &[p]);
}

#[test]
fn making_a_node_its_own_ancestor_is_an_error() {
    let mut h = Hierarchy::new();
    let a = h.add(None, Transform::IDENTITY).unwrap();
    let b = h.add(Some(a), Transform::IDENTITY).unwrap();
    let c = h.add(Some(b), Transform::IDENTITY).unwrap();
    assert_eq!(h.set_parent(a, Some(c), true), Err(HierarchyError::Cycle { child: 0, parent: 2 }));
    assert_eq!(h.set_parent(a, Some(a), false), Err(HierarchyError::Cycle { child: 0, parent: 0 }));
    assert_eq!(
        h.set_parent(a, Some(c), true).unwrap_err().to_string(),
        "cannot parent node 0 under 2: 2 is 0 or one of its descendants"
    );
    assert_eq!(h.parent(a), None, "a refused re-parent changes nothing");
}

#[test]
fn zero_scale_is_an_error_and_negative_scale_flips_winding() {
    let mut h = Hierarchy::new();
    let a = h.add(None, Transform::IDENTITY).unwrap();
    let err = h.set_local_scale(a, Vec3::new(1.0, 0.0, 1.0)).unwrap_err();
    assert_eq!(err.to_string(), "scale [1, 0, 1] has a zero or non-finite component");
    assert!(h.add(None, Transform { scale: Vec3::ZERO, ..Transform::IDENTITY }).is_err());
    assert!(!h.flips_winding(a));
    h.set_local_scale(a, Vec3::new(-1.0, 1.0, 1.0)).unwrap();
    assert!(h.flips_winding(a));
    let child = h.add(Some(a), Transform { scale: Vec3::new(1.0, -2.0, 1.0), ..Transform::IDENTITY }).unwrap();
    assert!(!h.flips_winding(child), "two mirrors cancel");
}

#[test]
fn world_setters_round_trip_under_rotated_parents() {
    let mut h = Hierarchy::new();
    let p = h
        .add(None, Transform { rotation: Quat::from_rotation_z(0.7), position: Vec3::ONE, scale: Vec3::splat(3.0) })
        .unwrap();
    let c = h.add(Some(p), Transform::IDENTITY).unwrap();
    h.set_position(c, Vec3::new(4.0, -2.0, 7.0));
    assert!((h.position(c) - Vec3::new(4.0, -2.0, 7.0)).length() < 1e-4);
    let q = quat_from_euler_degrees(Vec3::new(10.0, 20.0, 30.0));
    h.set_rotation(c, q);
    assert!(h.rotation(c).dot(q).abs() > 1.0 - 1e-6);
}

#[test]
fn translate_in_local_space_follows_the_nodes_own_axes() {
    let mut h = Hierarchy::new();
    let a =
        h.add(None, Transform { rotation: Quat::from_rotation_y(90f32.to_radians()), ..Transform::IDENTITY }).unwrap();
    h.translate(a, Vec3::NEG_Z, Space::Local);
    assert!((h.position(a) - Vec3::NEG_X).length() < 1e-5, "{}", h.position(a));
    h.translate(a, Vec3::NEG_Z, Space::World);
    assert!((h.position(a) - Vec3::new(-1.0, 0.0, -1.0)).length() < 1e-5);
}

#[test]
fn rotate_in_world_space_turns_about_world_axes() {
    let mut h = Hierarchy::new();
    let a = h.add(None, Transform { rotation: Quat::from_rotation_x(-0.5), ..Transform::IDENTITY }).unwrap();
    let yaw = Quat::from_rotation_y(1.0);
    h.rotate(a, yaw, Space::World);
    assert!(h.rotation(a).dot(yaw * Quat::from_rotation_x(-0.5)).abs() > 1.0 - 1e-6);
    let mut l = Hierarchy::new();
    let b = l.add(None, Transform { rotation: Quat::from_rotation_x(-0.5), ..Transform::IDENTITY }).unwrap();
    l.rotate(b, yaw, Space::Local);
    assert!(l.rotation(b).dot(Quat::from_rotation_x(-0.5) * yaw).abs() > 1.0 - 1e-6);
}

#[test]
fn look_at_points_minus_z_at_the_target_under_a_parent() {
    let mut h = Hierarchy::new();
    let p = h
        .add(
            None,
            Transform {
                rotation: Quat::from_rotation_y(2.0),
                position: Vec3::new(1.0, 2.0, 3.0),
                ..Transform::IDENTITY
            },
        )
        .unwrap();
    let cam = h.add(Some(p), t(Vec3::new(0.0, 1.0, 4.0))).unwrap();
    let target = Vec3::new(-3.0, 0.0, 1.0);
    h.look_at(cam, target, Vec3::Y);
    let expected = (target - h.position(cam)).normalize();
    assert!((h.forward(cam) - expected).length() < 1e-4, "{} vs {expected}", h.forward(cam));
    assert!(h.right(cam).y.abs() < 1e-4, "the horizon stays level");
    h.look_at(cam, h.position(cam) - Vec3::Y * 5.0, Vec3::Y);
    assert!((h.forward(cam) - Vec3::NEG_Y).length() < 1e-4);
    assert!(h.up(cam).is_finite());
}
