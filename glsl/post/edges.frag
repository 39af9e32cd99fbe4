#version 460
// Outlines from the G-buffer: where the normal turns (1 - dot) or the depth jumps (relative to
// its own depth, so far geometry is not outlined everywhere) across a pixel's 4 neighbours by
// more than params0.x, the line colour params1.rgb is drawn.
#include "common/post.glsl"

float depth_at(ivec2 p) {
    return texelFetch(depth_buffer, clamp(p, ivec2(0), ivec2(frame.viewport.xy) - 1), 0).r;
}

vec3 normal_at(ivec2 p) {
    return texelFetch(normal_roughness, clamp(p, ivec2(0), ivec2(frame.viewport.xy) - 1), 0).xyz;
}

// Linear view depth from reverse-Z depth; 0 (nothing drawn) maps to a very large distance.
float view_distance(float d) {
    vec4 v = frame.inverse_projection * vec4(0.0, 0.0, max(d, 1e-7), 1.0);
    return abs(v.z / v.w);
}

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    vec3 color = source_at(p);
    float raw_depth = depth_at(p);
    if (raw_depth <= 0.0) {
        out_color = vec4(color, 1.0); // sky: silhouettes are drawn on the geometry's side
        return;
    }
    float d = view_distance(raw_depth);
    vec3 n = normal_at(p);
    float edge = 0.0;
    const ivec2 offsets[4] = ivec2[](ivec2(1, 0), ivec2(-1, 0), ivec2(0, 1), ivec2(0, -1));
    for (int i = 0; i < 4; ++i) {
        ivec2 q = p + offsets[i];
        float dq = view_distance(depth_at(q));
        vec3 nq = normal_at(q);
        // Only the nearer side of a depth step draws, so silhouettes are one pixel wide.
        float depth_step = (dq - d) / min(d, dq);
        // Unlit materials and the sky have no normal: only depth outlines them.
        float normal_turn = dot(nq, nq) > 0.25 && dot(n, n) > 0.25 ? 1.0 - dot(n, nq) : 0.0;
        edge = max(edge, max(depth_step, normal_turn * step(d, dq + 1e-4)));
    }
    float line = step(effect.params0.x, edge);
    out_color = vec4(mix(color, effect.params1.rgb, line), 1.0);
}
