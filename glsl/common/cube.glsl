// Cube-face and equirectangular mappings (mirrors src/assets/environment.rs, which the tests
// use as the reference) and GGX importance sampling for the IBL precompute.
#ifndef PIAZZA_CUBE_GLSL
#define PIAZZA_CUBE_GLSL

#include "pbr.glsl"

// The direction through (s, t) in 0..1 (t down the rows) of face 0..5 (+X -X +Y -Y +Z -Z), as
// Vulkan's face-selection table maps it; not normalised.
vec3 cube_face_direction(uint face, vec2 st) {
    vec2 ab = 2.0 * st - 1.0;
    float a = ab.x;
    float b = ab.y;
    if (face == 0u) return vec3(1.0, -b, -a);
    if (face == 1u) return vec3(-1.0, -b, a);
    if (face == 2u) return vec3(a, 1.0, b);
    if (face == 3u) return vec3(a, -1.0, -b);
    if (face == 4u) return vec3(a, -b, 1.0);
    return vec3(-a, -b, -1.0);
}

// Equirectangular (u, v) of a unit direction: the centre column looks down -Z, the top row up.
vec2 direction_to_equirect(vec3 d) {
    return vec2(0.5 + atan(d.x, -d.z) / (2.0 * PI), acos(clamp(d.y, -1.0, 1.0)) / PI);
}

// The i-th of n points of the Hammersley set (radical inverse base 2).
vec2 hammersley(uint i, uint n) {
    return vec2(float(i) / float(n), float(bitfieldReverse(i)) * 2.3283064365386963e-10);
}

// A half vector around N distributed as GGX's D(h) cos(theta_h) (Karis 2013).
vec3 importance_sample_ggx(vec2 xi, vec3 N, float alpha) {
    float phi = 2.0 * PI * xi.x;
    float cos_theta = sqrt((1.0 - xi.y) / (1.0 + (alpha * alpha - 1.0) * xi.y));
    float sin_theta = sqrt(1.0 - cos_theta * cos_theta);
    vec3 h = vec3(sin_theta * cos(phi), sin_theta * sin(phi), cos_theta);
    vec3 up = abs(N.z) < 0.999 ? vec3(0.0, 0.0, 1.0) : vec3(1.0, 0.0, 0.0);
    vec3 tangent = normalize(cross(up, N));
    vec3 bitangent = cross(N, tangent);
    return normalize(tangent * h.x + bitangent * h.y + N * h.z);
}

// A half vector in tangent space (N = +Z) distributed as GGX's visible normals seen from V
// (Heitz 2018): its weight D V NoL / pdf(L) = 4 V NoL NoV / G1(V) is bounded, so grazing
// views need no more samples than head-on ones.
vec3 sample_ggx_visible(vec2 xi, vec3 V, float alpha) {
    vec3 Vh = normalize(vec3(alpha * V.x, alpha * V.y, V.z));
    float lensq = Vh.x * Vh.x + Vh.y * Vh.y;
    vec3 T1 = lensq > 0.0 ? vec3(-Vh.y, Vh.x, 0.0) * inversesqrt(lensq) : vec3(1.0, 0.0, 0.0);
    vec3 T2 = cross(Vh, T1);
    float r = sqrt(xi.x);
    float phi = 2.0 * PI * xi.y;
    float t1 = r * cos(phi);
    float t2 = r * sin(phi);
    float s = 0.5 * (1.0 + Vh.z);
    t2 = (1.0 - s) * sqrt(1.0 - t1 * t1) + s * t2;
    vec3 Nh = t1 * T1 + t2 * T2 + sqrt(max(0.0, 1.0 - t1 * t1 - t2 * t2)) * Vh;
    return normalize(vec3(alpha * Nh.x, alpha * Nh.y, max(0.0, Nh.z)));
}

// Smith's masking term for GGX, G1(V).
float g1_smith_ggx(float NoV, float alpha) {
    float a2 = alpha * alpha;
    return 2.0 * NoV / (NoV + sqrt(a2 + (1.0 - a2) * NoV * NoV));
}

// Exact solid angle of the texel (x, y) of a face `size` texels wide (the area element of the
// unit cube projected on the sphere, integrated over the texel).
float texel_solid_angle(uint x, uint y, uint size) {
    float inv = 1.0 / float(size);
    float x0 = 2.0 * float(x) * inv - 1.0;
    float y0 = 2.0 * float(y) * inv - 1.0;
    float x1 = x0 + 2.0 * inv;
    float y1 = y0 + 2.0 * inv;
#define AREA(px, py) atan((px) * (py), sqrt((px) * (px) + (py) * (py) + 1.0))
    return AREA(x0, y0) - AREA(x0, y1) - AREA(x1, y0) + AREA(x1, y1);
#undef AREA
}

#endif
