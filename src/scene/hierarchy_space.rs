//! World-space reads and writes on a [`Hierarchy`], as Unity's Transform offers them: position
//! and rotation in world space, translate and rotate in self or world space, and `look_at`.

use super::hierarchy::{Hierarchy, NodeId};
use super::transform::look_rotation;
use glam::{Quat, Vec3};

/// Which axes a relative move or turn is measured along.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Space {
    /// The node's own axes (rotated, not scaled).
    Local,
    World,
}

impl Hierarchy {
    /// The node's origin in world space.
    pub fn position(&self, id: NodeId) -> Vec3 {
        self.world_matrix(id).w_axis.truncate()
    }

    /// Moves the node so its origin lands on `world` (its children follow).
    pub fn set_position(&mut self, id: NodeId, world: Vec3) {
        let local = match self.parent(id) {
            Some(p) => self.world_matrix(p).inverse().transform_point3(world),
            None => world,
        };
        self.set_local_position(id, local);
    }

    pub fn rotation(&self, id: NodeId) -> Quat {
        self.world_rotation(id)
    }

    /// Sets the world rotation (local = parent's world rotation^-1 x `world`).
    pub fn set_rotation(&mut self, id: NodeId, world: Quat) {
        let local = match self.parent(id) {
            Some(p) => self.world_rotation(p).inverse() * world,
            None => world,
        };
        self.set_local_rotation(id, local);
    }

    /// Where the node's local -Z points in world space (cameras and lights look this way).
    pub fn forward(&self, id: NodeId) -> Vec3 {
        self.world_matrix(id).transform_vector3(Vec3::NEG_Z).normalize_or_zero()
    }

    pub fn up(&self, id: NodeId) -> Vec3 {
        self.world_matrix(id).transform_vector3(Vec3::Y).normalize_or_zero()
    }

    pub fn right(&self, id: NodeId) -> Vec3 {
        self.world_matrix(id).transform_vector3(Vec3::X).normalize_or_zero()
    }

    /// Moves by `delta`, measured along the node's own rotated axes or the world's.
    pub fn translate(&mut self, id: NodeId, delta: Vec3, space: Space) {
        let world_delta = match space {
            Space::Local => self.world_rotation(id) * delta,
            Space::World => delta,
        };
        let p = self.position(id);
        self.set_position(id, p + world_delta);
    }

    /// Turns by `by`, about the node's own axes (applied after its rotation) or the world's.
    pub fn rotate(&mut self, id: NodeId, by: Quat, space: Space) {
        let local = *self.local(id);
        let rotation = match space {
            Space::Local => local.rotation * by,
            Space::World => {
                let world = self.world_rotation(id);
                local.rotation * (world.inverse() * by * world)
            }
        };
        self.set_local_rotation(id, rotation);
    }

    /// Turns the node so its -Z points at `target` (world space) with +Y as close to `up` as
    /// possible; straight up or down gets the pitch-limit answer of
    /// [`look_rotation`](super::transform::look_rotation). A target at the node's own position
    /// leaves it as it is.
    pub fn look_at(&mut self, id: NodeId, target: Vec3, up: Vec3) {
        if let Some(q) = look_rotation(target - self.position(id), up) {
            self.set_rotation(id, q);
        }
    }
}
