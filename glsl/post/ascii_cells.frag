#version 460
// ASCII pass 2 (post/ascii/cells): one fragment per cell reads every pixel of its cell (clipped
// at the right and bottom edges) and writes its glyph (x) and its colours (y, z, w).
//
// The glyph is the edge glyph most of the cell's directed pixels agree on when at least `edge
// share` of all its pixels do (pixels without a direction do not vote); otherwise a fill glyph
// of the ramp, dithered between the two around the ink it needs (`fill_glyph`).
//
// `color` mode draws every cell in two palette colours so that, seen from a distance, it keeps
// the frame's tone: for the cell's mean colour (after exposure and the curve, faded with depth)
// `palette_tone_split` gives the darker entry as paper (y), the brighter as ink (z; w = 65535:
// all of the ink) and the ink's coverage that mixes them to the mean's luminance in linear
// light; the fill glyph draws that coverage. An edge glyph's ink is fixed, so it is drawn the
// way round (bright on dark, or dark on bright) that comes nearer it, in the same two colours.
// `classic` mode: the fill glyph's ink follows the mean luma after exposure and the curve, and
// the foreground is split between the two entries that bracket it (y, z: low index first; w:
// the high one's share of the ink in 1/65535) on the push constant's paper.
#include "common/ascii_palette.glsl"

layout(set = 1, binding = ASCII_BINDING_SOURCE) uniform sampler2D source;
layout(set = 1, binding = ASCII_BINDING_DEPTH) uniform sampler2D depth_buffer;
layout(set = 1, binding = ASCII_BINDING_EDGES) uniform sampler2D edges;

layout(location = 0) in vec2 in_uv;
layout(location = 0) out uvec4 out_cell;

const uint EDGE_GLYPHS[5] =
    uint[](0u, FONT_EDGE_VERTICAL, FONT_EDGE_HORIZONTAL, FONT_EDGE_RISING, FONT_EDGE_FALLING);

// BAYER4 in src/assets/font/ramp.rs.
const float BAYER4[16] = float[](0.0, 8.0, 2.0, 10.0, 12.0, 4.0, 14.0, 6.0, 3.0, 11.0, 1.0, 9.0, 15.0, 7.0, 13.0, 5.0);

// Of the two ramp glyphs whose ink brackets `coverage`, the denser where the coverage's place
// between them exceeds the cell's 4x4 Bayer threshold: a 4x4 tile of cells averages to the
// coverage, and a slow drift of it shifts the mix instead of moving one contour across a
// region. `dithered_ramp_glyph` in src/assets/font/ramp.rs.
uint fill_glyph(float coverage, ivec2 cell_id) {
    float target = clamp(coverage, 0.0, 1.0);
    uint k = 0u;
    while (k + 2u < FONT_FILL_RAMP_LEN && FONT_FILL_RAMP_INK[k + 1u] <= target) {
        ++k;
    }
    float place = (target - FONT_FILL_RAMP_INK[k]) / (FONT_FILL_RAMP_INK[k + 1u] - FONT_FILL_RAMP_INK[k]);
    float threshold = (BAYER4[(cell_id.y & 3) * 4 + (cell_id.x & 3)] + 0.5) / 16.0;
    return place > threshold ? FONT_FILL_RAMP[k + 1u] : FONT_FILL_RAMP[k];
}

void main() {
    int cell = int(ascii.tone.w);
    ivec2 cell_id = ivec2(gl_FragCoord.xy);
    ivec2 origin = cell_id * cell;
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
    uint edge = 1u;
    for (uint k = 2u; k <= 4u; ++k) {
        if (votes[k] > votes[edge]) {
            edge = k;
        }
    }
    if (votes[edge] == 0u || float(votes[edge]) < ascii.tone.z * count) {
        edge = ASCII_EDGE_NONE;
    }
    vec3 paper_color = palette_color(uint(ascii.palette_info.z + 0.5));

    if (ascii.foreground_mode.w == ASCII_MODE_CLASSIC) {
        float level = pow(clamp(luma_sum / count * ascii.tone.x, 0.0, 1.0), ascii.tone.y);
        uint glyph = edge == ASCII_EDGE_NONE ? fill_glyph(level, cell_id) : EDGE_GLYPHS[edge];
        vec3 ink = ascii.foreground_mode.rgb;
        if (fading) {
            ink = mix(ink, paper_color, fade_sum / count);
        }
        float high_share;
        uvec2 pair = palette_bracket(ink, high_share);
        out_cell = uvec4(glyph, pair, uint(round(clamp(high_share, 0.0, 1.0) * 65535.0)));
        return;
    }

    // Exposure and the power curve act on the mean's luma (1 and 1 leave it as it is).
    vec3 target = color_sum / count;
    float luma = ascii_luma(target);
    if (luma > 0.0) {
        float curved = pow(clamp(luma * ascii.tone.x, 0.0, 1.0), ascii.tone.y);
        target *= (curved / luma) * (curved / luma);
    }
    if (fading) {
        target = mix(target, paper_color, fade_sum / count);
    }
    float coverage;
    uvec2 paper_ink = palette_tone_split(target, coverage);
    uint glyph = fill_glyph(coverage, cell_id);
    if (edge != ASCII_EDGE_NONE) {
        glyph = EDGE_GLYPHS[edge];
        float ink = FONT_EDGE_INK[edge - 1u];
        // Inverted, the glyph's paper covers what its ink did.
        if (abs(coverage - (1.0 - ink)) < abs(coverage - ink)) {
            paper_ink = paper_ink.yx;
        }
    }
    out_cell = uvec4(glyph, paper_ink, 65535u);
}
