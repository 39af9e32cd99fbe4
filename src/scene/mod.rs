//! Scenes: the transform hierarchy, objects, cameras, lights and the scene file format. No Vulkan.
