#version 460
// Wireframe over the shaded image: the object's triangles (polygon-mode line) or its edge list
// (the line-list fallback), nudged towards the camera so edges win against their own faces.
#include "common/shared.glsl"

layout(set = SET_FRAME, binding = BINDING_FRAME_UNIFORMS) uniform Frame { FrameUniforms frame; };
layout(set = SET_FRAME, binding = BINDING_OBJECTS, std430) readonly buffer Objects { ObjectData objects[]; };
layout(push_constant) uniform Push {
    uint object;
    uint pad0;
    uint pad1;
    uint pad2;
    vec4 color;
} draw;

layout(location = 0) in vec3 in_position;

void main() {
    gl_Position = frame.view_proj * (objects[draw.object].model * vec4(in_position, 1.0));
    gl_Position.z *= 1.0005;
}
