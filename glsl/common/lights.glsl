// Punctual lights: inverse-square falloff windowed to zero at the range, spot cones between the
// inner and outer half-angles (Filament's forms: "Physically Based Rendering in Filament", 5.2).
#ifndef PIAZZA_LIGHTS_GLSL
#define PIAZZA_LIGHTS_GLSL

#include "common/shared.glsl"

// The light kinds a shader can meet, as bits 1 << kind: every light's kind (PIAZZA_LIGHT_KINDS)
// and the kinds of the lights with shadow maps (PIAZZA_SHADOWED_KINDS). lighting_resolve.glsl
// defines them as specialisation constants from the frame's lights (src/render/passes/lighting.rs), so
// the code for a kind the frame lacks is compiled out: llvmpipe runs a branch's body for a group
// of pixels whenever the code holds it, taken or not. Every kind when the includer says nothing.
#ifndef PIAZZA_LIGHT_KINDS
#define PIAZZA_LIGHT_KINDS 0xffffffffu
#endif
#ifndef PIAZZA_SHADOWED_KINDS
#define PIAZZA_SHADOWED_KINDS 0xffffffffu
#endif

// Whether a light of kind `kind` is of kind `k`, given the kinds it can be (`kinds`, bits): a
// constant where `kinds` is one (false when k is not among them, true when it is the only one).
bool light_kind_is(uint kinds, uint kind, uint k) {
    uint bit = 1u << k;
    if ((kinds & bit) == 0u) {
        return false;
    }
    if ((kinds & 7u) == bit) {
        return true;
    }
    return kind == k;
}

// saturate(1 - (d/r)^4)^2 / max(d^2, e^2): physically 1/d^2, reaching exactly zero at r. The
// floor e is Filament's centimetre for ranges of a unit and more, and a hundredth of the range
// below, so a light in a model a few millimetres across is not held at a centimetre's strength.
float distance_attenuation(float distance_squared, float range) {
    float ratio = distance_squared / (range * range);
    float window = clamp(1.0 - ratio * ratio, 0.0, 1.0);
    return window * window / max(distance_squared, 1e-4 * min(range * range, 1.0));
}

float spot_attenuation(vec3 to_surface, vec3 axis, float cos_inner, float cos_outer) {
    float cos_angle = dot(to_surface, axis);
    float t = clamp((cos_angle - cos_outer) / max(cos_inner - cos_outer, 1e-4), 0.0, 1.0);
    return t * t;
}

// Direction towards the light (L) and the radiance arriving at `world_position`.
void light_incidence(GpuLight light, vec3 world_position, out vec3 L, out vec3 radiance) {
    uint kind = uint(light.direction_kind.w);
    vec3 axis = light.direction_kind.xyz;
    if (light_kind_is(PIAZZA_LIGHT_KINDS, kind, LIGHT_DIRECTIONAL)) {
        L = -axis;
        radiance = light.radiance.rgb;
        return;
    }
    vec3 to_light = light.position_range.xyz - world_position;
    float d2 = dot(to_light, to_light);
    L = to_light * inversesqrt(max(d2, 1e-8));
    float attenuation = distance_attenuation(d2, light.position_range.w);
    if (light_kind_is(PIAZZA_LIGHT_KINDS, kind, LIGHT_SPOT)) {
        attenuation *= spot_attenuation(-L, axis, light.cone.x, light.cone.y);
    }
    radiance = light.radiance.rgb * attenuation;
}

#endif
