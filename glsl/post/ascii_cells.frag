#version 460
// ASCII pass 2 (post/ascii/cells): one fragment per cell reads every pixel of its cell (clipped
// at the right and bottom edges) and writes its glyph index (x) and how its ink is coloured: the
// two palette entries (y, z: low index first) that bracket the glyph colour (the cell's true
// mean colour, or the classic foreground; faded toward the paper with depth), and the share of
// the ink the high one takes (w, in 1/65535). The glyph is the edge glyph
// most of the cell's directed pixels agree on when at least `edge share` of all its pixels do
// (pixels without a direction do not vote); otherwise the fill glyph whose measured ink is
// nearest the cell's mean luma after exposure and the power curve.
#include "common/ascii_palette.glsl"

layout(set = 1, binding = ASCII_BINDING_SOURCE) uniform sampler2D source;
layout(set = 1, binding = ASCII_BINDING_DEPTH) uniform sampler2D depth_buffer;
layout(set = 1, binding = ASCII_BINDING_EDGES) uniform sampler2D edges;

layout(location = 0) in vec2 in_uv;
layout(location = 0) out uvec4 out_cell;

const uint EDGE_GLYPHS[5] =
    uint[](0u, FONT_EDGE_VERTICAL, FONT_EDGE_HORIZONTAL, FONT_EDGE_RISING, FONT_EDGE_FALLING);

void main() {
    int cell = int(ascii.tone.w);
    ivec2 origin = ivec2(gl_FragCoord.xy) * cell;
    ivec2 end = min(origin + cell, ivec2(frame.viewport.xy));
    vec3 color_sum = vec3(0.0);
    float luma_sum = 0.0;
    float fade_sum = 0.0;
    uint votes[5] = uint[](0u, 0u, 0u, 0u, 0u);
    bool fading = ascii.fade.z > 0.5;
    for (int y = origin.y; y < end.y; ++y) {
        for (int x = origin.x; x < end.x; ++x) {
            ivec2 p = ivec2(x, y);
            vec3 c = texelFetch(source, p, 0).rgb;
            color_sum += c;
            luma_sum += ascii_luma(c);
            votes[min(uint(round(texelFetch(edges, p, 0).r * 4.0)), 4u)] += 1u;
            if (fading) {
                float z = ascii_view_distance(texelFetch(depth_buffer, p, 0).r);
                fade_sum += smoothstep(ascii.fade.x, ascii.fade.y, z);
            }
        }
    }
    float count = float((end.x - origin.x) * (end.y - origin.y));
    vec3 mean_color = color_sum / count;
    float level = pow(clamp(luma_sum / count * ascii.tone.x, 0.0, 1.0), ascii.tone.y);

    uint glyph = FONT_FILL_RAMP[0];
    float best_distance = 2.0;
    for (uint i = 0u; i < FONT_FILL_RAMP_LEN; ++i) {
        float distance = abs(FONT_FILL_RAMP_INK[i] - level);
        if (distance < best_distance) {
            best_distance = distance;
            glyph = FONT_FILL_RAMP[i];
        }
    }
    uint best = 1u;
    for (uint k = 2u; k <= 4u; ++k) {
        if (votes[k] > votes[best]) {
            best = k;
        }
    }
    if (votes[best] > 0u && float(votes[best]) >= ascii.tone.z * count) {
        glyph = EDGE_GLYPHS[best];
    }

    vec3 ink = ascii.foreground_mode.w == ASCII_MODE_CLASSIC ? ascii.foreground_mode.rgb : mean_color;
    if (fading) {
        ink = mix(ink, palette_color(uint(ascii.palette_info.z + 0.5)), fade_sum / count);
    }
    float high_share;
    uvec2 pair = palette_bracket(ink, high_share);
    out_cell = uvec4(glyph, pair, uint(round(clamp(high_share, 0.0, 1.0) * 65535.0)));
}
