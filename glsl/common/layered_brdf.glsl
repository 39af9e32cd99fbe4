// The lobes of glTF's PBR extensions, in the forms the Khronos glTF Sample Renderer uses (its
// brdf.glsl and iridescence.glsl, Apache-2.0; the extension specs give the same maths): the
// Charlie sheen distribution with its visibility (Estevez and Kulla 2017), anisotropic GGX
// (Kulla and Conty 2017; the KHR_materials_anisotropy README), Belcour and Barla's thin-film
// Fresnel (2017), Schlick with a free f90, Beer-Lambert attenuation. The sheen lobe's
// CPU copy (src/render/resources/sheen_lut.rs) makes its albedo table.
#ifndef PIAZZA_LAYERED_BRDF_GLSL
#define PIAZZA_LAYERED_BRDF_GLSL
#include "common/pbr.glsl"

float sq(float x) { return x * x; }
vec3 sq(vec3 x) { return x * x; }
float max3(vec3 v) { return max(max(v.x, v.y), v.z); }

vec3 schlick(vec3 f0, vec3 f90, float VoH) {
    return f0 + (f90 - f0) * pow(clamp(1.0 - VoH, 0.0, 1.0), 5.0);
}

// GGX D and height-correlated Smith V of alpha (= perceptual roughness squared), as the Sample
// Renderer writes them (no clamp on alpha: a clearcoat may be a perfect mirror).
float d_ggx_alpha(float NoH, float alpha) {
    float a2 = alpha * alpha;
    float f = NoH * NoH * (a2 - 1.0) + 1.0;
    return a2 / (PI * f * f);
}

float v_ggx_alpha(float NoL, float NoV, float alpha) {
    float a2 = alpha * alpha;
    float ggx_v = NoL * sqrt(NoV * NoV * (1.0 - a2) + a2);
    float ggx_l = NoV * sqrt(NoL * NoL * (1.0 - a2) + a2);
    float ggx = ggx_v + ggx_l;
    return ggx > 0.0 ? 0.5 / ggx : 0.0;
}

// Sheen: the Charlie distribution and its fitted visibility.
float d_charlie(float sheen_roughness, float NoH) {
    float alpha = max(sheen_roughness, 1e-6);
    alpha *= alpha;
    float inv_r = 1.0 / alpha;
    float sin2h = 1.0 - NoH * NoH;
    return (2.0 + inv_r) * pow(sin2h, inv_r * 0.5) / (2.0 * PI);
}

float sheen_lambda_helper(float x, float alpha) {
    float one_minus_a2 = sq(1.0 - alpha);
    float a = mix(21.5473, 25.3245, one_minus_a2);
    float b = mix(3.82987, 3.32435, one_minus_a2);
    float c = mix(0.19823, 0.16801, one_minus_a2);
    float d = mix(-1.97760, -1.27393, one_minus_a2);
    float e = mix(-4.32054, -4.85967, one_minus_a2);
    return a / (1.0 + b * pow(x, c)) + d * x + e;
}

float sheen_lambda(float cos_theta, float alpha) {
    return abs(cos_theta) < 0.5 ? exp(sheen_lambda_helper(cos_theta, alpha))
                                : exp(2.0 * sheen_lambda_helper(0.5, alpha) - sheen_lambda_helper(1.0 - cos_theta, alpha));
}

float v_sheen(float NoL, float NoV, float sheen_roughness) {
    float alpha = sq(max(sheen_roughness, 1e-6));
    return clamp(1.0 / ((1.0 + sheen_lambda(NoV, alpha) + sheen_lambda(NoL, alpha)) * (4.0 * NoV * NoL)), 0.0, 1.0);
}

// Anisotropic GGX: alpha along the direction t stretched towards 1 with the strength.
float d_ggx_anisotropic(float NoH, float ToH, float BoH, float at, float ab) {
    float a2 = at * ab;
    vec3 f = vec3(ab * ToH, at * BoH, a2 * NoH);
    float w2 = a2 / dot(f, f);
    return a2 * w2 * w2 / PI;
}

float v_ggx_anisotropic(float NoL, float NoV, float BoV, float ToV, float ToL, float BoL, float at, float ab) {
    float ggx_v = NoL * length(vec3(at * ToV, ab * BoV, NoV));
    float ggx_l = NoV * length(vec3(at * ToL, ab * BoL, NoL));
    return clamp(0.5 / (ggx_v + ggx_l), 0.0, 1.0);
}

// D * V of the anisotropic lobe (the Sample Renderer's BRDF_specularGGXAnisotropy).
float specular_anisotropic(float alpha, float strength, vec3 n, vec3 v, vec3 l, vec3 h, vec3 t, vec3 b) {
    float at = mix(alpha, 1.0, strength * strength);
    float ab = clamp(alpha, 0.001, 1.0);
    float NoL = clamp(dot(n, l), 0.0, 1.0);
    float NoH = clamp(dot(n, h), 0.001, 1.0);
    float NoV = dot(n, v);
    return v_ggx_anisotropic(NoL, NoV, dot(b, v), dot(t, v), dot(t, l), dot(b, l), at, ab) *
           d_ggx_anisotropic(NoH, dot(t, h), dot(b, h), at, ab);
}

