#version 460
// G-buffer fragment stage of unlit materials: albedo and emissive are the final colour.
#define UNLIT
#include "common/gbuffer_fragment.glsl"
