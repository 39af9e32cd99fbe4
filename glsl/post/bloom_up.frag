#version 460
// One step of bloom's upsample chain: this level's downsampled image plus the tent-filtered
// level below it (itself the sum of every level below), so the finished top level holds the sum
// of all levels, each a wider blur than the one above.
#include "common/bloom.glsl"

void main() {
    vec3 here = texelFetch(detail, ivec2(gl_FragCoord.xy), 0).rgb;
    out_color = vec4(here + tent(bloom.params0.z), 1.0);
}
