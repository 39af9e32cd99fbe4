// Forward shading of blended (glTF BLEND) surfaces, over the lit HDR image, back to front: the
// material read as the G-buffer reads it, lit by the same tiled lights, shadows and environment
// (or ambient) as the lighting pass, written with its coverage for the composite's "over"
// (premultiplied sky).
#ifndef PIAZZA_FORWARD_FRAGMENT_GLSL
#define PIAZZA_FORWARD_FRAGMENT_GLSL
#define SHADOW_SET 2
#include "common/material_sample.glsl"
#include "common/pbr.glsl"
#include "common/lights.glsl"
#include "common/shadow.glsl"
#include "common/ibl.glsl"

layout(set = SET_FRAME, binding = BINDING_FRAME_UNIFORMS) uniform Frame { FrameUniforms frame; };
layout(set = SET_FRAME, binding = BINDING_LIGHTS, std430) readonly buffer Lights { GpuLight lights[]; };
layout(set = SET_FRAME, binding = BINDING_LIGHT_TILES, std430) readonly buffer LightTiles { uint light_tiles[]; };

// After the shadow maps (bindings 5 and 6), the environment, as the lighting pass binds it.
layout(set = SHADOW_SET, binding = 7) uniform samplerCube ibl_prefiltered;
layout(set = SHADOW_SET, binding = 8) uniform samplerCube ibl_irradiance;
layout(set = SHADOW_SET, binding = 9) uniform sampler2D ibl_dfg;

layout(location = 0) out vec4 out_radiance;

// `Ng` is the geometric normal (the shadow lookup's offsets follow the surface, not its normal map).
float light_visibility(GpuLight light, vec3 P, vec3 Ng, vec3 L, float view_distance) {
    if (light.cone.z < 0.0) {
        return 1.0;
    }
    return light_shadow(light, P, Ng, L, view_distance);
}

void main() {
    Surface s = sample_surface();
    vec3 P = in_world_position;
#ifdef UNLIT
    vec3 color = s.albedo.rgb + s.emissive;
#else
    vec3 N = s.normal;
    vec3 V = normalize(frame.camera_position.xyz - P);
    // The triangle's own normal, from screen-space derivatives taken here in uniform control
    // flow (not inside the per-light loop), turned to the side the shading normal is on.
    vec3 Ng = normalize(cross(dFdx(P), dFdy(P)));
    Ng = dot(Ng, N) < 0.0 ? -Ng : Ng;
    float view_distance = -(frame.view * vec4(P, 1.0)).z;
    vec3 radiance = vec3(0.0);
    uvec2 tile = uvec2(gl_FragCoord.xy) / LIGHT_TILE_SIZE;
    uint tile_index = 2u * (tile.y * frame.counts.z + tile.x);
    uint first = light_tiles[tile_index];
    uint end = first + light_tiles[tile_index + 1u];
    for (uint k = first; k < end; ++k) {
        uint i = light_tiles[k];
        vec3 L;
        vec3 incoming;
        light_incidence(lights[i], P, L, incoming);
        if (dot(incoming, incoming) <= 0.0 || dot(N, L) <= 0.0) {
            continue;
        }
        float visibility = light_visibility(lights[i], P, Ng, L, view_distance);
        radiance += brdf_lit(N, V, L, s.albedo.rgb, s.roughness, s.metallic, incoming) * visibility;
    }
    // The lighting pass's environment or ambient (no screen-space AO: it was computed for the
    // opaque surface).
    vec3 indirect;
    if (frame.ambient.w > 0.0) {
        indirect = ibl_radiance(ibl_prefiltered, ibl_irradiance, ibl_dfg, frame.ambient.w, frame.environment, N, V,
                                s.albedo.rgb, s.metallic, s.roughness, s.ao);
    } else {
        vec3 f0 = mix(vec3(0.04), s.albedo.rgb, s.metallic);
        indirect = frame.ambient.rgb * ((1.0 - s.metallic) * s.albedo.rgb + f0) * s.ao;
    }
    vec3 color = radiance + indirect + s.emissive;
#endif
    out_radiance = vec4(color, clamp(s.albedo.a, 0.0, 1.0));
}
#endif
