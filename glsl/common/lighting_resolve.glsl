// Deferred PBR resolve: the lights reaching each screen tile against the G-buffer, then the
// environment (image-based lighting) or, without one, a constant ambient, scaled by screen-space
// and material AO (indirect light only, never direct light), plus emissive, into HDR. Shared by
// lighting.frag (every shadow filter) and lighting_hard.frag (no contact-hardening soft
// shadows: the variant a frame without `soft` lights uses, see render/passes/lighting.rs).
#ifndef PIAZZA_LIGHTING_RESOLVE_GLSL
#define PIAZZA_LIGHTING_RESOLVE_GLSL
#include "common/shared.glsl"

// What the frame has, as specialisation constants (`LightingVariant` in src/render/passes/lighting.rs
// makes one pipeline per set in use), so the code for what it lacks is compiled out: llvmpipe
// runs a branch's body for a group of pixels whenever the code holds it. ANY: every kind, and
// the environment-or-ambient choice read from the frame.
const uint ANY = 0xffffffffu;
// Bits 1 << kind: the kinds of the frame's lights (0-2), and of those with shadows (4-6).
layout(constant_id = 0) const uint SPEC_LIGHT_KINDS = ANY;
// 1: an environment lights the frame (frame.ambient.w > 0), 0: the constant ambient.
layout(constant_id = 1) const uint SPEC_ENVIRONMENT = ANY;
#define PIAZZA_LIGHT_KINDS (SPEC_LIGHT_KINDS & 7u)
#define PIAZZA_SHADOWED_KINDS ((SPEC_LIGHT_KINDS >> 4u) & 7u)
#include "common/ibl.glsl"

layout(set = SET_FRAME, binding = BINDING_FRAME_UNIFORMS) uniform Frame { FrameUniforms frame; };
bool has_environment() {
    return SPEC_ENVIRONMENT == ANY ? frame.ambient.w > 0.0 : SPEC_ENVIRONMENT == 1u;
}
#include "common/tile_lights.glsl"

layout(set = 1, binding = 0) uniform sampler2D gbuffer_albedo_metallic;
layout(set = 1, binding = 1) uniform sampler2D gbuffer_normal_roughness;
layout(set = 1, binding = 2) uniform sampler2D gbuffer_emissive_ao;
layout(set = 1, binding = 3) uniform sampler2D gbuffer_depth;
layout(set = 1, binding = 4) uniform sampler2D screen_ao;
// Bindings 5 and 6 are the shadow maps (common/shadow.glsl); then the environment.
layout(set = 1, binding = 7) uniform samplerCube ibl_prefiltered;
layout(set = 1, binding = 8) uniform samplerCube ibl_irradiance;
layout(set = 1, binding = 9) uniform sampler2D ibl_dfg;

layout(location = 0) in vec2 in_uv;
layout(location = 0) out vec4 out_radiance;
// The depth test runs before the shader (it writes no depth and discards nothing), so the sky's
// pixels are never shaded.
layout(early_fragment_tests) in;

vec3 world_at(ivec2 pixel, float depth) {
    vec2 uv = (vec2(pixel) + 0.5) / vec2(textureSize(gbuffer_depth, 0));
    vec4 world = frame.inverse_view_proj * vec4(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, depth, 1.0);
    return world.xyz / world.w;
}

// The geometric normal from the depth of the neighbours (normal maps would tilt the receiver
// plane the shadow lookup needs): on each axis the neighbour nearer in depth, so silhouettes do
// not bend it; the shading normal where both are off the surface.
vec3 geometric_normal(ivec2 pixel, vec3 P, vec3 N) {
    ivec2 last = textureSize(gbuffer_depth, 0) - 1;
    float d = texelFetch(gbuffer_depth, pixel, 0).r;
    vec3 axis[2];
    for (int a = 0; a < 2; ++a) {
        ivec2 step_a = a == 0 ? ivec2(1, 0) : ivec2(0, 1);
        ivec2 pp = clamp(pixel + step_a, ivec2(0), last);
        ivec2 pm = clamp(pixel - step_a, ivec2(0), last);
        float dp = texelFetch(gbuffer_depth, pp, 0).r;
        float dm = texelFetch(gbuffer_depth, pm, 0).r;
        bool plus = abs(dp - d) <= abs(dm - d);
        axis[a] = plus ? world_at(pp, dp) - P : P - world_at(pm, dm);
        if (min(abs(dp - d), abs(dm - d)) > 0.01 * d || (plus ? pp : pm) == pixel) {
            return N;
        }
    }
    vec3 n = cross(axis[1], axis[0]);
    if (dot(n, n) < 1e-20) {
        return N;
    }
    n = normalize(n);
    return dot(n, N) < 0.0 ? -n : n;
}

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    // Geometry is here: the pass's depth test (src/render/passes/pass.rs, record_fullscreen_on_geometry)
    // rejected the sky's pixels, which stay cleared to 0 (radiance and coverage) for the composite
    // to draw the sky behind whatever the forward pass blends there.
    float depth = texelFetch(gbuffer_depth, pixel, 0).r;
    vec4 albedo_metallic = texelFetch(gbuffer_albedo_metallic, pixel, 0);
    vec4 normal_roughness = texelFetch(gbuffer_normal_roughness, pixel, 0);
    vec4 emissive_ao = texelFetch(gbuffer_emissive_ao, pixel, 0);
    float ssao = texelFetch(screen_ao, pixel, 0).r;
    if (dot(normal_roughness.xyz, normal_roughness.xyz) < 0.25) {
        // Unlit material (zero normal): its colour is in the emissive target.
        out_radiance = vec4(emissive_ao.rgb, 1.0);
        return;
    }

    // World position from depth: NDC y is up (negative-height viewport), uv's origin is top-left.
    vec2 ndc = vec2(in_uv.x * 2.0 - 1.0, 1.0 - in_uv.y * 2.0);
    vec4 world = frame.inverse_view_proj * vec4(ndc, depth, 1.0);
    vec3 P = world.xyz / world.w;
    vec3 N = normalize(normal_roughness.xyz);
    vec3 V = normalize(frame.camera_position.xyz - P);
    vec3 albedo = albedo_metallic.rgb;
    float metallic = albedo_metallic.a;
    float roughness = normal_roughness.a;

    float view_distance = -(frame.view * vec4(P, 1.0)).z;
    vec3 Ng = geometric_normal(pixel, P, N);
    vec3 radiance = tile_direct_light(P, N, Ng, V, albedo, roughness, metallic, view_distance);
    float ao = emissive_ao.a * ssao;
    vec3 indirect;
    if (has_environment()) {
        indirect = ibl_radiance(ibl_prefiltered, ibl_irradiance, ibl_dfg, frame.ambient.w, frame.environment, N, V,
                                albedo, metallic, roughness, ao);
    } else {
        // No environment map: ambient is diffuse plus a specular floor of f0, so metals keep
        // their tint in shadow instead of turning black.
        vec3 f0 = mix(vec3(0.04), albedo, metallic);
        indirect = frame.ambient.rgb * ((1.0 - metallic) * albedo + f0) * emissive_ao.a * ssao;
    }
    out_radiance = vec4(radiance + indirect + emissive_ao.rgb, 1.0);
}
#endif
