#version 460
// FXAA's first half on every pixel (common/fxaa.glsl): the pixel as it is, and in the edge mask
// (a depth attachment) 1 where it is an edge, 0 elsewhere, for post/fxaa.frag to run on.
#include "common/fxaa.glsl"

void main() {
    FxaaCross c = fxaa_cross(ivec2(gl_FragCoord.xy));
    out_color = vec4(c.rgb, 1.0);
    gl_FragDepth = fxaa_is_edge(c) ? 1.0 : 0.0;
}
