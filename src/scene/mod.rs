//! Scenes: the transform hierarchy, objects, cameras, lights, behaviours, scripts and the scene
//! file format. No Vulkan.

pub mod animation;
pub mod behaviour;
pub mod camera;
pub mod check;
pub mod clock;
pub mod environment;
pub mod file;
pub mod fuzzing;
pub mod gltf_nodes;
pub mod hierarchy;
pub mod hierarchy_space;
pub mod light;
pub mod model_scene;
pub mod object;
pub mod palette;
pub mod scenario;
#[allow(clippy::module_inception)]
pub mod scene;
pub mod script;
pub mod transform;
pub mod variants;

pub use behaviour::Behaviour;
pub use camera::{Camera, Projection};
pub use check::{check_scene, CheckReport};
pub use environment::{
    AntiAliasing, Background, Environment, Fog, FogMode, HeightFog, PostEffect, Settings, Ssao, Tonemap,
    TonemapOperator,
};
pub use file::{parse_material_str, SceneError};
pub use hierarchy::{Hierarchy, HierarchyError, NodeId};
pub use hierarchy_space::Space;
pub use light::{Light, LightKind, LightType, SoftShadows};
pub use object::{MeshObject, Object, ObjectKind};
pub use scene::{CameraInstance, Draw, LightInstance, Scene};
pub use script::{SceneScript, ScriptRegistry};
pub use transform::{euler_degrees_from_quat, look_rotation, quat_from_euler_degrees, Transform};
pub use variants::{ModelVariants, DEFAULT_VARIANT};
