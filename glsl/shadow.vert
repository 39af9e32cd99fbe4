#version 460
// Shadow casters: depth only, from one shadow view (a cascade, a spot light, a cube face).
#include "common/shared.glsl"

layout(set = SET_FRAME, binding = BINDING_OBJECTS, std430) readonly buffer Objects { ObjectData objects[]; };
layout(set = SET_FRAME, binding = BINDING_SHADOW_VIEWS, std430) readonly buffer Views { ShadowView views[]; };

layout(push_constant) uniform Push {
    uint object;
    uint view;
} draw;

layout(location = 0) in vec3 in_position;

void main() {
    // CPU-recorded draws push the object; GPU-culled ones pass it as firstInstance (push 0).
    gl_Position = views[draw.view].view_proj * (objects[draw.object + gl_InstanceIndex].model * vec4(in_position, 1.0));
}
