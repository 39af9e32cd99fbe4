#version 460
// ASCII pass 3 (post/ascii/compose): every pixel shows its cell's glyph, scaled from the 8 or
// 16 px atlas with nearest sampling (a partial cell at the right or bottom is the top-left part
// of a full one: clipped, never stretched). Ink pixels take one of the cell's two palette
// entries, the second where the cell's share exceeds the texel's place in its glyph's ink order
// (src/render/passes/ascii_dither.rs), so that share of the ink, spread in Bayer order, takes it;
// paper pixels the first entry in `color` mode (its share is all of the ink: a cell is its two
// colours) and the paper colour in `classic` mode. Every pixel is a palette colour.
#include "common/ascii_palette.glsl"

layout(set = 1, binding = ASCII_BINDING_CELLS) uniform usampler2D cells;
layout(set = 1, binding = ASCII_BINDING_ATLAS_8) uniform sampler2D atlas8;
layout(set = 1, binding = ASCII_BINDING_ATLAS_16) uniform sampler2D atlas16;
layout(set = 1, binding = ASCII_BINDING_INK_ORDER_8) uniform sampler2D ink_order8;
layout(set = 1, binding = ASCII_BINDING_INK_ORDER_16) uniform sampler2D ink_order16;

layout(location = 0) in vec2 in_uv;
layout(location = 0) out vec4 out_color;

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    int cell = int(ascii.tone.w);
    ivec2 cell_id = p / cell;
    ivec2 local = p - cell_id * cell;
    uvec4 c = texelFetch(cells, cell_id, 0);
    uint atlas_cell = uint(ascii.fade.w);
    ivec2 texel = ivec2(glyph_origin(c.x, atlas_cell)) + local * int(atlas_cell) / cell;
    float mask = atlas_cell == 16u ? texelFetch(atlas16, texel, 0).r : texelFetch(atlas8, texel, 0).r;

    uint index = ascii.foreground_mode.w == ASCII_MODE_CLASSIC ? uint(ascii.palette_info.z + 0.5) : c.y;
    if (mask > 0.5) {
        float order = atlas_cell == 16u ? texelFetch(ink_order16, texel, 0).r : texelFetch(ink_order8, texel, 0).r;
        index = float(c.w) / 65535.0 > order ? c.z : c.y;
    }
    out_color = vec4(palette_color(index), 1.0);
}
