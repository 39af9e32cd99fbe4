#version 460
layout(push_constant) uniform Push {
    uint object;
    uint pad0;
    uint pad1;
    uint pad2;
    vec4 color;
} draw;

layout(location = 0) out vec4 out_color;

void main() {
    out_color = draw.color;
}
