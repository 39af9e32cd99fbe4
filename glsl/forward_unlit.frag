#version 460
// Forward pass for blended unlit materials: albedo and emissive are the colour.
#define UNLIT
#include "common/forward_fragment.glsl"
