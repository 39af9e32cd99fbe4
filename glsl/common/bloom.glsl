// Inputs of the bloom passes (src/render/passes/bloom.rs): the level to filter (`source`, bilinear,
// clamped at the edges), the image at the output's own size (`detail`: the level being built
// up, or the scene for the final mix), and the parameters.
#ifndef PIAZZA_BLOOM_GLSL
#define PIAZZA_BLOOM_GLSL

layout(set = 0, binding = 0) uniform sampler2D source;
layout(set = 0, binding = 1) uniform sampler2D detail;

layout(push_constant) uniform BloomPush {
    vec4 params0; // xy one texel of `source` in uv, z tent radius in those texels, w Karis (0/1)
    vec4 params1; // x intensity, y 1 / levels (each level's share of the bloom), zw unused
} bloom;

layout(location = 0) in vec2 in_uv;
layout(location = 0) out vec4 out_color;

vec3 tap(vec2 texels) {
    return textureLod(source, in_uv + texels * bloom.params0.xy, 0.0).rgb;
}

// A 3x3 tent (1 2 1 / 2 4 2 / 1 2 1, over 16) of bilinear taps `radius` texels apart: Jimenez's
// upsampling filter, smooth where the level below is blocky.
vec3 tent(float radius) {
    vec3 sum = 4.0 * tap(vec2(0.0));
    sum += 2.0 * (tap(vec2(radius, 0.0)) + tap(vec2(-radius, 0.0)) + tap(vec2(0.0, radius)) + tap(vec2(0.0, -radius)));
    sum += tap(vec2(radius, radius)) + tap(vec2(-radius, radius)) + tap(vec2(radius, -radius)) + tap(vec2(-radius, -radius));
    return sum / 16.0;
}

#endif
