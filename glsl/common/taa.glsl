// What the two passes of TAA share (post/taa_neighbourhood.frag writes, post/taa.frag reads).

// The dilated velocity that marks a texel with only sky around it (no surface in its plus):
// the sky's motion depends on where in the pixel it is looked up, so post/taa.frag works it out
// from the camera's. Exactly representable in a half float, and far past any velocity in UV
// units.
const float SKY_VELOCITY = 32768.0;

vec3 to_ycocg(vec3 c) {
    return vec3(dot(c, vec3(0.25, 0.5, 0.25)), dot(c, vec3(0.5, 0.0, -0.5)), dot(c, vec3(-0.25, 0.5, -0.25)));
}

vec3 from_ycocg(vec3 c) {
    return vec3(c.x + c.y - c.z, c.x + c.z, c.x - c.y - c.z);
}

// The neighbourhood of texel `at` (the texel and its four edge neighbours, clamped to `last`):
// mean and standard deviation in YCoCg, and the velocity of the nearest surface among them
// (SKY_VELOCITY where there is none).
void summarize_neighbourhood(sampler2D current_image, sampler2D depth_image, sampler2D velocity_image, ivec2 at,
                             ivec2 last, out vec3 mean, out vec3 sigma, out vec2 velocity) {
    const ivec2 PLUS[5] = ivec2[5](ivec2(0, 0), ivec2(-1, 0), ivec2(1, 0), ivec2(0, -1), ivec2(0, 1));
    vec3 m1 = vec3(0.0), m2 = vec3(0.0);
    float closest = -1.0;
    ivec2 closest_at = at;
    for (int i = 0; i < 5; ++i) {
        ivec2 p = clamp(at + PLUS[i], ivec2(0), last);
        vec3 c = to_ycocg(texelFetch(current_image, p, 0).rgb);
        m1 += c;
        m2 += c * c;
        float d = texelFetch(depth_image, p, 0).r; // reverse-Z: the largest is the nearest
        if (d > closest) {
            closest = d;
            closest_at = p;
        }
    }
    mean = m1 / 5.0;
    sigma = sqrt(max(m2 / 5.0 - mean * mean, vec3(0.0)));
    velocity = closest > 0.0 ? texelFetch(velocity_image, closest_at, 0).xy : vec2(SKY_VELOCITY);
}
