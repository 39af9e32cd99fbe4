#version 460
// Forward pass (blended surfaces) of lit PBR materials.
#include "common/forward_fragment.glsl"
