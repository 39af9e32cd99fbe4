#version 460
// cull/hiz: one level of the depth pyramid. Each texel keeps the FARTHEST depth of the 2x2
// below it, which in reverse-Z is the minimum; level 0 reduces the depth target itself, so a
// texel of level m covers exactly the 2^(m+1) x 2^(m+1) pixels below it (edges clamped), and
// a test against it is conservative. (lavapipe has no linearly filterable depth format, so the
// chain is R32F storage written here rather than a min-reduction sampler over depth mips.)

layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0) uniform sampler2D depth;
layout(set = 0, binding = 1, r32f) uniform readonly image2D source;
layout(set = 0, binding = 2, r32f) uniform writeonly image2D level;
layout(push_constant) uniform Push {
    uvec2 level_size;
    uvec2 source_size;
    uint from_depth;        // 1: reduce the depth target (level 0), 0: the level above
} push;

void main() {
    uvec2 p = gl_GlobalInvocationID.xy;
    if (any(greaterThanEqual(p, push.level_size))) {
        return;
    }
    ivec2 first = ivec2(p * 2u);
    ivec2 last = ivec2(push.source_size) - 1;
    float farthest = 1.0;
    for (int j = 0; j < 2; j++) {
        for (int i = 0; i < 2; i++) {
            ivec2 q = min(first + ivec2(i, j), last);
            float d = push.from_depth != 0u ? texelFetch(depth, q, 0).r : imageLoad(source, q).r;
            farthest = min(farthest, d);
        }
    }
    imageStore(level, ivec2(p), vec4(farthest));
}
