#version 460
// TAA upscaling from a render scale below 1: the neighbourhood read from
// post/taa_neighbourhood.frag's summary. See common/taa_resolve.glsl.
#define TAA_UPSCALE
#include "common/taa_resolve.glsl"
