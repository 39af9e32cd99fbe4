// Inputs of every LDR post effect: the previous image (sRGB target, so reads are linear), the
// G-buffer depth and normals, and two vec4s of parameters.
#ifndef PIAZZA_POST_GLSL
#define PIAZZA_POST_GLSL

#include "common/shared.glsl"

layout(set = SET_FRAME, binding = BINDING_FRAME_UNIFORMS) uniform Frame { FrameUniforms frame; };
layout(set = 1, binding = 0) uniform sampler2D source;
layout(set = 1, binding = 1) uniform sampler2D depth_buffer;
layout(set = 1, binding = 2) uniform sampler2D normal_roughness;

layout(push_constant) uniform PostPush {
    vec4 params0;
    vec4 params1;
} effect;

layout(location = 0) in vec2 in_uv;
layout(location = 0) out vec4 out_color;

vec3 source_at(ivec2 p) {
    return texelFetch(source, clamp(p, ivec2(0), ivec2(frame.viewport.xy) - 1), 0).rgb;
}

// Perceptual luma (of gamma-encoded values, as FXAA and CAS expect).
float luma(vec3 linear_rgb) {
    return sqrt(dot(linear_rgb, vec3(0.299, 0.587, 0.114)));
}

#endif
