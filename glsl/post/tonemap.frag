#version 460
// HDR to display: exposure, then ACES (Narkowicz's fit). The output target is sRGB, so the
// hardware encodes on write.
#include "common/shared.glsl"

layout(set = SET_FRAME, binding = BINDING_FRAME_UNIFORMS) uniform Frame { FrameUniforms frame; };
layout(set = 1, binding = 0) uniform sampler2D hdr;

layout(location = 0) in vec2 in_uv;
layout(location = 0) out vec4 out_color;

vec3 aces_fitted(vec3 x) {
    return clamp((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0);
}

void main() {
    vec3 radiance = texture(hdr, in_uv).rgb * frame.exposure.x;
    out_color = vec4(aces_fitted(radiance), 1.0);
}
