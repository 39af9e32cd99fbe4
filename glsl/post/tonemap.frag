#version 460
// Composite and tonemap, in HDR: the sky where depth is empty (cube map, else a vertical
// gradient), fog from depth (linear, exponential, exponential squared; the sky fogged towards
// the horizon), then exposure and the scene's operator into an sRGB target.
#include "common/shared.glsl"
#include "common/tonemap.glsl"

layout(set = SET_FRAME, binding = BINDING_FRAME_UNIFORMS) uniform Frame { FrameUniforms frame; };
layout(set = 1, binding = 0) uniform sampler2D hdr;
layout(set = 1, binding = 1) uniform sampler2D depth_buffer;
layout(set = 1, binding = 2) uniform samplerCube skybox;

layout(location = 0) in vec2 in_uv;
layout(location = 0) out vec4 out_color;

vec3 world_at(vec2 ndc, float depth) {
    vec4 p = frame.inverse_view_proj * vec4(ndc, depth, 1.0);
    return p.xyz / p.w;
}

vec3 sky(vec3 dir) {
    if (frame.post.y != 0u) {
        return texture(skybox, dir).rgb;
    }
    // Zenith at the sky colour, a paler horizon, a darker ground below it.
    vec3 zenith = frame.sky_color.rgb;
    vec3 horizon = mix(zenith, vec3(1.0), 0.35);
    float up = dir.y;
    return up >= 0.0 ? mix(horizon, zenith, sqrt(up)) : mix(horizon, zenith * 0.4, sqrt(-up));
}

float fog_amount(float distance) {
    uint mode = uint(frame.fog_color.w);
    if (mode == FOG_LINEAR) {
        return clamp((distance - frame.fog_params.x) / max(frame.fog_params.y - frame.fog_params.x, 1e-4), 0.0, 1.0);
    }
    if (mode == FOG_EXPONENTIAL) {
        return 1.0 - exp(-frame.fog_params.z * distance);
    }
    if (mode == FOG_EXPONENTIAL_SQUARED) {
        float x = frame.fog_params.z * distance;
        return 1.0 - exp(-x * x);
    }
    return 0.0;
}

void main() {
    vec2 ndc = vec2(in_uv.x * 2.0 - 1.0, 1.0 - in_uv.y * 2.0);
    float depth = texelFetch(depth_buffer, ivec2(gl_FragCoord.xy), 0).r;
    vec3 color;
    bool has_fog = uint(frame.fog_color.w) != FOG_NONE;
    if (depth <= 0.0) {
        // Reverse-Z: nothing drawn. The ray runs from the near plane (depth 1) to the far (0).
        vec3 dir = normalize(world_at(ndc, 0.0) - world_at(ndc, 1.0));
        color = sky(dir);
        if (has_fog) {
            // Geometry at infinity is fully fogged; the sky follows it at the horizon and
            // clears towards the zenith.
            float toward_horizon = 1.0 - smoothstep(0.0, 0.25, max(dir.y, 0.0));
            color = mix(color, frame.fog_color.rgb, toward_horizon);
        }
    } else {
        color = texelFetch(hdr, ivec2(gl_FragCoord.xy), 0).rgb;
        if (has_fog) {
            float distance = length(world_at(ndc, depth) - frame.camera_position.xyz);
            color = mix(color, frame.fog_color.rgb, fog_amount(distance));
        }
    }
    out_color = vec4(tonemap(color * frame.exposure.x, frame.post.x), 1.0);
}
