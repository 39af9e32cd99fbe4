#version 460
// TAA's first pass, at the render resolution: for each texel of this frame's image, what
// post/taa.frag needs of its neighbourhood, the texel and its four edge neighbours (a plus):
// their mean and standard deviation in YCoCg (the box the history is clipped to) and the
// velocity of the nearest surface among them (dilated, so edges move with their object).
// Worked out once per texel here rather than once per output pixel there: at a render scale
// of s, 1/s^2 output pixels share each texel (16 at 0.25), and on a CPU device each of the ten
// fetches costs about as much as the arithmetic around it.
#include "common/taa.glsl"

layout(set = 1, binding = 0) uniform sampler2D current_image;   // tonemapped, render resolution
layout(set = 1, binding = 1) uniform sampler2D depth_image;     // render resolution, reverse-Z
layout(set = 1, binding = 2) uniform sampler2D velocity_image;  // render resolution, UV units

layout(location = 0) out vec4 out_mean;   // rgb: mean in YCoCg; a: the dilated velocity's x
layout(location = 1) out vec4 out_sigma;  // rgb: standard deviation in YCoCg; a: its y

void main() {
    ivec2 at = ivec2(gl_FragCoord.xy);
    vec3 mean, sigma;
    vec2 velocity;
    summarize_neighbourhood(current_image, depth_image, velocity_image, at, textureSize(current_image, 0) - 1, mean,
                            sigma, velocity);
    out_mean = vec4(mean, velocity.x);
    out_sigma = vec4(sigma, velocity.y);
}
