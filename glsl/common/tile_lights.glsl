// The direct light reaching a surface point from the lights of its screen tile, shadowed: what
// the lighting resolve and the forward pass both add before their indirect light. Include after
// the `frame` uniform (the tile row length is `frame.counts.z`); PIAZZA_LIGHT_KINDS and
// PIAZZA_SHADOWED_KINDS (common/lights.glsl) compile out the kinds a shader never meets.
#ifndef PIAZZA_TILE_LIGHTS_GLSL
#define PIAZZA_TILE_LIGHTS_GLSL
#include "common/pbr.glsl"
#include "common/lights.glsl"
#include "common/shadow.glsl"

layout(set = SET_FRAME, binding = BINDING_LIGHTS, std430) readonly buffer Lights { GpuLight lights[]; };
// Per tile [offset, count] into the light indices that follow (src/render/prep/light_tiles.rs).
layout(set = SET_FRAME, binding = BINDING_LIGHT_TILES, std430) readonly buffer LightTiles { uint light_tiles[]; };

// How much of `light` reaches P (1 lit, 0 in shadow), from its shadow map if it has one. Ng is
// the surface's geometric normal (the receiver plane the shadow lookup compares against, not
// its normal map).
float light_visibility(GpuLight light, vec3 P, vec3 Ng, vec3 L, float view_distance) {
    if (PIAZZA_SHADOWED_KINDS == 0u || light.cone.z < 0.0) {
        return 1.0;
    }
    return light_shadow(light, P, Ng, L, view_distance);
}

// The BRDF-weighted light of every light whose range reaches this fragment's tile (the rest
// would add exactly zero), each times its shadow visibility.
vec3 tile_direct_light(vec3 P, vec3 N, vec3 Ng, vec3 V, vec3 albedo, float roughness, float metallic,
                       float view_distance) {
    vec3 radiance = vec3(0.0);
    uvec2 tile = uvec2(gl_FragCoord.xy) / LIGHT_TILE_SIZE;
    uint tile_index = 2u * (tile.y * frame.counts.z + tile.x);
    uint first = light_tiles[tile_index];
    uint end = first + light_tiles[tile_index + 1u];
    for (uint k = first; PIAZZA_LIGHT_KINDS != 0u && k < end; ++k) {
        uint i = light_tiles[k];
        vec3 L;
        vec3 incoming;
        light_incidence(lights[i], P, L, incoming);
        if (dot(incoming, incoming) <= 0.0 || dot(N, L) <= 0.0) {
            continue;
        }
        float visibility = light_visibility(lights[i], P, Ng, L, view_distance);
        radiance += brdf_lit(N, V, L, albedo, roughness, metallic, incoming) * visibility;
    }
    return radiance;
}
#endif
