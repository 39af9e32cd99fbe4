#version 460
// ASCII pass 1a (post/ascii/blur): the horizontal half of the edge pass's difference of
// Gaussians. Per pixel, luma blurred along x with both Gaussians (x: sigma, y: sigma * k) over
// the same taps and clamped edge as the 2-D kernel had; the edge pass does the vertical half.
// A Gaussian is separable, so the two 1-D passes are the 2-D one: 2 x 9 taps instead of 81.
#include "common/ascii.glsl"
#include "common/ascii_dog.glsl"

layout(set = 1, binding = ASCII_BINDING_SOURCE) uniform sampler2D source;

layout(location = 0) in vec2 in_uv;
layout(location = 0) out vec2 out_blur;

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    vec2 sum = vec2(0.0);
    for (int x = -DOG_RADIUS; x <= DOG_RADIUS; ++x) {
        float l = ascii_luma(texelFetch(source, clamp_to_image(p + ivec2(x, 0)), 0).rgb);
        sum += dog_weights(x) * l;
    }
    out_blur = sum / dog_weight_sums();
}
