//! The transform hierarchy: nodes in an arena, addressed by [`NodeId`], with cached local and
//! world matrices that are recomputed only when something above them changed.
//!
//! Invariant behind the dirty flags: a dirty node's descendants are all dirty. Marking therefore
//! stops at a node that is already dirty, and cleaning a node never needs to look down.
//!
//! Every change bumps the hierarchy's revision and stamps the nodes it marks with it, so a
//! reader that read every world matrix it cares about at revision `r` learns which of them
//! moved since with [`Hierarchy::moved_since`] (a node whose marking stopped early was already
//! dirty, so it was marked after that read, with a later stamp).

use super::transform::{is_degenerate_scale, Transform};
use glam::{Mat4, Quat, Vec3};
use std::cell::Cell;

/// A node of a [`Hierarchy`] (an index into its arena).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct NodeId(pub u32);

impl NodeId {
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// What a hierarchy operation refused to do.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HierarchyError {
    #[error("cannot parent node {child} under {parent}: {parent} is {child} or one of its descendants")]
    Cycle { child: u32, parent: u32 },
    #[error("scale {0} has a zero or non-finite component")]
    ZeroScale(Vec3),
    #[error("no node {0}")]
    NoSuchNode(u32),
}

struct Node {
    parent: Option<NodeId>,
    children: Vec<NodeId>,
    local: Transform,
    world: Cell<Mat4>,
    /// Product of the local rotations from the root down (Unity's `Transform.rotation`).
    world_rotation: Cell<Quat>,
    dirty: Cell<bool>,
    /// The revision of the last change that moved this node (its own or an ancestor's).
    moved_at: u64,
}

/// Nodes with parents, children and local transforms. No `Rc`: ids index an arena, so cycles
/// are a checked error rather than a leak.
#[derive(Default)]
pub struct Hierarchy {
    nodes: Vec<Node>,
    roots: Vec<NodeId>,
    recomputed: Cell<u64>,
    /// Bumped by every change to a transform or a parent.
    revision: u64,
}

impl Hierarchy {
    pub fn new() -> Hierarchy {
        Hierarchy::default()
    }

    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// Adds a node under `parent` (or as a root) with `local` relative to it.
    pub fn add(&mut self, parent: Option<NodeId>, local: Transform) -> Result<NodeId, HierarchyError> {
        if is_degenerate_scale(local.scale) {
            return Err(HierarchyError::ZeroScale(local.scale));
        }
        if let Some(p) = parent {
            self.check(p)?;
        }
        let id = NodeId(self.nodes.len() as u32);
        self.nodes.push(Node {
            parent,
            children: Vec::new(),
            local,
            world: Cell::new(Mat4::IDENTITY),
            world_rotation: Cell::new(Quat::IDENTITY),
            dirty: Cell::new(true),
            moved_at: self.revision + 1,
        });
        self.revision += 1;
        match parent {
            Some(p) => self.nodes[p.index()].children.push(id),
            None => self.roots.push(id),
        }
        Ok(id)
    }

    pub fn contains(&self, id: NodeId) -> bool {
        id.index() < self.nodes.len()
    }

    fn check(&self, id: NodeId) -> Result<(), HierarchyError> {
        if self.contains(id) {
            Ok(())
        } else {
            Err(HierarchyError::NoSuchNode(id.0))
        }
    }

    pub fn ids(&self) -> impl Iterator<Item = NodeId> {
        (0..self.nodes.len() as u32).map(NodeId)
    }

    pub fn roots(&self) -> &[NodeId] {
        &self.roots
    }

    pub fn parent(&self, id: NodeId) -> Option<NodeId> {
        self.nodes[id.index()].parent
    }

    pub fn children(&self, id: NodeId) -> &[NodeId] {
        &self.nodes[id.index()].children
    }

    /// Whether `ancestor` is `id` or above it.
    pub fn is_ancestor_or_self(&self, ancestor: NodeId, id: NodeId) -> bool {
        let mut cur = Some(id);
        while let Some(c) = cur {
            if c == ancestor {
                return true;
            }
            cur = self.parent(c);
        }
        false
    }

    /// How many world matrices have been recomputed so far (for tests of the dirty flags).
    pub fn recompute_count(&self) -> u64 {
        self.recomputed.get()
    }

    pub fn local(&self, id: NodeId) -> &Transform {
        &self.nodes[id.index()].local
    }

    /// Replaces the local transform. Zero or non-finite scale is refused.
    pub fn set_local(&mut self, id: NodeId, local: Transform) -> Result<(), HierarchyError> {
        if is_degenerate_scale(local.scale) {
            return Err(HierarchyError::ZeroScale(local.scale));
        }
        self.nodes[id.index()].local = local;
        self.mark_dirty(id);
        Ok(())
    }

    pub fn set_local_position(&mut self, id: NodeId, position: Vec3) {
        self.nodes[id.index()].local.position = position;
        self.mark_dirty(id);
    }

