#version 460
// The first frame's lit mesh pass: world position and normal for forward shading. The deferred
// G-buffer pass replaces it.
#include "common/shared.glsl"

layout(set = SET_FRAME, binding = BINDING_FRAME_UNIFORMS) uniform Frame { FrameUniforms frame; };
layout(push_constant) uniform Push { DrawPush draw; };

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;

layout(location = 0) out vec3 out_world_position;
layout(location = 1) out vec3 out_world_normal;

void main() {
    vec4 world = draw.model * vec4(in_position, 1.0);
    // The inverse transpose keeps normals perpendicular under non-uniform scale.
    mat3 normal_matrix = transpose(inverse(mat3(draw.model)));
    out_world_position = world.xyz;
    out_world_normal = normal_matrix * in_normal;
    gl_Position = frame.view_proj * world;
}
