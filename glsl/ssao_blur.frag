#version 460
// Depth- and normal-aware (bilateral) 5x5 blur of the raw AO, at full resolution: taps across a
// depth step or a crease get no weight, so occlusion does not bleed over silhouettes the way a
// box blur's halos do.
#include "common/shared.glsl"

layout(set = SET_FRAME, binding = BINDING_FRAME_UNIFORMS) uniform Frame { FrameUniforms frame; };
layout(set = 1, binding = 0) uniform sampler2D raw_ao;
layout(set = 1, binding = 1) uniform sampler2D depth_buffer;
layout(set = 1, binding = 2) uniform sampler2D normal_roughness;

layout(push_constant) uniform BlurPush {
    uint scale;      // full-resolution pixels per AO pixel (1 or 2)
} params;

layout(location = 0) out float out_ao;

float view_z(float depth) {
    vec4 v = frame.inverse_projection * vec4(0.0, 0.0, max(depth, 1e-7), 1.0);
    return v.z / v.w;
}

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    ivec2 size = ivec2(frame.viewport.xy);
    ivec2 ao_size = textureSize(raw_ao, 0);
    float depth = texelFetch(depth_buffer, pixel, 0).r;
    if (depth <= 0.0) {
        out_ao = 1.0;
        return;
    }
    float z = view_z(depth);
    vec3 n = texelFetch(normal_roughness, pixel, 0).xyz;
    ivec2 centre = pixel / int(params.scale);
    float sum = 0.0;
    float weight = 0.0;
    for (int dy = -2; dy <= 2; ++dy) {
        for (int dx = -2; dx <= 2; ++dx) {
            ivec2 a = clamp(centre + ivec2(dx, dy), ivec2(0), ao_size - 1);
            ivec2 q = clamp(a * int(params.scale), ivec2(0), size - 1);
            float dq = texelFetch(depth_buffer, q, 0).r;
            if (dq <= 0.0) {
                continue;
            }
            float relative = abs(view_z(dq) - z) / max(abs(z), 1e-3);
            float w_depth = exp(-relative * relative * 2500.0); // ~2% depth difference halves it
            float w_normal = pow(max(dot(n, texelFetch(normal_roughness, q, 0).xyz), 0.0), 8.0);
            float w = w_depth * w_normal;
            sum += texelFetch(raw_ao, a, 0).r * w;
            weight += w;
        }
    }
    out_ao = weight > 1e-4 ? sum / weight : texelFetch(raw_ao, clamp(centre, ivec2(0), ao_size - 1), 0).r;
}
