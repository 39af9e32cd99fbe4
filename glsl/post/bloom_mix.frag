#version 460
// Bloom's composite: the top level tent-upsampled to full size and divided by the number of
// levels (each level keeps the image's mean, so their mean keeps its energy), then
// `mix(scene, bloom, intensity)`: energy moves from the image into its glow, none is added
// (Bevy's and Unity's energy-conserving composite).
#include "common/bloom.glsl"

void main() {
    vec3 scene = texelFetch(detail, ivec2(gl_FragCoord.xy), 0).rgb;
    vec3 blurred = tent(bloom.params0.z) * bloom.params1.y;
    out_color = vec4(mix(scene, blurred, bloom.params1.x), 1.0);
}
