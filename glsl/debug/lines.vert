#version 460
// Debug lines in world space (axes, bounds, light gizmos, frusta), nudged towards the camera so
// a line lying on a surface wins the depth test against it.
#include "common/shared.glsl"

layout(set = SET_FRAME, binding = BINDING_FRAME_UNIFORMS) uniform Frame { FrameUniforms frame; };

layout(location = 0) in vec4 in_position;
layout(location = 1) in vec4 in_color;
layout(location = 0) out vec4 out_color;

void main() {
    out_color = in_color;
    gl_Position = frame.view_proj * vec4(in_position.xyz, 1.0);
    // Reverse-Z: nearer is greater; a relative nudge stays small at every distance.
    gl_Position.z *= 1.0005;
}
