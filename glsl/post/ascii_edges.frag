#version 460
// ASCII pass 1 (post/ascii/edges): per pixel, is it on an edge and which way does the edge run?
// Edges come from the G-buffer (a jump in the second difference of reverse-Z depth, which is
// zero on any plane because depth is affine in 1/z; a turn of the normal) and from a
// difference of Gaussians on luma (texture and shadow edges; post/ascii/blur did its horizontal
// half). The direction is the principal axis of the structure tensor of the signals that
// flagged the edge (unit Sobel gradients, y up); where they disagree (corners, noise) the pixel
// has no direction and will not vote.
#include "common/ascii.glsl"
#include "common/ascii_dog.glsl"

layout(set = 1, binding = ASCII_BINDING_SOURCE) uniform sampler2D source;
layout(set = 1, binding = ASCII_BINDING_DEPTH) uniform sampler2D depth_buffer;
layout(set = 1, binding = ASCII_BINDING_NORMAL) uniform sampler2D normal_roughness;
layout(set = 1, binding = ASCII_BINDING_LUMA_BLUR) uniform sampler2D luma_blur;

layout(location = 0) in vec2 in_uv;
layout(location = 0) out float out_code;

// Second difference of depth over the largest of its three samples.
const float DEPTH_EDGE = 0.05;
// L1 distance between a normal and a neighbour's.
const float NORMAL_EDGE = 0.4;
// |G(sigma 1) - G(sigma 1.6)| of luma; a linear gradient gives 0, a step of 0.25 about 0.03.
const float DOG_EDGE = 0.02;
// Minimum (l1 - l2) / (l1 + l2) of the structure tensor for a direction.
const float COHERENCE = 0.6;

float luma_at(ivec2 p) {
    return ascii_luma(texelFetch(source, clamp_to_image(p), 0).rgb);
}

// Adds the unit gradient g (if any) to the structure tensor (xx, yy, xy).
void accumulate(inout vec3 tensor, vec2 g) {
    float len = length(g);
    if (len > 1e-6) {
        g /= len;
        tensor += vec3(g.x * g.x, g.y * g.y, g.x * g.y);
    }
}

// Sobel gradient of a 3x3 neighbourhood in reading order (row 0 at the top), with y up.
vec2 sobel(float s[9]) {
    float gx = (s[2] + 2.0 * s[5] + s[8]) - (s[0] + 2.0 * s[3] + s[6]);
    float gy = (s[0] + 2.0 * s[1] + s[2]) - (s[6] + 2.0 * s[7] + s[8]);
    return vec2(gx, gy);
}

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    float depth[9];
    vec3 normal[9];
    float luma[9];
    for (int j = 0; j < 3; ++j) {
        for (int i = 0; i < 3; ++i) {
            ivec2 q = clamp_to_image(p + ivec2(i - 1, j - 1));
            depth[j * 3 + i] = texelFetch(depth_buffer, q, 0).r;
            normal[j * 3 + i] = texelFetch(normal_roughness, q, 0).xyz;
            luma[j * 3 + i] = luma_at(q);
        }
    }

    // Geometry: second differences through the centre along the four lines of the 3x3.
    bool depth_edge = false;
    const ivec2 lines[4] = ivec2[](ivec2(3, 5), ivec2(1, 7), ivec2(0, 8), ivec2(2, 6));
    for (int k = 0; k < 4; ++k) {
        float a = depth[lines[k].x], b = depth[lines[k].y], c = depth[4];
        float scale = max(max(a, b), max(c, 1e-7));
        depth_edge = depth_edge || abs(a + b - 2.0 * c) / scale > DEPTH_EDGE;
    }
    bool normal_edge = false;
    for (int k = 0; k < 9; ++k) {
        vec3 d = abs(normal[k] - normal[4]);
        normal_edge = normal_edge || d.x + d.y + d.z > NORMAL_EDGE;
    }

    // Texture: difference of Gaussians on luma, the vertical half over post/ascii/blur's rows.
    vec2 blurred = vec2(0.0);
    for (int y = -DOG_RADIUS; y <= DOG_RADIUS; ++y) {
        blurred += dog_weights(y) * texelFetch(luma_blur, clamp_to_image(p + ivec2(0, y)), 0).rg;
    }
    blurred /= dog_weight_sums();
    bool texture_edge = abs(blurred.x - blurred.y) > DOG_EDGE;

    vec3 tensor = vec3(0.0);
    if (depth_edge) {
        float scale = max(max(depth[4], 1e-7), max(max(depth[3], depth[5]), max(depth[1], depth[7])));
        float d[9];
        for (int k = 0; k < 9; ++k) {
            d[k] = depth[k] / scale;
        }
        accumulate(tensor, sobel(d));
    }
    if (normal_edge) {
        for (int c = 0; c < 3; ++c) {
            float n[9];
            for (int k = 0; k < 9; ++k) {
                n[k] = normal[k][c];
            }
            accumulate(tensor, sobel(n));
        }
    }
    if (texture_edge) {
        accumulate(tensor, sobel(luma));
    }

    uint code = ASCII_EDGE_NONE;
    float trace = tensor.x + tensor.y;
    float spread = sqrt((tensor.x - tensor.y) * (tensor.x - tensor.y) + 4.0 * tensor.z * tensor.z);
    if (trace > 1e-6 && spread / trace >= COHERENCE) {
        // The gradient's axis, then the edge runs across it; both in [0, 180) degrees, y up.
        float gradient = 0.5 * atan(2.0 * tensor.z, tensor.x - tensor.y);
        float edge = mod(degrees(gradient) + 90.0, 180.0);
        if (edge < 22.5 || edge >= 157.5) {
            code = ASCII_EDGE_HORIZONTAL;
        } else if (edge < 67.5) {
            code = ASCII_EDGE_RISING;
        } else if (edge < 112.5) {
            code = ASCII_EDGE_VERTICAL;
        } else {
            code = ASCII_EDGE_FALLING;
        }
    }
    out_code = float(code) / 4.0;
}
