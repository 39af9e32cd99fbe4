#version 460
// Depth- and normal-aware (bilateral) blur of the raw AO over a 4x4 window of AO pixels, the
// size of the 4x4 Bayer pattern that rotates the SSAO kernel: the window holds each of the 16
// rotations once, so the dither cancels exactly (a 5x5 window holds some twice). Taps across a
// depth step or a crease get no weight, so occlusion does not bleed over silhouettes the way a
// box blur's halos do. Each tap is one fetch: ssao.frag wrote (AO, view z, octahedral normal).
#include "common/shared.glsl"

layout(set = SET_FRAME, binding = BINDING_FRAME_UNIFORMS) uniform Frame { FrameUniforms frame; };
layout(set = 1, binding = 0) uniform sampler2D raw_ao;
layout(set = 1, binding = 1) uniform sampler2D depth_buffer;
layout(set = 1, binding = 2) uniform sampler2D normal_roughness;

layout(push_constant) uniform BlurPush {
    uint scale;      // full-resolution pixels per AO pixel (1 or 2)
} params;

layout(location = 0) out float out_ao;
// At full resolution the pass depth-tests against the scene depth (read-only; the shader writes
// no depth and discards nothing), so the test runs before it and the sky's pixels are never
// shaded: they keep the target's clear value, the one written for the sky below.
layout(early_fragment_tests) in;

float view_z(float depth) {
    vec4 v = frame.inverse_projection * vec4(0.0, 0.0, max(depth, 1e-7), 1.0);
    return v.z / v.w;
}

vec3 from_octahedral(vec2 e) {
    vec3 n = vec3(e, 1.0 - abs(e.x) - abs(e.y));
    if (n.z < 0.0) {
        n.xy = (1.0 - abs(n.yx)) * vec2(n.x >= 0.0 ? 1.0 : -1.0, n.y >= 0.0 ? 1.0 : -1.0);
    }
    return normalize(n);
}

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    ivec2 ao_size = textureSize(raw_ao, 0);
    float depth = texelFetch(depth_buffer, pixel, 0).r;
    if (depth <= 0.0) {
        out_ao = 1.0;
        return;
    }
    float z = view_z(depth);
    vec3 n = normalize(mat3(frame.view) * texelFetch(normal_roughness, pixel, 0).xyz);
    ivec2 centre = pixel / int(params.scale);
    float sum = 0.0;
    float weight = 0.0;
    for (int dy = -2; dy <= 1; ++dy) {
        for (int dx = -2; dx <= 1; ++dx) {
            vec4 tap = texelFetch(raw_ao, clamp(centre + ivec2(dx, dy), ivec2(0), ao_size - 1), 0);
            if (tap.y >= 0.0) {
                continue; // no surface there
            }
            // A relative difference, floored far below any view depth (a 0.1 mm model is 1e-4 away).
            float relative = abs(tap.y - z) / max(abs(z), 1e-20);
            float w_depth = exp(-relative * relative * 2500.0); // ~2% depth difference halves it
            float facing = max(dot(n, from_octahedral(tap.zw)), 0.0);
            float facing2 = facing * facing;
            float facing4 = facing2 * facing2;
            float w = w_depth * facing4 * facing4; // pow(facing, 8)
            sum += tap.x * w;
            weight += w;
        }
    }
    out_ao = weight > 1e-4 ? sum / weight : texelFetch(raw_ao, clamp(centre, ivec2(0), ao_size - 1), 0).x;
}
