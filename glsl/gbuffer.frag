#version 460
// G-buffer fragment stage of lit (PBR) materials.
#include "common/gbuffer_fragment.glsl"
