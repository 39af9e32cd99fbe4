// Forward shading of blended (glTF BLEND) surfaces, over the lit HDR image, back to front: the
// material read as the G-buffer reads it, lit by the same tiled lights, shadows and environment
// (or ambient) as the lighting pass, written with its coverage for the composite's "over"
// (premultiplied sky).
#ifndef PIAZZA_FORWARD_FRAGMENT_GLSL
#define PIAZZA_FORWARD_FRAGMENT_GLSL
#define SHADOW_SET 2
#include "common/material_sample.glsl"
#include "common/ibl.glsl"

#include "common/tile_lights.glsl"

// After the shadow maps (bindings 5 and 6), the environment, as the lighting pass binds it.
layout(set = SHADOW_SET, binding = 7) uniform samplerCube ibl_prefiltered;
layout(set = SHADOW_SET, binding = 8) uniform samplerCube ibl_irradiance;
layout(set = SHADOW_SET, binding = 9) uniform sampler2D ibl_dfg;

layout(location = 0) out vec4 out_radiance;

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
    vec3 radiance = tile_direct_light(P, N, Ng, V, s.albedo.rgb, s.roughness, s.metallic, view_distance);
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
