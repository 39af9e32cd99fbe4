#version 460
// TAA at the native resolution (the render scale is 1): the neighbourhood fetched per pixel.
// See common/taa_resolve.glsl.
#include "common/taa_resolve.glsl"
