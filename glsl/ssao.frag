#version 460
// Screen-space ambient occlusion: hemisphere samples around the G-buffer normal in view space,
// rotated per pixel by a 4x4 ordered-dither (Bayer) pattern, with a range check so distant
// geometry does not occlude. Runs at full or half resolution; ssao_blur.frag denoises it from
// what this pass writes beside the AO: the pixel's view-space z and octahedral view normal, so
// each blur tap is one fetch instead of three (AO, depth, normal).
#include "common/shared.glsl"

layout(set = SET_FRAME, binding = BINDING_FRAME_UNIFORMS) uniform Frame { FrameUniforms frame; };
layout(set = 1, binding = 0) uniform sampler2D depth_buffer;
layout(set = 1, binding = 1) uniform sampler2D normal_roughness;
layout(set = 1, binding = 2) uniform Kernel { vec4 samples[64]; } kernel;

layout(push_constant) uniform SsaoPush {
    uint sample_count;
    float radius;
    float bias;
    uint scale;       // full-resolution pixels per AO pixel (1 or 2)
} params;

// (AO, view-space z, octahedral view-space normal); z = 0 marks no surface (sky, unlit).
layout(location = 0) out vec4 out_ao;
// At full resolution the pass depth-tests against the scene depth (read-only; the shader writes
// no depth and discards nothing), so the test runs before it and the sky's pixels are never
// shaded: they keep the target's clear value, the one written for the sky below.
layout(early_fragment_tests) in;

const float BAYER4[16] = float[](0, 8, 2, 10, 12, 4, 14, 6, 3, 11, 1, 9, 15, 7, 13, 5);

// The octahedral encoding of a unit vector in [-1, 1]^2 (Cigolle et al. 2014).
vec2 octahedral(vec3 n) {
    n /= abs(n.x) + abs(n.y) + abs(n.z);
    vec2 folded = (1.0 - abs(n.yx)) * vec2(n.x >= 0.0 ? 1.0 : -1.0, n.y >= 0.0 ? 1.0 : -1.0);
    return n.z >= 0.0 ? n.xy : folded;
}

// View-space z at a reverse-Z depth: the projection's depth rows do not involve x and y.
float view_z(float depth) {
    vec4 v = frame.inverse_projection * vec4(0.0, 0.0, depth, 1.0);
    return v.z / v.w;
}

vec3 view_position(ivec2 pixel, float depth) {
    vec2 uv = (vec2(pixel) + 0.5) * frame.viewport.zw;
    vec4 v = frame.inverse_projection * vec4(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, depth, 1.0);
    return v.xyz / v.w;
}

void main() {
    ivec2 ao_pixel = ivec2(gl_FragCoord.xy);
    ivec2 pixel = ao_pixel * int(params.scale);
    float depth = texelFetch(depth_buffer, pixel, 0).r;
    vec3 world_normal = texelFetch(normal_roughness, pixel, 0).xyz;
    if (depth <= 0.0 || dot(world_normal, world_normal) < 0.25) {
        out_ao = vec4(1.0, 0.0, 0.0, 0.0); // sky, or an unlit material
        return;
    }
    vec3 P = view_position(pixel, depth);
    vec3 N = normalize(mat3(frame.view) * world_normal);
    // The dither picks the kernel's rotation about the normal: 16 angles over a 4x4 tile.
    float angle = BAYER4[(ao_pixel.y & 3) * 4 + (ao_pixel.x & 3)] / 16.0 * 6.28318530718;
    vec3 r = vec3(cos(angle), sin(angle), 0.0);
    vec3 T = normalize(abs(dot(r, N)) > 0.99 ? cross(N, vec3(0.0, 0.0, 1.0)) : r - N * dot(r, N));
    mat3 tbn = mat3(T, cross(N, T), N);
    ivec2 size = ivec2(frame.viewport.xy);
    float occlusion = 0.0;
    uint n = min(params.sample_count, 64u);
    for (uint i = 0u; i < n; ++i) {
        vec3 s = P + tbn * kernel.samples[i].xyz * params.radius;
        vec4 clip = frame.projection * vec4(s, 1.0);
        vec2 ndc = clip.xy / clip.w;
        ivec2 q = ivec2(vec2(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5) * frame.viewport.xy);
        if (any(lessThan(q, ivec2(0))) || any(greaterThanEqual(q, size))) {
            continue;
        }
        float scene_depth = texelFetch(depth_buffer, q, 0).r;
        if (scene_depth <= 0.0) {
            continue; // sky never occludes
        }
        float scene_z = view_z(scene_depth);
        // View space looks down -Z: a surface in front of the sample has the larger z.
        float range = smoothstep(0.0, 1.0, params.radius / abs(P.z - scene_z));
        occlusion += (scene_z >= s.z + params.bias ? 1.0 : 0.0) * range;
    }
    out_ao = vec4(1.0 - occlusion / float(max(n, 1u)), P.z, octahedral(N));
}
