// Image-based lighting, split sum (Karis 2013) with Fdez-Aguera's 2019 multiple-scattering
// compensation and Lagarde's specular occlusion; one function for every pass that shades with
// the environment (deferred lighting now, a forward pass for transparency later). The caller
// passes its three samplers (src/render/resources/ibl/) and the prefiltered cube's last mip: mip m holds
// perceptual roughness m / max_lod.
#ifndef PIAZZA_IBL_GLSL
#define PIAZZA_IBL_GLSL
#include "pbr.glsl"

// Where a world direction looks in the cubes baked unturned: the map is turned by +rotation
// about +Y, so d sees it at R(-rotation) d (ibl/cube.comp's formula). `look` is
// FrameUniforms.environment: y cos, z sin of the rotation. Turning the lookup instead of the
// bake is exact for the prefiltered and irradiance cubes (both lobes are symmetric about
// their axis, so convolution commutes with the rotation); only the resampling differs.
vec3 environment_direction(vec4 look, vec3 d) {
    return vec3(look.y * d.x - look.z * d.z, d.y, look.z * d.x + look.y * d.z);
}

// Radiance leaving towards V from the environment. `ao` occludes the diffuse term directly
// and the specular term through Lagarde's cone approximation. `look` turns the lookups and
// scales the result by the intensity (x), both live (FrameUniforms.environment).
vec3 ibl_radiance(samplerCube prefiltered, samplerCube irradiance, sampler2D dfg, float max_lod, vec4 look, vec3 N,
                  vec3 V, vec3 albedo, float metallic, float perceptual_roughness, float ao) {
    float NoV = clamp(dot(N, V), 1e-4, 1.0);
    float roughness = clamp(perceptual_roughness, 0.0, 1.0);
    vec3 R = reflect(-V, N);
    vec3 f0 = mix(vec3(0.04), albedo, metallic);
    // f90 as direct light has it (common/pbr.glsl); the table is F0 * A + f90 * B.
    float f90 = clamp(dot(f0, vec3(16.5)), 0.0, 1.0);
    vec2 ab = textureLod(dfg, vec2(NoV, roughness), 0.0).rg;
    vec3 fss_ess = f0 * ab.x + f90 * ab.y;
    float ess = ab.x + ab.y;
    float ems = 1.0 - ess;
    vec3 f_avg = f0 + (1.0 - f0) / 21.0;
    vec3 fms = fss_ess * f_avg / (1.0 - ems * f_avg);
    vec3 specular_light = look.x * textureLod(prefiltered, environment_direction(look, R), roughness * max_lod).rgb;
    vec3 diffuse_light = look.x * textureLod(irradiance, environment_direction(look, N), 0.0).rgb;
    float a = roughness * roughness;
    float specular_ao = clamp(pow(NoV + ao, exp2(-16.0 * a - 1.0)) - 1.0 + ao, 0.0, 1.0);
    vec3 specular = (fss_ess * specular_light + fms * ems * diffuse_light) * specular_ao;
    // What the single- and multiple-scattered specular lobes leave for the diffuse base.
    vec3 diffuse_color = (1.0 - metallic) * albedo;
    vec3 diffuse = diffuse_color * (1.0 - fss_ess - fms * ems) * diffuse_light * ao;
    return specular + diffuse;
}

#endif
