// Cook-Torrance terms as Filament writes them ("Physically Based Rendering in Filament", 4.4-4.7): GGX distribution,
// height-correlated Smith visibility, Schlick Fresnel, Lambert diffuse.
#ifndef PIAZZA_PBR_GLSL
#define PIAZZA_PBR_GLSL

const float PI = 3.14159265359;

float d_ggx(float NoH, float alpha) {
    float a = NoH * alpha;
    float k = alpha / (1.0 - NoH * NoH + a * a);
    return k * k / PI;
}

float v_smith_ggx_correlated(float NoV, float NoL, float alpha) {
    float a2 = alpha * alpha;
    float ggx_l = NoV * sqrt(NoL * NoL * (1.0 - a2) + a2);
    float ggx_v = NoL * sqrt(NoV * NoV * (1.0 - a2) + a2);
    return 0.5 / (ggx_v + ggx_l);
}

vec3 f_schlick(vec3 f0, float VoH) {
    float f90 = clamp(dot(f0, vec3(16.5)), 0.0, 1.0);
    return f0 + (vec3(f90) - f0) * pow(1.0 - VoH, 5.0);
}

// Outgoing radiance towards V from one light of `radiance` arriving along L.
vec3 brdf_lit(vec3 N, vec3 V, vec3 L, vec3 albedo, float perceptual_roughness, float metallic, vec3 radiance) {
    float roughness = clamp(perceptual_roughness, 0.089, 1.0);
    float alpha = roughness * roughness;
    vec3 H = normalize(V + L);
    float NoV = abs(dot(N, V)) + 1e-5;
    float NoL = clamp(dot(N, L), 0.0, 1.0);
    float NoH = clamp(dot(N, H), 0.0, 1.0);
    float VoH = clamp(dot(V, H), 0.0, 1.0);
    vec3 f0 = mix(vec3(0.04), albedo, metallic);
    vec3 specular = d_ggx(NoH, alpha) * v_smith_ggx_correlated(NoV, NoL, alpha) * f_schlick(f0, VoH);
    vec3 diffuse = (1.0 - metallic) * albedo / PI;
    return (diffuse + specular) * radiance * NoL;
}

#endif
