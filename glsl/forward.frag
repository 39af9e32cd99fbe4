#version 460
#include "common/shared.glsl"
#include "common/pbr.glsl"

layout(set = SET_FRAME, binding = BINDING_FRAME_UNIFORMS) uniform Frame { FrameUniforms frame; };
layout(push_constant) uniform Push { DrawPush draw; };

layout(location = 0) in vec3 in_world_position;
layout(location = 1) in vec3 in_world_normal;

layout(location = 0) out vec4 out_radiance;

void main() {
    vec3 N = normalize(in_world_normal);
    vec3 V = normalize(frame.camera_position.xyz - in_world_position);
    vec3 albedo = draw.albedo_roughness.rgb;
    vec3 lit = brdf_lit(N, V, frame.sun_direction.xyz, albedo, draw.albedo_roughness.a, draw.metallic.x,
                        frame.sun_radiance.rgb);
    vec3 ambient = frame.ambient.rgb * albedo * (1.0 - draw.metallic.x);
    out_radiance = vec4(lit + ambient, 1.0);
}