// Thin-film interference (Belcour and Barla 2017): the film's Fresnel over a base of F0
// `base_f0`, seen at cos_theta1 through a film of `thickness` nm and index `film_ior`.
const mat3 XYZ_TO_REC709 = mat3(3.2404542, -0.9692660, 0.0556434, -1.5371385, 1.8760108, -0.2040259, -0.4985314,
                                0.0415560, 1.0572252);

vec3 fresnel0_to_ior(vec3 f0) {
    vec3 s = sqrt(f0);
    return (vec3(1.0) + s) / (vec3(1.0) - s);
}

vec3 ior_to_fresnel0(vec3 transmitted, float incident) {
    return sq((transmitted - vec3(incident)) / (transmitted + vec3(incident)));
}

float ior_to_fresnel0(float transmitted, float incident) {
    return sq((transmitted - incident) / (transmitted + incident));
}

// The XYZ sensitivity's Fourier transform at an optical path difference, in Rec. 709.
vec3 eval_sensitivity(float opd, vec3 shift) {
    float phase = 2.0 * PI * opd * 1.0e-9;
    vec3 val = vec3(5.4856e-13, 4.4201e-13, 5.2481e-13);
    vec3 pos = vec3(1.6810e+06, 1.7953e+06, 2.2084e+06);
    vec3 var = vec3(4.3278e+09, 9.3046e+09, 6.6121e+09);
    vec3 xyz = val * sqrt(2.0 * PI * var) * cos(pos * phase + shift) * exp(-sq(phase) * var);
    xyz.x += 9.7470e-14 * sqrt(2.0 * PI * 4.5282e+09) * cos(2.2399e+06 * phase + shift[0]) * exp(-4.5282e+09 * sq(phase));
    xyz /= 1.0685e-7;
    return XYZ_TO_REC709 * xyz;
}

vec3 eval_iridescence(float outside_ior, float film_ior, float cos_theta1, float thickness, vec3 base_f0) {
    // The film fades in over its first 30 nm, so a zero thickness is no film.
    float ior2 = mix(outside_ior, film_ior, smoothstep(0.0, 0.03, thickness));
    float sin_theta2_sq = sq(outside_ior / ior2) * (1.0 - sq(cos_theta1));
    float cos_theta2_sq = 1.0 - sin_theta2_sq;
    if (cos_theta2_sq < 0.0) {
        return vec3(1.0); // total internal reflection
    }
    float cos_theta2 = sqrt(cos_theta2_sq);
    float r0 = ior_to_fresnel0(ior2, outside_ior);
    float r12 = r0 + (1.0 - r0) * pow(clamp(1.0 - cos_theta1, 0.0, 1.0), 5.0);
    float t121 = 1.0 - r12;
    float phi12 = ior2 < outside_ior ? PI : 0.0;
    float phi21 = PI - phi12;
    vec3 base_ior = fresnel0_to_ior(clamp(base_f0, 0.0, 0.9999));
    vec3 r1 = ior_to_fresnel0(base_ior, ior2);
    vec3 r23 = schlick(r1, vec3(1.0), cos_theta2);
    vec3 phi23 = vec3(base_ior.x < ior2 ? PI : 0.0, base_ior.y < ior2 ? PI : 0.0, base_ior.z < ior2 ? PI : 0.0);
    float opd = 2.0 * ior2 * thickness * cos_theta2;
    vec3 phi = vec3(phi21) + phi23;
    vec3 r123 = clamp(r12 * r23, 1e-5, 0.9999);
    vec3 sqrt_r123 = sqrt(r123);
    vec3 rs = sq(t121) * r23 / (vec3(1.0) - r123);
    vec3 intensity = r12 + rs;
    vec3 cm = rs - t121;
    for (int m = 1; m <= 2; ++m) {
        cm *= sqrt_r123;
        intensity += cm * 2.0 * eval_sensitivity(float(m) * opd, float(m) * phi);
    }
    return max(intensity, vec3(0.0));
}

// A layer of per-channel weight `t` over `base`: the base is dimmed by the strongest channel
// (energy the layer takes from every channel at once), the layer added per channel.
vec3 rgb_mix(vec3 base, vec3 layer, vec3 t) {
    return (1.0 - max3(t)) * base + t * layer;
}

// KHR_materials_volume: what is left of `radiance` after `distance` through the medium.
vec3 volume_attenuation(vec3 radiance, float distance, vec3 color, float attenuation_distance) {
    return attenuation_distance == 0.0 ? radiance : pow(color, vec3(distance / attenuation_distance)) * radiance;
}

// The transmission's roughness grows with the index (none at 1: no bending, no blur).
float ior_roughness(float roughness, float ior) {
    return roughness * clamp(ior * 2.0 - 2.0, 0.0, 1.0);
}
#endif
