// The difference of Gaussians the ASCII edge pass runs on luma, split into two 1-D passes
// (post/ascii/blur along x, post/ascii/edges along y).
#ifndef PIAZZA_ASCII_DOG_GLSL
#define PIAZZA_ASCII_DOG_GLSL

const float DOG_SIGMA = 1.0;
const float DOG_K = 1.6;
const int DOG_RADIUS = 4;

// The 1-D weights of both Gaussians at offset x (x: sigma, y: sigma * k).
vec2 dog_weights(int x) {
    float r2 = float(x * x);
    return vec2(exp(-r2 / (2.0 * DOG_SIGMA * DOG_SIGMA)), exp(-r2 / (2.0 * DOG_SIGMA * DOG_SIGMA * DOG_K * DOG_K)));
}

vec2 dog_weight_sums() {
    vec2 sum = vec2(0.0);
    for (int x = -DOG_RADIUS; x <= DOG_RADIUS; ++x) {
        sum += dog_weights(x);
    }
    return sum;
}

#endif
