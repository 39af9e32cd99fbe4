#version 460
// FXAA after Lottes' FXAA 3.11 (quality path), its second half on the edge pixels the first
// marked (common/fxaa.glsl): decide whether the edge runs horizontally or vertically, search
// along it both ways for its ends, and blend across it by how far this pixel is from the nearer
// end (plus a sub-pixel term).
#include "common/fxaa.glsl"

// Only marked pixels get here: the edge mask's depth test runs before the shader.
layout(early_fragment_tests) in;

const float SUBPIXEL = 0.75;
const int SEARCH_STEPS = 10;
const float STEP_SIZES[10] = float[](1.0, 1.0, 1.0, 1.0, 1.0, 1.5, 2.0, 2.0, 4.0, 8.0);

float luma_uv(vec2 uv) {
    return luma(textureLod(source, uv, 0.0).rgb);
}

void main() {
    vec2 texel = frame.viewport.zw;
    vec2 uv = in_uv;
    ivec2 p = ivec2(gl_FragCoord.xy);
    FxaaCross c = fxaa_cross(p);
    float m = c.m, n = c.n, s = c.s, w = c.w, e = c.e, range = c.range;
    float nw = luma(source_at(p + ivec2(-1, -1)));
    float ne = luma(source_at(p + ivec2(1, -1)));
    float sw = luma(source_at(p + ivec2(-1, 1)));
    float se = luma(source_at(p + ivec2(1, 1)));

    // Sub-pixel aliasing: how much the centre differs from its neighbourhood's average.
    float average = (2.0 * (n + s + w + e) + nw + ne + sw + se) / 12.0;
    float subpixel = clamp(abs(average - m) / range, 0.0, 1.0);
    subpixel = smoothstep(0.0, 1.0, subpixel);
    subpixel = subpixel * subpixel * SUBPIXEL;

    float horizontal = abs(nw + sw - 2.0 * w) + 2.0 * abs(n + s - 2.0 * m) + abs(ne + se - 2.0 * e);
    float vertical = abs(nw + ne - 2.0 * n) + 2.0 * abs(w + e - 2.0 * m) + abs(sw + se - 2.0 * s);
    bool is_horizontal = horizontal >= vertical;

    // Which side of the pixel the edge lies on (the side with the larger gradient).
    float l1 = is_horizontal ? n : w;
    float l2 = is_horizontal ? s : e;
    float g1 = abs(l1 - m);
    float g2 = abs(l2 - m);
    float step_length = is_horizontal ? texel.y : texel.x;
    // uv's v grows downwards like pixel rows: "north" (row - 1) is -v.
    float side_luma;
    float gradient;
    if (g1 >= g2) {
        step_length = -step_length;
        side_luma = l1;
        gradient = g1;
    } else {
        side_luma = l2;
        gradient = g2;
    }
    vec2 edge_uv = uv;
    if (is_horizontal) edge_uv.y += step_length * 0.5; else edge_uv.x += step_length * 0.5;
    float edge_luma = 0.5 * (m + side_luma);
    float scaled_gradient = gradient * 0.25;
    vec2 along = is_horizontal ? vec2(texel.x, 0.0) : vec2(0.0, texel.y);

    vec2 uv_neg = edge_uv - along;
    vec2 uv_pos = edge_uv + along;
    float end_neg = luma_uv(uv_neg) - edge_luma;
    float end_pos = luma_uv(uv_pos) - edge_luma;
    bool done_neg = abs(end_neg) >= scaled_gradient;
    bool done_pos = abs(end_pos) >= scaled_gradient;
    for (int i = 1; i < SEARCH_STEPS && !(done_neg && done_pos); ++i) {
        if (!done_neg) {
            uv_neg -= along * STEP_SIZES[i];
            end_neg = luma_uv(uv_neg) - edge_luma;
            done_neg = abs(end_neg) >= scaled_gradient;
        }
        if (!done_pos) {
            uv_pos += along * STEP_SIZES[i];
            end_pos = luma_uv(uv_pos) - edge_luma;
            done_pos = abs(end_pos) >= scaled_gradient;
        }
    }
    float dist_neg = is_horizontal ? uv.x - uv_neg.x : uv.y - uv_neg.y;
    float dist_pos = is_horizontal ? uv_pos.x - uv.x : uv_pos.y - uv.y;
    bool neg_nearer = dist_neg < dist_pos;
    float nearest = min(dist_neg, dist_pos);
    float span = dist_neg + dist_pos;
    // Blend only if the centre's luma is on the other side of the edge from the nearer end.
    bool centre_below = m - edge_luma < 0.0;
    bool correct = ((neg_nearer ? end_neg : end_pos) < 0.0) != centre_below;
    float edge_blend = correct ? 0.5 - nearest / span : 0.0;
    float blend = max(edge_blend, subpixel);

    vec2 final_uv = uv;
    if (is_horizontal) final_uv.y += blend * step_length; else final_uv.x += blend * step_length;
    out_color = vec4(textureLod(source, final_uv, 0.0).rgb, 1.0);
}
