// Inputs shared by the ASCII effect's three passes (src/render/passes/ascii.rs): one set layout, one
// push-constant block. Each shader declares only the bindings it reads.
#ifndef PIAZZA_ASCII_GLSL
#define PIAZZA_ASCII_GLSL

#include "common/shared.glsl"
#include "common/font.glsl"

layout(set = SET_FRAME, binding = BINDING_FRAME_UNIFORMS) uniform Frame { FrameUniforms frame; };

#define ASCII_BINDING_SOURCE 0
#define ASCII_BINDING_DEPTH 1
#define ASCII_BINDING_NORMAL 2
#define ASCII_BINDING_EDGES 3
#define ASCII_BINDING_CELLS 4
#define ASCII_BINDING_ATLAS_8 5
#define ASCII_BINDING_ATLAS_16 6
#define ASCII_BINDING_PALETTE 7
#define ASCII_BINDING_LUMA_BLUR 8
#define ASCII_BINDING_INK_ORDER_8 9
#define ASCII_BINDING_INK_ORDER_16 10

// Per-pixel edge codes in the edges image (R8 UNORM, code / 4).
#define ASCII_EDGE_NONE 0u
#define ASCII_EDGE_VERTICAL 1u   // |
#define ASCII_EDGE_HORIZONTAL 2u // -
#define ASCII_EDGE_RISING 3u     // /
#define ASCII_EDGE_FALLING 4u    // \ (y up)

#define ASCII_MODE_CLASSIC 0.0
#define ASCII_MODE_COLOR 1.0

layout(push_constant) uniform AsciiPush {
    vec4 foreground_mode;   // rgb classic glyph colour (linear), w mode (ASCII_MODE_*)
    vec4 palette_info;      // x levels per channel (0: the list in the palette buffer), y list
                            // length, z paper's palette index
    vec4 tone;              // x exposure, y gamma, z edge share, w cell size (px)
    vec4 fade;              // x start, y end (view distance), z enabled (0/1), w atlas cell (8/16)
} ascii;

ivec2 clamp_to_image(ivec2 p) {
    return clamp(p, ivec2(0), ivec2(frame.viewport.xy) - 1);
}

// Perceptual luma (of gamma-encoded values), as the other LDR effects measure it.
float ascii_luma(vec3 linear_rgb) {
    return sqrt(max(dot(linear_rgb, vec3(0.299, 0.587, 0.114)), 0.0));
}

// Linear view distance from reverse-Z depth; 0 (nothing drawn) is infinitely far.
float ascii_view_distance(float d) {
    if (d <= 0.0) {
        return 1e30;
    }
    vec4 v = frame.inverse_projection * vec4(0.0, 0.0, d, 1.0);
    return abs(v.z / v.w);
}

vec3 srgb_encode(vec3 c) {
    c = clamp(c, 0.0, 1.0);
    return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, greaterThan(c, vec3(0.0031308)));
}

vec3 srgb_decode(vec3 c) {
    return mix(c / 12.92, pow((c + 0.055) / 1.055, vec3(2.4)), greaterThan(c, vec3(0.04045)));
}

#endif
