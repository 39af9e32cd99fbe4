// FXAA after Lottes' FXAA 3.11 (quality path), in two halves (src/render/passes/post_chain.rs): the
// local-contrast test that finds edge pixels (post/fxaa_mark.frag runs it on every pixel and
// marks the edges in a depth mask) and the edge search and blend (post/fxaa.frag, run only on
// marked pixels: the mask's depth test rejects the rest before shading, which is how llvmpipe
// skips a group of pixels; a branch would run the search for every group).
#ifndef PIAZZA_FXAA_GLSL
#define PIAZZA_FXAA_GLSL
#include "common/post.glsl"

const float EDGE_THRESHOLD = 0.125;   // relative contrast below which nothing happens
const float EDGE_THRESHOLD_MIN = 0.0312;

// The pixel's luma and its four neighbours' (north, south, west, east).
struct FxaaCross {
    vec3 rgb;
    float m, n, s, w, e;
    float hi, range;
};

FxaaCross fxaa_cross(ivec2 p) {
    FxaaCross c;
    c.rgb = source_at(p);
    c.m = luma(c.rgb);
    c.n = luma(source_at(p + ivec2(0, -1)));
    c.s = luma(source_at(p + ivec2(0, 1)));
    c.w = luma(source_at(p + ivec2(-1, 0)));
    c.e = luma(source_at(p + ivec2(1, 0)));
    c.hi = max(c.m, max(max(c.n, c.s), max(c.w, c.e)));
    float lo = min(c.m, min(min(c.n, c.s), min(c.w, c.e)));
    c.range = c.hi - lo;
    return c;
}

// Whether FXAA changes the pixel: local contrast above the thresholds.
bool fxaa_is_edge(FxaaCross c) {
    return c.range >= max(EDGE_THRESHOLD_MIN, c.hi * EDGE_THRESHOLD);
}
#endif
