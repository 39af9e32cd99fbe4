#version 460
// One step of bloom's downsample chain (Jimenez 2014, "Next Generation Post Processing in Call
// of Duty: Advanced Warfare"): 13 bilinear taps, each the mean of a 2x2 texel block because the
// output texel's centre falls on a corner of the source's texels, grouped as five overlapping
// 4x4-texel boxes: the centre box weighs 0.5 and the four corner boxes 0.125 each. Unlike a
// plain 2x2 mean this does not alias a small bright spot into a blinking block. On the first
// step each box is also weighted by 1 / (1 + luma) (Karis' average), so one firefly pixel cannot
// light a whole level.
#include "common/bloom.glsl"

float luma(vec3 c) {
    return dot(c, vec3(0.2126, 0.7152, 0.0722));
}

void main() {
    vec3 a = tap(vec2(-2.0, -2.0)), b = tap(vec2(0.0, -2.0)), c = tap(vec2(2.0, -2.0));
    vec3 d = tap(vec2(-1.0, -1.0)), e = tap(vec2(1.0, -1.0));
    vec3 f = tap(vec2(-2.0, 0.0)), g = tap(vec2(0.0, 0.0)), h = tap(vec2(2.0, 0.0));
    vec3 i = tap(vec2(-1.0, 1.0)), j = tap(vec2(1.0, 1.0));
    vec3 k = tap(vec2(-2.0, 2.0)), l = tap(vec2(0.0, 2.0)), m = tap(vec2(2.0, 2.0));
    vec3 boxes[5] = vec3[5](
        (d + e + i + j) * 0.25, // centre
        (a + b + f + g) * 0.25, // top left
        (b + c + g + h) * 0.25, // top right
        (f + g + k + l) * 0.25, // bottom left
        (g + h + l + m) * 0.25  // bottom right
    );
    const float weights[5] = float[5](0.5, 0.125, 0.125, 0.125, 0.125);
    bool karis = bloom.params0.w != 0.0;
    vec3 sum = vec3(0.0);
    float total = 0.0;
    for (int n = 0; n < 5; n++) {
        float w = weights[n] * (karis ? 1.0 / (1.0 + luma(boxes[n])) : 1.0);
        sum += boxes[n] * w;
        total += w;
    }
    out_color = vec4(sum / total, 1.0);
}
