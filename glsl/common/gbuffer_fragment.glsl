// The G-buffer fragment stage, shared by the lit (gbuffer.frag) and unlit (gbuffer_unlit.frag)
// variants: albedo + metallic, world normal + roughness, emissive + material AO. An unlit
// material writes a zero normal, which the lighting pass reads as "emit albedo, add no light".
#ifndef PIAZZA_GBUFFER_FRAGMENT_GLSL
#define PIAZZA_GBUFFER_FRAGMENT_GLSL
#include "common/material_sample.glsl"
// `demote`, not `discard`: the shaders target SPIR-V 1.5 (Vulkan 1.2), where `discard` would
// end the invocation (OpKill); a demoted one stays a helper, as `discard` is on SPIR-V 1.6.
#extension GL_EXT_demote_to_helper_invocation : require

layout(location = 0) out vec4 out_albedo_metallic;
layout(location = 1) out vec4 out_normal_roughness;
layout(location = 2) out vec4 out_emissive_ao;
// Screen motion since the frame before, in UV units (where this pixel was: uv - velocity).
layout(location = 3) out vec2 out_velocity;

layout(location = 6) in vec4 in_clip_now;
layout(location = 7) in vec4 in_clip_before;

void main() {
    Surface s = sample_surface();
    if (material.params.w > 0.0 && s.albedo.a < material.params.w) {
        demote;
    }
    // NDC spans 2 per screen, UV 1; NDC +y is up (the viewport's negative height), UV +v down.
    out_velocity = vec2(0.5, -0.5) * (in_clip_now.xy / in_clip_now.w - in_clip_before.xy / in_clip_before.w);
#ifdef UNLIT
    out_albedo_metallic = vec4(s.albedo.rgb, 0.0);
    out_normal_roughness = vec4(0.0);
    out_emissive_ao = vec4(s.albedo.rgb + s.emissive, 1.0);
#else
    out_albedo_metallic = vec4(s.albedo.rgb, s.metallic);
    out_normal_roughness = vec4(s.normal, s.roughness);
    out_emissive_ao = vec4(s.emissive, s.ao);
#endif
}
#endif
