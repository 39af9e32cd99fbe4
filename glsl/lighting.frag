#version 460
// The lighting resolve with every shadow filter, contact-hardening soft shadows included.
#include "common/lighting_resolve.glsl"
