// Shadow lookups for the lighting pass. Depth formats are not linearly filterable on lavapipe,
// so every map is read with a nearest sampler and PCF is done here: a (2r+1)^2 grid of depth
// compares with tent weights. Receivers are moved along their normal (normal bias, in texels)
// and towards the light (depth bias, scaled by the slope) before the compare. Reverse-Z: a
// receiver is lit when its depth is at least the stored occluder depth.
#ifndef PIAZZA_SHADOW_GLSL
#define PIAZZA_SHADOW_GLSL

#include "common/shared.glsl"

layout(set = SET_FRAME, binding = BINDING_SHADOW_VIEWS, std430) readonly buffer ShadowViews { ShadowView shadow_views[]; };
// The lighting pass reads the maps from its set 1; the forward pass defines SHADOW_SET 2 (its set
// 1 is the material's).
#ifndef SHADOW_SET
#define SHADOW_SET 1
#endif
layout(set = SHADOW_SET, binding = 5) uniform sampler2DArray shadow_maps;
layout(set = SHADOW_SET, binding = 6) uniform samplerCubeArray shadow_cubes;

const float POINT_NEAR = 0.05; // mirrors render/shadow/views.rs

// Offsets a receiver against acne: along the normal by `normal_texels` texels of `texel_world`
// size, and towards the light by `depth_bias`, more at grazing angles (slope-scaled).
vec3 biased_position(vec3 P, vec3 N, vec3 L, GpuLight light, float texel_world) {
    float NoL = clamp(dot(N, L), 0.05, 1.0);
    float slope = min(sqrt(1.0 - NoL * NoL) / NoL, 10.0);
    return P + N * light.shadow.y * texel_world * (1.0 - NoL * 0.5) + L * light.shadow.x * (1.0 + slope);
}

float pcf_2d(vec3 world, uint view_index, int radius) {
    ShadowView view = shadow_views[view_index];
    vec4 clip = view.view_proj * vec4(world, 1.0);
    vec3 ndc = clip.xyz / clip.w;
    vec2 uv = vec2(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5); // rendered with the negative viewport
    if (any(lessThan(uv, vec2(0.0))) || any(greaterThan(uv, vec2(1.0))) || ndc.z > 1.0 || ndc.z < 0.0) {
        return 1.0; // outside the map: nothing there casts
    }
    vec2 texel = 1.0 / vec2(textureSize(shadow_maps, 0).xy);
    float lit = 0.0;
    float total = 0.0;
    for (int y = -radius; y <= radius; ++y) {
        for (int x = -radius; x <= radius; ++x) {
            float w = float(radius + 1 - abs(x)) * float(radius + 1 - abs(y)); // tent
            float stored = texture(shadow_maps, vec3(uv + vec2(x, y) * texel, view.params.z)).r;
            lit += w * (ndc.z >= stored ? 1.0 : 0.0);
            total += w;
        }
    }
    return lit / total;
}

// Directional light: the cascade holding the point by camera distance, blended with the next
// over the last tenth of its range so seams do not show.
float directional_visibility(GpuLight light, vec3 P, vec3 N, vec3 L, float view_distance, int radius) {
    uint first = uint(light.cone.z);
    uint count = uint(light.cone.w);
    for (uint c = 0u; c < count; ++c) {
        ShadowView view = shadow_views[first + c];
        if (view_distance > view.params.y && c + 1u < count) {
            continue;
        }
        float v = pcf_2d(biased_position(P, N, L, light, view.params.x), first + c, radius);
        float start = c == 0u ? 0.0 : shadow_views[first + c - 1u].params.y;
        float band = (view.params.y - start) * 0.1;
        float t = clamp((view_distance - (view.params.y - band)) / max(band, 1e-4), 0.0, 1.0);
        if (t > 0.0 && c + 1u < count) {
            ShadowView next = shadow_views[first + c + 1u];
            float vn = pcf_2d(biased_position(P, N, L, light, next.params.x), first + c + 1u, radius);
            v = mix(v, vn, t);
        }
        return view_distance > view.params.y ? 1.0 : v; // beyond the last cascade: unshadowed
    }
    return 1.0;
}

float spot_visibility(GpuLight light, vec3 P, vec3 N, vec3 L, int radius) {
    uint index = uint(light.cone.z);
    ShadowView view = shadow_views[index];
    // A texel's world size grows with distance from the light.
    float distance = length(light.position_range.xyz - P);
    float texel_world = view.params.x * distance;
    return pcf_2d(biased_position(P, N, L, light, texel_world), index, radius);
}

float point_visibility(GpuLight light, vec3 P, vec3 N, vec3 L, int radius) {
    float range = max(light.position_range.w, 0.1);
    float size = float(textureSize(shadow_cubes, 0).x);
    float distance = length(P - light.position_range.xyz);
    // One texel of a 90-degree face at this distance.
    float texel_world = 2.0 * distance / size;
    vec3 world = biased_position(P, N, L, light, texel_world);
    vec3 d = world - light.position_range.xyz;
    vec3 a = abs(d);
    float major = max(a.x, max(a.y, a.z));
    float ref = POINT_NEAR * (range - major) / ((range - POINT_NEAR) * major);
    // Taps spread over the two axes across the direction, one texel apart.
    vec3 dir = d / major;
    vec3 t = abs(dir.y) < 0.99 ? normalize(cross(dir, vec3(0.0, 1.0, 0.0))) : vec3(1.0, 0.0, 0.0);
    vec3 b = cross(dir, t);
    float step_size = 2.0 / size;
    float lit = 0.0;
    float total = 0.0;
    for (int y = -radius; y <= radius; ++y) {
        for (int x = -radius; x <= radius; ++x) {
            float w = float(radius + 1 - abs(x)) * float(radius + 1 - abs(y));
            vec3 sample_dir = dir + (t * float(x) + b * float(y)) * step_size;
            float stored = texture(shadow_cubes, vec4(sample_dir, light.cone.z)).r;
            lit += w * (ref >= stored ? 1.0 : 0.0);
            total += w;
        }
    }
    return lit / total;
}

#endif