    pub fn set_local_rotation(&mut self, id: NodeId, rotation: Quat) {
        self.nodes[id.index()].local.rotation = rotation.normalize();
        self.mark_dirty(id);
    }

    /// Negative components are allowed (they mirror, flipping the triangle winding); zero is not.
    pub fn set_local_scale(&mut self, id: NodeId, scale: Vec3) -> Result<(), HierarchyError> {
        if is_degenerate_scale(scale) {
            return Err(HierarchyError::ZeroScale(scale));
        }
        self.nodes[id.index()].local.scale = scale;
        self.mark_dirty(id);
        Ok(())
    }

    pub fn local_matrix(&self, id: NodeId) -> Mat4 {
        self.nodes[id.index()].local.matrix()
    }

    /// World from local: the parent's world matrix times this node's local matrix, cached.
    pub fn world_matrix(&self, id: NodeId) -> Mat4 {
        self.clean(id);
        self.nodes[id.index()].world.get()
    }

    /// The world rotation: the product of local rotations from the root (as Unity defines it,
    /// ignoring any shear a non-uniformly scaled parent adds to the world matrix).
    pub fn world_rotation(&self, id: NodeId) -> Quat {
        self.clean(id);
        self.nodes[id.index()].world_rotation.get()
    }

    /// Whether the world matrix mirrors (an odd number of negative scales), so front faces wind
    /// clockwise and the renderer must flip its cull mode.
    pub fn flips_winding(&self, id: NodeId) -> bool {
        self.world_matrix(id).determinant() < 0.0
    }

    /// The revision of the last change (0: none since creation of an empty hierarchy).
    pub fn revision(&self) -> u64 {
        self.revision
    }

    /// Whether `id`'s world matrix may have changed since revision `since`, for a reader that
    /// read it (or never needed it) at that revision. Unknown ids count as moved.
    pub fn moved_since(&self, id: NodeId, since: u64) -> bool {
        self.nodes.get(id.index()).is_none_or(|n| n.moved_at > since)
    }

    fn mark_dirty(&mut self, id: NodeId) {
        self.revision += 1;
        let mut stack = vec![id];
        while let Some(n) = stack.pop() {
            let node = &mut self.nodes[n.index()];
            if node.dirty.replace(true) && n != id {
                continue; // already dirty, so is everything below it (stamped when marked)
            }
            node.moved_at = self.revision;
            stack.extend_from_slice(&node.children);
        }
    }

    /// Recomputes the world matrices of `id` and its dirty ancestors, top down.
    fn clean(&self, id: NodeId) {
        let mut chain = Vec::new();
        let mut cur = Some(id);
        while let Some(c) = cur {
            let node = &self.nodes[c.index()];
            if !node.dirty.get() {
                break;
            }
            chain.push(c);
            cur = node.parent;
        }
        for &c in chain.iter().rev() {
            let node = &self.nodes[c.index()];
            let (parent_world, parent_rot) = match node.parent {
                Some(p) => (self.nodes[p.index()].world.get(), self.nodes[p.index()].world_rotation.get()),
                None => (Mat4::IDENTITY, Quat::IDENTITY),
            };
            node.world.set(parent_world * node.local.matrix());
            node.world_rotation.set((parent_rot * node.local.rotation).normalize());
            node.dirty.set(false);
            self.recomputed.set(self.recomputed.get() + 1);
        }
    }

    /// Moves `child` under `parent` (or to the roots). With `keep_world` its local transform is
    /// recomputed so its world matrix stays the same; that is exact unless the new parent is
    /// non-uniformly scaled and rotated relative to the child, where the world matrix would need
    /// shear, which a position/rotation/scale cannot hold (the shear is dropped). Without
    /// `keep_world` the local transform is kept and the object moves with its new parent.
    pub fn set_parent(
        &mut self,
        child: NodeId,
        parent: Option<NodeId>,
        keep_world: bool,
    ) -> Result<(), HierarchyError> {
        self.check(child)?;
        if let Some(p) = parent {
            self.check(p)?;
            if self.is_ancestor_or_self(child, p) {
                return Err(HierarchyError::Cycle { child: child.0, parent: p.0 });
            }
        }
        let world = self.world_matrix(child);
        let old = self.nodes[child.index()].parent;
        match old {
            Some(o) => self.nodes[o.index()].children.retain(|&c| c != child),
            None => self.roots.retain(|&c| c != child),
        }
        match parent {
            Some(p) => self.nodes[p.index()].children.push(child),
            None => self.roots.push(child),
        }
        self.nodes[child.index()].parent = parent;
        if keep_world {
            let parent_world = parent.map_or(Mat4::IDENTITY, |p| self.world_matrix(p));
            let local = Transform::from_matrix(&(parent_world.inverse() * world));
            self.nodes[child.index()].local = local;
        }
        self.mark_dirty(child);
        Ok(())
    }
}
