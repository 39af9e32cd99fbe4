#version 460
// The present fallback for swapchain images that cannot be blitted into: the output image drawn
// as a full-screen triangle, sRGB-encoded here when the swapchain image is UNORM (the hardware
// encodes on write only into sRGB formats).

layout(set = 0, binding = 0) uniform sampler2D output_image;
layout(push_constant) uniform Push {
    uint encode_srgb;
} push;

layout(location = 0) in vec2 uv;
layout(location = 0) out vec4 color;

vec3 srgb_encode(vec3 c) {
    c = clamp(c, 0.0, 1.0);
    return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, greaterThan(c, vec3(0.0031308)));
}

void main() {
    // The output is sRGB, so sampling returns linear values.
    vec3 c = textureLod(output_image, uv, 0.0).rgb;
    color = vec4(push.encode_srgb != 0u ? srgb_encode(c) : c, 1.0);
}
