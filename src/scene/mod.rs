//! Scenes: the transform hierarchy, objects, cameras, lights and the scene file format. No Vulkan.

pub mod hierarchy;
pub mod hierarchy_space;
pub mod transform;

pub use hierarchy::{Hierarchy, HierarchyError, NodeId};
pub use hierarchy_space::Space;
pub use transform::{euler_degrees_from_quat, look_rotation, quat_from_euler_degrees, Transform};

pub mod file;
pub use file::SceneError;
