#version 460
// ASCII pass 3 (post/ascii/compose): every pixel shows its cell's glyph, scaled from the 8 or
// 16 px atlas with nearest sampling (a partial cell at the right or bottom is the top-left part
// of a full one: clipped, never stretched), as the mask between two colours of a palette of
// `levels` steps per channel (in sRGB-encoded space, where steps look even). Classic: the
// foreground, ordered-dithered per cell with a 4x4 Bayer matrix, on the background. Colour:
// the pair of neighbouring palette levels around the cell's colour, the pair chosen per channel
// by the same ordered dither, glyph ink taking the upper one and paper the lower one.
#include "common/ascii.glsl"

layout(set = 1, binding = ASCII_BINDING_CELLS) uniform sampler2D cells;
layout(set = 1, binding = ASCII_BINDING_ATLAS_8) uniform sampler2D atlas8;
layout(set = 1, binding = ASCII_BINDING_ATLAS_16) uniform sampler2D atlas16;

layout(location = 0) in vec2 in_uv;
layout(location = 0) out vec4 out_color;

const float BAYER4[16] = float[](0.0, 8.0, 2.0, 10.0, 12.0, 4.0, 14.0, 6.0, 3.0, 11.0, 1.0, 9.0, 15.0, 7.0, 13.0, 5.0);

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    int cell = int(ascii.tone.w);
    ivec2 cell_id = p / cell;
    ivec2 local = p - cell_id * cell;
    vec4 c = texelFetch(cells, cell_id, 0);
    uint glyph = uint(c.a + 0.5);
    uint atlas_cell = uint(ascii.fade.w);
    ivec2 texel = ivec2(glyph_origin(glyph, atlas_cell)) + local * int(atlas_cell) / cell;
    float mask = atlas_cell == 16u ? texelFetch(atlas16, texel, 0).r : texelFetch(atlas8, texel, 0).r;
    bool ink = mask > 0.5;

    float steps = ascii.background_levels.w - 1.0;
    float dither = (BAYER4[(cell_id.y & 3) * 4 + (cell_id.x & 3)] + 0.5) / 16.0;
    vec3 ink_color, paper_color;
    if (ascii.foreground_mode.w == ASCII_MODE_CLASSIC) {
        ink_color = floor(srgb_encode(c.rgb) * steps + dither) / steps;
        paper_color = floor(srgb_encode(ascii.background_levels.rgb) * steps + 0.5) / steps;
    } else {
        vec3 lower = clamp(floor(srgb_encode(c.rgb) * steps + dither - 0.5), 0.0, steps - 1.0);
        paper_color = lower / steps;
        ink_color = (lower + 1.0) / steps;
    }
    out_color = vec4(srgb_decode(ink ? ink_color : paper_color), 1.0);
}
