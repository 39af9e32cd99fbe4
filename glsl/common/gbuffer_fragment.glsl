// The G-buffer fragment stage, shared by the lit (gbuffer.frag) and unlit (gbuffer_unlit.frag)
// variants: albedo + metallic, world normal + roughness, emissive + material AO. An unlit
// material writes a zero normal, which the lighting pass reads as "emit albedo, add no light".
#ifndef PIAZZA_GBUFFER_FRAGMENT_GLSL
#define PIAZZA_GBUFFER_FRAGMENT_GLSL
#include "common/shared.glsl"

layout(set = SET_MATERIAL, binding = BINDING_MATERIAL) uniform Material { MaterialUniforms material; };
layout(set = SET_MATERIAL, binding = BINDING_ALBEDO_MAP) uniform sampler2D albedo_map;
layout(set = SET_MATERIAL, binding = BINDING_NORMAL_MAP) uniform sampler2D normal_map;
layout(set = SET_MATERIAL, binding = BINDING_ROUGHNESS_MAP) uniform sampler2D roughness_map;
layout(set = SET_MATERIAL, binding = BINDING_METALLIC_MAP) uniform sampler2D metallic_map;
layout(set = SET_MATERIAL, binding = BINDING_AO_MAP) uniform sampler2D ao_map;
layout(set = SET_MATERIAL, binding = BINDING_EMISSIVE_MAP) uniform sampler2D emissive_map;

layout(location = 0) in vec3 in_normal;
layout(location = 1) in vec4 in_tangent;
layout(location = 2) in vec2 in_uv;

layout(location = 0) out vec4 out_albedo_metallic;
layout(location = 1) out vec4 out_normal_roughness;
layout(location = 2) out vec4 out_emissive_ao;

void main() {
    vec4 albedo = material.albedo * texture(albedo_map, in_uv);
    if (material.params.w > 0.0 && albedo.a < material.params.w) {
        discard;
    }
    // Green-up tangent-space normal; the bitangent is cross(N, T) * w (see assets/builtin.rs).
    vec3 N = normalize(in_normal);
    if (!gl_FrontFacing) {
        N = -N; // two-sided materials light their back faces from the back
    }
    vec3 T = in_tangent.xyz - N * dot(N, in_tangent.xyz);
    float t_len = length(T);
    if (t_len > 1e-6) {
        T /= t_len;
        vec3 B = cross(N, T) * (in_tangent.w < 0.0 ? -1.0 : 1.0);
        vec3 m = texture(normal_map, in_uv).xyz * 2.0 - 1.0;
        m.xy *= material.params.z;
        N = normalize(T * m.x + B * m.y + N * max(m.z, 1e-4));
    }
    float roughness = material.params.x * texture(roughness_map, in_uv).r;
    float metallic = material.params.y * texture(metallic_map, in_uv).r;
    vec3 emissive = material.emissive.rgb * texture(emissive_map, in_uv).rgb;
    float ao = texture(ao_map, in_uv).r;
#ifdef UNLIT
    out_albedo_metallic = vec4(albedo.rgb, 0.0);
    out_normal_roughness = vec4(0.0);
    out_emissive_ao = vec4(albedo.rgb + emissive, 1.0);
#else
    out_albedo_metallic = vec4(albedo.rgb, metallic);
    out_normal_roughness = vec4(N, roughness);
    out_emissive_ao = vec4(emissive, ao);
#endif
}
#endif
