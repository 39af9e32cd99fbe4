#version 460
// The workbench panel (egui): its 2D triangles in points, top-left origin, with premultiplied
// sRGB vertex colours. Drawn with a positive-height viewport, so NDC y = -1 is the top row.
layout(location = 0) in vec2 in_pos;
layout(location = 1) in vec2 in_uv;
layout(location = 2) in vec4 in_color; // R8G8B8A8_UNORM: sRGB-encoded, alpha premultiplied

layout(push_constant) uniform Push { vec2 screen_points; } panel;

layout(location = 0) out vec2 out_uv;
layout(location = 1) out vec4 out_color;

// The sRGB transfer function (IEC 61966-2-1), per channel.
vec3 srgb_to_linear(vec3 c) {
    return mix(c / 12.92, pow((c + 0.055) / 1.055, vec3(2.4)), greaterThan(c, vec3(0.04045)));
}

void main() {
    gl_Position = vec4(2.0 * in_pos / panel.screen_points - 1.0, 0.0, 1.0);
    out_uv = in_uv;
    // The output is an sRGB image that blends in linear light: decode the colour here.
    out_color = vec4(srgb_to_linear(in_color.rgb), in_color.a);
}
