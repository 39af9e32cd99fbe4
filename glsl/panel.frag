#version 460
// The workbench panel (egui): vertex colour times the texture (an sRGB image, so sampling
// returns linear premultiplied colour), blended with ONE, ONE_MINUS_SRC_ALPHA.
layout(set = 0, binding = 0) uniform sampler2D panel_texture;

layout(location = 0) in vec2 in_uv;
layout(location = 1) in vec4 in_color;
layout(location = 0) out vec4 out_color;

void main() {
    out_color = in_color * texture(panel_texture, in_uv);
}
