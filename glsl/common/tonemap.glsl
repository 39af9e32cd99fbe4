// Tonemapping operators: HDR radiance (after exposure) to display-referred linear [0, 1]; the
// sRGB target encodes on write.
#ifndef PIAZZA_TONEMAP_GLSL
#define PIAZZA_TONEMAP_GLSL

#include "common/shared.glsl"

// Narkowicz's fit of the ACES RRT + ODT (2015).
vec3 tonemap_aces(vec3 x) {
    return clamp((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0);
}

// AgX (Sobotka) with the sixth-order polynomial fit of its sigmoid: inset into the AgX working
// space, log2 encode over [-12.47, 4.03] EV, sigmoid, outset; the result is display-encoded
// (gamma 2.2), so it is linearised for the sRGB target.
vec3 tonemap_agx(vec3 c) {
    const mat3 inset = mat3(0.842479062253094, 0.0423282422610123, 0.0423756549057051,
                            0.0784335999999992, 0.878468636469772, 0.0784336,
                            0.0792237451477643, 0.0791661274605434, 0.879142973793104);
    const mat3 outset = mat3(1.19687900512017, -0.0528968517574562, -0.0529716355144438,
                             -0.0980208811401368, 1.15190312990417, -0.0980434501171241,
                             -0.0990297440797205, -0.0989611768448433, 1.15107367264116);
    const float min_ev = -12.47393;
    const float max_ev = 4.026069;
    vec3 x = inset * max(c, vec3(1e-10));
    x = (clamp(log2(x), min_ev, max_ev) - min_ev) / (max_ev - min_ev);
    vec3 x2 = x * x;
    vec3 x4 = x2 * x2;
    x = 15.5 * x4 * x2 - 40.14 * x4 * x + 31.96 * x4 - 6.868 * x2 * x + 0.4298 * x2 + 0.1191 * x - 0.00232;
    x = outset * x;
    return pow(clamp(x, 0.0, 1.0), vec3(2.2));
}

// Hable's filmic curve ("Uncharted 2"), white point 11.2, exposure bias 2.
vec3 hable(vec3 x) {
    const float A = 0.15, B = 0.50, C = 0.10, D = 0.20, E = 0.02, F = 0.30;
    return ((x * (A * x + C * B) + D * E) / (x * (A * x + B) + D * F)) - E / F;
}

vec3 tonemap_uncharted2(vec3 c) {
    return clamp(hable(2.0 * c) / hable(vec3(11.2)), 0.0, 1.0);
}

// Khronos PBR Neutral: identity below the compression start, hue-preserving shoulder above.
vec3 tonemap_khronos_neutral(vec3 color) {
    const float start_compression = 0.8 - 0.04;
    const float desaturation = 0.15;
    float x = min(color.r, min(color.g, color.b));
    float offset = x < 0.08 ? x - 6.25 * x * x : 0.04;
    color -= offset;
    float peak = max(color.r, max(color.g, color.b));
    if (peak < start_compression) {
        return clamp(color, 0.0, 1.0);
    }
    float d = 1.0 - start_compression;
    float new_peak = 1.0 - d * d / (peak + d - start_compression);
    color *= new_peak / peak;
    float g = 1.0 - 1.0 / (desaturation * (peak - new_peak) + 1.0);
    return clamp(mix(color, vec3(new_peak), g), 0.0, 1.0);
}

// Stephen Hill's fit of the ACES RRT + ODT (BakingLab's ACES.hlsl), as the glTF Sample Viewer
// runs it: sRGB to the RRT's working space, the fitted curve, back to sRGB, clamped. The Sample
// Viewer then encodes with gamma 1/2.2 rather than the sRGB curve; returning the sRGB decoding of
// that keeps its display values exact through piazza's sRGB target (darks differ otherwise).
vec3 tonemap_aces_hill(vec3 c) {
    const mat3 to_rrt = mat3(0.59719, 0.07600, 0.02840, 0.35458, 0.90834, 0.13383, 0.04823, 0.01566, 0.83777);
    const mat3 from_odt = mat3(1.60475, -0.10208, -0.00327, -0.53108, 1.10813, -0.07276, -0.07367, -0.00605, 1.07602);
    vec3 v = to_rrt * c;
    v = (v * (v + 0.0245786) - 0.000090537) / (v * (0.983729 * v + 0.4329510) + 0.238081);
    vec3 display = pow(clamp(from_odt * v, 0.0, 1.0), vec3(1.0 / 2.2));
    // The sRGB EOTF (IEC 61966-2-1), the inverse of what the target applies on write.
    return mix(display / 12.92, pow((display + 0.055) / 1.055, vec3(2.4)), greaterThan(display, vec3(0.04045)));
}

vec3 tonemap(vec3 c, uint op) {
    c = max(c, vec3(0.0));
    if (op == TONEMAP_REINHARD) return c / (1.0 + c);
    if (op == TONEMAP_ACES) return tonemap_aces(c);
    if (op == TONEMAP_AGX) return tonemap_agx(c);
    if (op == TONEMAP_UNCHARTED2) return tonemap_uncharted2(c);
    if (op == TONEMAP_KHRONOS_NEUTRAL) return tonemap_khronos_neutral(c);
    if (op == TONEMAP_ACES_HILL) return tonemap_aces_hill(c);
    // The Sample Viewer's exposure boost (three.js PR 19621, after Narkowicz's 0.6 correction).
    if (op == TONEMAP_ACES_HILL_EXPOSURE_BOOST) return tonemap_aces_hill(c / 0.6);
    return clamp(c, 0.0, 1.0); // TONEMAP_NONE clamps
}

#endif
