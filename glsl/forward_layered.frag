#version 460
// Materials with glTF's PBR extensions (clearcoat, sheen, specular, IOR, transmission, volume,
// iridescence, anisotropy, dispersion), shaded forward: over their own G-buffer depth after the
// lighting resolve (the layered pass), or back to front with the blended surfaces when they
// transmit (sampling the opaque scene drawn so far). The layering follows the Khronos glTF
// Sample Renderer's pbr.frag (the reference the fidelity table scores against): each lobe mixes
// over the one below with its Fresnel, for the environment and for each tile light.
#define SHADOW_SET 2
#include "common/material_sample.glsl"
#include "common/sample_viewer_sky.glsl"
#include "common/ibl.glsl"
#include "common/tile_lights.glsl"
#include "common/layered_brdf.glsl"

layout(set = SHADOW_SET, binding = 7) uniform samplerCube ibl_prefiltered;
layout(set = SHADOW_SET, binding = 8) uniform samplerCube ibl_irradiance;
layout(set = SHADOW_SET, binding = 9) uniform sampler2D ibl_dfg;
// The sheen lobe's directional albedo E(NoV, roughness) (integrated on the CPU:
// src/render/resources/sheen_lut.rs).
layout(set = SHADOW_SET, binding = 10) uniform sampler2D sheen_albedo_lut;
// The opaque scene behind, with a mip chain a rough transmission samples blurred.
layout(set = SHADOW_SET, binding = 11) uniform sampler2D transmission_source;
// The composite's sky: the skybox or the environment's background (post/tonemap.frag's `skybox`).
layout(set = SHADOW_SET, binding = 12) uniform samplerCube sky_cube;
// The environment prefiltered with the Charlie distribution (mip m: sheen roughness m / last),
// what the sheen lobe reflects, as the Sample Renderer's u_CharlieEnvSampler.
layout(set = SHADOW_SET, binding = 13) uniform samplerCube ibl_sheen;

// The layer maps, one binding each (LayerMap order).
layout(set = SET_MATERIAL, binding = BINDING_LAYER_FIRST + 0) uniform sampler2D clearcoat_map;
layout(set = SET_MATERIAL, binding = BINDING_LAYER_FIRST + 1) uniform sampler2D clearcoat_roughness_map;
layout(set = SET_MATERIAL, binding = BINDING_LAYER_FIRST + 2) uniform sampler2D clearcoat_normal_map;
layout(set = SET_MATERIAL, binding = BINDING_LAYER_FIRST + 3) uniform sampler2D sheen_color_map;
layout(set = SET_MATERIAL, binding = BINDING_LAYER_FIRST + 4) uniform sampler2D sheen_roughness_map;
layout(set = SET_MATERIAL, binding = BINDING_LAYER_FIRST + 5) uniform sampler2D specular_map;
layout(set = SET_MATERIAL, binding = BINDING_LAYER_FIRST + 6) uniform sampler2D specular_color_map;
layout(set = SET_MATERIAL, binding = BINDING_LAYER_FIRST + 7) uniform sampler2D transmission_map;
layout(set = SET_MATERIAL, binding = BINDING_LAYER_FIRST + 8) uniform sampler2D thickness_map;
layout(set = SET_MATERIAL, binding = BINDING_LAYER_FIRST + 9) uniform sampler2D iridescence_map;
layout(set = SET_MATERIAL, binding = BINDING_LAYER_FIRST + 10) uniform sampler2D iridescence_thickness_map;
layout(set = SET_MATERIAL, binding = BINDING_LAYER_FIRST + 11) uniform sampler2D anisotropy_map;

layout(location = 8) flat in vec3 in_model_scale;

layout(location = 0) out vec4 out_radiance;

// The extensions compiled in (material_layers::bits); ALL reads the material's.
layout(constant_id = 2) const uint SPEC_LAYERS = 0xffffffffu;
const uint LAYER_CLEARCOAT = 1u, LAYER_SHEEN = 2u, LAYER_SPECULAR = 4u, LAYER_IOR = 8u, LAYER_TRANSMISSION = 16u,
           LAYER_VOLUME = 32u, LAYER_IRIDESCENCE = 64u, LAYER_ANISOTROPY = 128u, LAYER_DISPERSION = 256u;
bool has_layer(uint bit) {
    uint layers = SPEC_LAYERS == 0xffffffffu ? material.layers.x : SPEC_LAYERS;
    return (layers & bit) != 0u;
}

// Layer map i (assets::material_layers::LayerMap order), or `neutral` where the material has none.
const uint MAP_CLEARCOAT = 0u, MAP_CLEARCOAT_ROUGHNESS = 1u, MAP_CLEARCOAT_NORMAL = 2u, MAP_SHEEN_COLOR = 3u,
           MAP_SHEEN_ROUGHNESS = 4u, MAP_SPECULAR = 5u, MAP_SPECULAR_COLOR = 6u, MAP_TRANSMISSION = 7u,
           MAP_THICKNESS = 8u, MAP_IRIDESCENCE = 9u, MAP_IRIDESCENCE_THICKNESS = 10u, MAP_ANISOTROPY = 11u;
vec4 layer_map(uint i, vec4 neutral) {
    if ((material.layers.y & (1u << i)) == 0u) {
        return neutral;
    }
    vec2 uv = (material.layers.z & (1u << i)) != 0u ? in_uv1 : in_uv;
    float bias = frame.temporal.z;
    // Every call passes a constant `i`, so the switch folds to one sample.
    switch (i) {
    case 0u: return texture(clearcoat_map, uv, bias);
    case 1u: return texture(clearcoat_roughness_map, uv, bias);
    case 2u: return texture(clearcoat_normal_map, uv, bias);
    case 3u: return texture(sheen_color_map, uv, bias);
    case 4u: return texture(sheen_roughness_map, uv, bias);
    case 5u: return texture(specular_map, uv, bias);
    case 6u: return texture(specular_color_map, uv, bias);
    case 7u: return texture(transmission_map, uv, bias);
    case 8u: return texture(thickness_map, uv, bias);
    case 9u: return texture(iridescence_map, uv, bias);
    case 10u: return texture(iridescence_thickness_map, uv, bias);
    case 11u: return texture(anisotropy_map, uv, bias);
    default: return neutral;
    }
}

struct Layered {
    vec3 base_color;
    float metallic;
    float roughness; // perceptual
    float ior;
    vec3 f0_dielectric;
    float specular_weight;
    vec3 f90_dielectric;
    float clearcoat;
    float clearcoat_roughness;
    vec3 clearcoat_normal;
    vec3 sheen_color;
    float sheen_roughness;
    float transmission;
    float thickness;
    vec3 attenuation_color;
    float attenuation_distance;
    float dispersion;
    float iridescence;
    float iridescence_ior;
    float iridescence_thickness;
    vec3 anisotropic_t;
    vec3 anisotropic_b;
    float anisotropy;
};

// The surface's geometric frame: the interpolated normal, and the tangent and bitangent from
// the vertex tangents, or from the UV derivatives where the mesh has none (as the Sample
// Renderer does). Turned to the viewer's side on back faces, as the shading normal is.
void geometric_frame(vec3 P, out vec3 t, out vec3 b, out vec3 ng) {
    ng = normalize(in_normal);
    vec3 T = in_tangent.xyz - ng * dot(ng, in_tangent.xyz);
    if (length(T) > 1e-6) {
        t = normalize(T);
        b = cross(ng, t) * (in_tangent.w < 0.0 ? -1.0 : 1.0);
    } else {
        vec2 uv_dx = dFdx(in_uv), uv_dy = dFdy(in_uv);
        if (length(uv_dx) <= 1e-2) uv_dx = vec2(1.0, 0.0);
        if (length(uv_dy) <= 1e-2) uv_dy = vec2(0.0, 1.0);
        vec3 t_ = (uv_dy.t * dFdx(P) - uv_dx.t * dFdy(P)) / (uv_dx.s * uv_dy.t - uv_dy.s * uv_dx.t);
        t = normalize(t_ - ng * dot(ng, t_));
        b = cross(ng, t);
    }
    if (!gl_FrontFacing) {
        t = -t;
        b = -b;
        ng = -ng;
    }
}

Layered read_layers(Surface s, vec3 t, vec3 b, vec3 ng) {
    Layered m;
    m.base_color = s.albedo.rgb;
    m.metallic = s.metallic;
    m.roughness = s.roughness;
    m.ior = 1.5;
    m.f0_dielectric = vec3(0.04);
    m.specular_weight = 1.0;
    m.f90_dielectric = vec3(1.0);
    if (has_layer(LAYER_IOR)) {
        m.ior = material.attenuation.w;
        m.f0_dielectric = vec3(sq((m.ior - 1.0) / (m.ior + 1.0)));
    }
    if (has_layer(LAYER_SPECULAR)) {
        vec4 tex = vec4(layer_map(MAP_SPECULAR_COLOR, vec4(1.0)).rgb, layer_map(MAP_SPECULAR, vec4(1.0)).a);
        m.f0_dielectric = min(m.f0_dielectric * material.specular.rgb * tex.rgb, vec3(1.0));
        m.specular_weight = material.specular.a * tex.a;
        m.f90_dielectric = vec3(m.specular_weight);
    }
    m.clearcoat = 0.0;
    m.clearcoat_roughness = 0.0;
    m.clearcoat_normal = ng;
    if (has_layer(LAYER_CLEARCOAT)) {
        m.clearcoat = material.clearcoat.x * layer_map(MAP_CLEARCOAT, vec4(1.0)).r;
        m.clearcoat_roughness = clamp(material.clearcoat.y * layer_map(MAP_CLEARCOAT_ROUGHNESS, vec4(1.0)).g, 0.0, 1.0);
        if ((material.layers.y & (1u << MAP_CLEARCOAT_NORMAL)) != 0u) {
            vec3 n = layer_map(MAP_CLEARCOAT_NORMAL, vec4(0.5, 0.5, 1.0, 1.0)).rgb * 2.0 - 1.0;
            n *= vec3(material.clearcoat.z, material.clearcoat.z, 1.0);
            m.clearcoat_normal = normalize(mat3(t, b, ng) * normalize(n));
        }
    }
    m.sheen_color = vec3(0.0);
    m.sheen_roughness = 0.0;
    if (has_layer(LAYER_SHEEN)) {
        m.sheen_color = material.sheen.rgb * layer_map(MAP_SHEEN_COLOR, vec4(1.0)).rgb;
        m.sheen_roughness = material.sheen.a * layer_map(MAP_SHEEN_ROUGHNESS, vec4(1.0)).a;
    }
    m.transmission = 0.0;
    m.thickness = 0.0;
    m.attenuation_color = vec3(1.0);
    m.attenuation_distance = 0.0;
    m.dispersion = 0.0;
    if (has_layer(LAYER_TRANSMISSION)) {
        m.transmission = material.transmission.x * layer_map(MAP_TRANSMISSION, vec4(1.0)).r;
        if (has_layer(LAYER_VOLUME)) {
            m.thickness = material.transmission.y * layer_map(MAP_THICKNESS, vec4(1.0)).g;
            m.attenuation_color = material.attenuation.rgb;
            m.attenuation_distance = material.transmission.z;
        }
        if (has_layer(LAYER_DISPERSION)) {
            m.dispersion = material.transmission.w;
        }
    }
    m.iridescence = 0.0;
    m.iridescence_ior = 1.3;
    m.iridescence_thickness = 0.0;
    if (has_layer(LAYER_IRIDESCENCE)) {
        m.iridescence = material.iridescence.x * layer_map(MAP_IRIDESCENCE, vec4(1.0)).r;
        m.iridescence_ior = material.iridescence.y;
        m.iridescence_thickness = material.iridescence.w;
        if ((material.layers.y & (1u << MAP_IRIDESCENCE_THICKNESS)) != 0u) {
            float g = layer_map(MAP_IRIDESCENCE_THICKNESS, vec4(1.0)).g;
            m.iridescence_thickness = mix(material.iridescence.z, material.iridescence.w, g);
        }
        if (m.iridescence_thickness == 0.0) {
            m.iridescence = 0.0;
        }
    }
    m.anisotropic_t = t;
    m.anisotropic_b = b;
    m.anisotropy = 0.0;
    if (has_layer(LAYER_ANISOTROPY)) {
        vec2 direction = vec2(1.0, 0.0);
        float strength = 1.0;
        if ((material.layers.y & (1u << MAP_ANISOTROPY)) != 0u) {
            vec3 a = layer_map(MAP_ANISOTROPY, vec4(1.0, 0.5, 1.0, 1.0)).rgb;
            direction = a.xy * 2.0 - 1.0;
            strength = a.z;
        }
        vec2 rotation = material.anisotropy_layer.xy;
        direction = mat2(rotation.x, rotation.y, -rotation.y, rotation.x) * direction;
        m.anisotropic_t = mat3(t, b, s.normal) * normalize(vec3(direction, 0.0));
        m.anisotropic_b = cross(ng, m.anisotropic_t);
        m.anisotropy = clamp(material.anisotropy_layer.z * strength, 0.0, 1.0);
    }
    return m;
}

// The environment (or, without a map, the constant ambient) as the Sample Renderer reads its
// cubes: irradiance for the diffuse, the prefiltered cube at roughness x its last mip.
vec3 environment_diffuse(vec3 n) {
    vec4 look = frame.environment;
    return frame.ambient.w > 0.0 ? look.x * textureLod(ibl_irradiance, environment_direction(look, n), 0.0).rgb
                                 : frame.ambient.rgb;
}

vec3 environment_specular(vec3 r, float roughness) {
    vec4 look = frame.environment;
    return frame.ambient.w > 0.0
               ? look.x * textureLod(ibl_prefiltered, environment_direction(look, r), roughness * frame.ambient.w).rgb
               : frame.ambient.rgb;
}

// The split sum's DFG terms (F0 scale, bias): the table baked with the environment, or without
// one (the constant ambient; no table is bound then) Karis' analytic fit of it ("Physically
// Based Shading on Mobile", 2014).
vec2 dfg(float NoV, float roughness) {
    if (frame.ambient.w > 0.0) {
        return textureLod(ibl_dfg, clamp(vec2(NoV, roughness), 0.0, 1.0), 0.0).rg;
    }
    vec4 r = roughness * vec4(-1.0, -0.0275, -0.572, 0.022) + vec4(1.0, 0.0425, 1.04, -0.04);
    float a004 = min(r.x * r.x, exp2(-9.28 * NoV)) * r.x + r.y;
    return vec2(-1.04, 1.04) * a004 + r.zw;
}

// The split sum's Fresnel with multiple scattering (the Sample Renderer's getIBLGGXFresnel).
vec3 ibl_ggx_fresnel(float NoV, float roughness, vec3 f0, float specular_weight) {
    vec2 ab = dfg(NoV, roughness);
    vec3 fr = max(vec3(1.0 - roughness), f0) - f0;
    vec3 k_s = f0 + fr * pow(1.0 - NoV, 5.0);
    vec3 fss_ess = specular_weight * (k_s * ab.x + ab.y);
    float ems = 1.0 - (ab.x + ab.y);
    vec3 f_avg = specular_weight * (f0 + (1.0 - f0) / 21.0);
    vec3 fms_ems = ems * fss_ess * f_avg / max(1.0 - f_avg * ems, vec3(1e-4));
    return fss_ess + fms_ems;
}

// The sheen lobe's environment along `r`: the Charlie-prefiltered cube at the sheen roughness.
vec3 environment_sheen(vec3 r, float roughness) {
    vec4 look = frame.environment;
    return frame.ambient.w > 0.0
               ? look.x * textureLod(ibl_sheen, environment_direction(look, r), roughness * frame.ambient.w).rgb
               : frame.ambient.rgb;
}

float sheen_albedo(float NoV, float roughness) {
    return textureLod(sheen_albedo_lut, vec2(NoV, roughness), 0.0).r;
}

// Where the refracted ray leaves the volume (a thin wall: where it enters).
vec3 transmission_ray(vec3 n, vec3 v, float thickness, float ior) {
    return normalize(refract(-v, n, 1.0 / ior)) * thickness * in_model_scale;
}

// What lies behind everything along `dir` where the transmission source is empty: nothing for a
// transparent background, else the sky as the composite draws it (post/tonemap.frag's `sky`,
// without its gradient's horizon: a plain sky colour stands for it).
vec3 background(vec3 dir) {
    if (frame.post.z != 0u) {
        return vec3(0.0);
    }
    if (frame.post.w != 0u) {
        dir = sample_viewer_sky_direction(dir);
    }
    if (frame.post.y != 0u) {
        vec4 look = frame.environment;
        vec3 d = environment_direction(look, dir);
        return look.x * (look.w >= 0.0 ? textureLod(sky_cube, d, look.w).rgb : texture(sky_cube, d).rgb);
    }
    return frame.sky_color.rgb;
}

// The opaque scene seen through the surface: one refracted sample (three with dispersion, one
// index per channel), blurred by roughness through the source's mip chain, absorbed along the
// path, times what the surface's Fresnel lets through and the base colour.
vec3 volume_refraction(vec3 n, vec3 v, vec3 P, Layered m) {
    vec3 iors = vec3(m.ior);
    if (has_layer(LAYER_DISPERSION)) {
        float half_spread = (m.ior - 1.0) * 0.025 * m.dispersion;
        iors = vec3(m.ior - half_spread, m.ior, m.ior + half_spread);
    }
    vec3 transmitted;
    float ray_length = 0.0;
    // The blur as a share of the screen, whatever its resolution: the Sample Renderer samples
    // a 1024-wide copy at log2(1024) x roughness, so level `lod` of a copy `width` wide
    // blurs as much at lod + log2(width / 1024).
    float size_bias = log2(float(textureSize(transmission_source, 0).x) / 1024.0);
    // Without dispersion one sample serves all three channels (the first iteration writes them).
    int samples = has_layer(LAYER_DISPERSION) ? 3 : 1;
    for (int i = 0; i < samples; ++i) {
        vec3 ray = transmission_ray(n, v, m.thickness, iors[i]);
        ray_length = length(ray);
        vec4 clip = frame.view_proj * vec4(P + ray, 1.0);
        // NDC +y is up (the viewport's negative height), UV +v down.
        vec2 uv = vec2(0.5, -0.5) * clip.xy / clip.w + 0.5;
        // A ray leaving the screen reads its edge, as a sample of a screen-sized image does.
        uv = clamp(uv, 0.0, 1.0);
        float lod = max(size_bias + 10.0 * ior_roughness(m.roughness, iors[i]), 0.0);
        vec4 behind = textureLod(transmission_source, uv, lod);
        // The source holds the opaque scene before the composite adds the sky (alpha: coverage):
        // the sky behind is the one seen through that point of the screen.
        vec4 far = frame.inverse_view_proj * vec4(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, 0.5, 1.0);
        vec3 sky_dir = normalize(far.xyz / far.w - frame.camera_position.xyz);
        vec3 sampled = behind.rgb + background(sky_dir) * (1.0 - behind.a);
        if (has_layer(LAYER_DISPERSION)) {
            transmitted[i] = sampled[i];
        } else {
            transmitted = sampled;
        }
    }
    vec3 attenuated = volume_attenuation(transmitted, ray_length, m.attenuation_color, m.attenuation_distance);
    vec2 ab = dfg(clamp(dot(n, v), 0.0, 1.0), m.roughness);
    vec3 specular = m.f0_dielectric * ab.x + ab.y; // f90 = 1
    return (1.0 - specular) * attenuated * m.base_color;
}

// The anisotropic lobe's environment: the reflection of a normal bent towards the direction.
vec3 environment_anisotropic(vec3 n, vec3 v, Layered m) {
    float tangent_roughness = mix(m.roughness, 1.0, m.anisotropy * m.anisotropy);
    vec3 anisotropic_tangent = cross(m.anisotropic_b, v);
    vec3 anisotropic_normal = cross(anisotropic_tangent, m.anisotropic_b);
    float bend = 1.0 - m.anisotropy * (1.0 - m.roughness);
    float bend4 = bend * bend * bend * bend;
    vec3 bent = normalize(mix(anisotropic_normal, n, bend4));
    return environment_specular(reflect(-v, bent), m.roughness);
}

vec3 shade_environment(vec3 n, vec3 v, vec3 P, Layered m, vec3 irid_dielectric, vec3 irid_metallic,
                       float clearcoat_fresnel) {
    float NoV = clamp(dot(n, v), 0.0, 1.0);
    vec3 f_diffuse = environment_diffuse(n) * m.base_color;
    if (has_layer(LAYER_TRANSMISSION)) {
        f_diffuse = mix(f_diffuse, volume_refraction(n, v, P, m), m.transmission);
    }
    vec3 specular_light = has_layer(LAYER_ANISOTROPY) ? environment_anisotropic(n, v, m)
                                                      : environment_specular(reflect(-v, n), m.roughness);
    vec3 metal = ibl_ggx_fresnel(NoV, m.roughness, m.base_color, 1.0) * specular_light;
    vec3 dielectric = mix(f_diffuse, specular_light, ibl_ggx_fresnel(NoV, m.roughness, m.f0_dielectric, m.specular_weight));
    if (has_layer(LAYER_IRIDESCENCE)) {
        metal = mix(metal, specular_light * irid_metallic, m.iridescence);
        dielectric = mix(dielectric, rgb_mix(f_diffuse, specular_light, irid_dielectric), m.iridescence);
    }
    vec3 color = mix(dielectric, metal, m.metallic);
    if (has_layer(LAYER_SHEEN)) {
        vec3 sheen = environment_sheen(reflect(-v, n), m.sheen_roughness) * m.sheen_color *
                     sheen_albedo(NoV, m.sheen_roughness);
        color = sheen + color * (1.0 - max3(m.sheen_color) * sheen_albedo(NoV, m.sheen_roughness));
    }
    if (has_layer(LAYER_CLEARCOAT)) {
        vec3 coat = environment_specular(reflect(-v, m.clearcoat_normal), m.clearcoat_roughness);
        color = mix(color, coat, m.clearcoat * clearcoat_fresnel);
    }
    return color;
}

// One light of `incoming` radiance from direction L (the Sample Renderer's punctual loop body).
vec3 shade_light(vec3 n, vec3 v, vec3 L, vec3 incoming, Layered m, vec3 irid_dielectric, vec3 irid_metallic,
                 float clearcoat_fresnel) {
    vec3 h = normalize(L + v);
    float NoL = clamp(dot(n, L), 0.0, 1.0);
    float NoV = clamp(dot(n, v), 0.0, 1.0);
    float NoH = clamp(dot(n, h), 0.0, 1.0);
    float VoH = clamp(dot(v, h), 0.0, 1.0);
    float alpha = m.roughness * m.roughness;
    vec3 dielectric_fresnel = schlick(m.f0_dielectric * m.specular_weight, m.f90_dielectric, abs(VoH));
    vec3 metal_fresnel = schlick(m.base_color, vec3(1.0), abs(VoH));
    vec3 diffuse = incoming * NoL * m.base_color / PI;
    if (has_layer(LAYER_TRANSMISSION)) {
        // Light through the surface, mirrored to the viewer's side and blurred by the index.
        vec3 l_mirror = normalize(L + 2.0 * n * dot(-L, n));
        vec3 hm = normalize(l_mirror + v);
        float t_alpha = ior_roughness(alpha, m.ior);
        float d = d_ggx_alpha(clamp(dot(n, hm), 0.0, 1.0), t_alpha);
        vec3 f = schlick(m.f0_dielectric, vec3(1.0), clamp(dot(v, hm), 0.0, 1.0));
        float vis = v_ggx_alpha(clamp(dot(n, l_mirror), 0.0, 1.0), NoV, t_alpha);
        vec3 transmitted = incoming * (1.0 - f) * m.base_color * d * vis;
        if (has_layer(LAYER_VOLUME)) {
            float distance = length(transmission_ray(n, v, m.thickness, m.ior));
            transmitted = volume_attenuation(transmitted, distance, m.attenuation_color, m.attenuation_distance);
        }
        diffuse = mix(diffuse, transmitted, m.transmission);
    }
    float lobe = has_layer(LAYER_ANISOTROPY)
                     ? specular_anisotropic(alpha, m.anisotropy, n, v, L, h, m.anisotropic_t, m.anisotropic_b)
                     : v_ggx_alpha(NoL, NoV, alpha) * d_ggx_alpha(NoH, alpha);
    vec3 specular = incoming * NoL * lobe;
    vec3 metal = metal_fresnel * specular;
    vec3 dielectric = mix(diffuse, specular, dielectric_fresnel);
    if (has_layer(LAYER_IRIDESCENCE)) {
        metal = mix(metal, specular * irid_metallic, m.iridescence);
        dielectric = mix(dielectric, rgb_mix(diffuse, specular, irid_dielectric), m.iridescence);
    }
    vec3 color = mix(dielectric, metal, m.metallic);
    if (has_layer(LAYER_SHEEN)) {
        vec3 sheen = incoming * NoL * m.sheen_color * d_charlie(m.sheen_roughness, NoH) * v_sheen(NoL, NoV, m.sheen_roughness);
        float scaling = min(1.0 - max3(m.sheen_color) * sheen_albedo(NoV, m.sheen_roughness),
                            1.0 - max3(m.sheen_color) * sheen_albedo(NoL, m.sheen_roughness));
        color = sheen + color * scaling;
    }
    if (has_layer(LAYER_CLEARCOAT)) {
        vec3 nc = m.clearcoat_normal;
        float c_NoL = clamp(dot(nc, L), 0.0, 1.0);
        float c_alpha = m.clearcoat_roughness * m.clearcoat_roughness;
        vec3 coat = incoming * c_NoL *
                    v_ggx_alpha(c_NoL, clamp(dot(nc, v), 0.0, 1.0), c_alpha) * d_ggx_alpha(clamp(dot(nc, h), 0.0, 1.0), c_alpha);
        color = mix(color, coat, m.clearcoat * clearcoat_fresnel);
    }
    return color;
}

void main() {
    Surface s = sample_surface();
    if (material.params.w > 0.0 && s.albedo.a < material.params.w) {
        discard; // as the G-buffer discarded it
    }
    vec3 P = in_world_position;
    vec3 n = s.normal;
    vec3 v = normalize(frame.camera_position.xyz - P);
    vec3 t, b, ng;
    geometric_frame(P, t, b, ng);
    // The triangle's own normal, from derivatives in uniform control flow, for shadow lookups.
    vec3 Ng = normalize(cross(dFdx(P), dFdy(P)));
    Ng = dot(Ng, n) < 0.0 ? -Ng : Ng;
    Layered m = read_layers(s, t, b, ng);
    float NoV = clamp(dot(n, v), 0.0, 1.0);
    vec3 irid_dielectric = vec3(0.0), irid_metallic = vec3(0.0);
    if (has_layer(LAYER_IRIDESCENCE)) {
        irid_dielectric = eval_iridescence(1.0, m.iridescence_ior, NoV, m.iridescence_thickness, m.f0_dielectric);
        irid_metallic = eval_iridescence(1.0, m.iridescence_ior, NoV, m.iridescence_thickness, m.base_color);
    }
    float clearcoat_fresnel = 0.0;
    if (has_layer(LAYER_CLEARCOAT)) {
        float f0 = sq((m.ior - 1.0) / (m.ior + 1.0));
        clearcoat_fresnel = f0 + (1.0 - f0) * pow(clamp(1.0 - clamp(dot(m.clearcoat_normal, v), 0.0, 1.0), 0.0, 1.0), 5.0);
    }
    vec3 color = shade_environment(n, v, P, m, irid_dielectric, irid_metallic, clearcoat_fresnel) * s.ao;

    float view_distance = -(frame.view * vec4(P, 1.0)).z;
    uvec2 tile = uvec2(gl_FragCoord.xy) / LIGHT_TILE_SIZE;
    uint tile_index = 2u * (tile.y * frame.counts.z + tile.x);
    uint first = light_tiles[tile_index];
    uint end = first + light_tiles[tile_index + 1u];
    for (uint k = first; PIAZZA_LIGHT_KINDS != 0u && k < end; ++k) {
        uint i = light_tiles[k];
        vec3 L;
        vec3 incoming;
        light_incidence(lights[i], P, L, incoming);
        // A transmissive surface is lit from behind too.
        if (dot(incoming, incoming) <= 0.0 || (dot(n, L) <= 0.0 && !has_layer(LAYER_TRANSMISSION))) {
            continue;
        }
        float visibility = light_visibility(lights[i], P, Ng, L, view_distance);
        color += shade_light(n, v, L, incoming, m, irid_dielectric, irid_metallic, clearcoat_fresnel) * visibility;
    }
    color += s.emissive * (1.0 - m.clearcoat * clearcoat_fresnel);
    // Blended materials keep their coverage; every other surface here is opaque.
    out_radiance = vec4(color, material.layers.w != 0u ? clamp(s.albedo.a, 0.0, 1.0) : 1.0);
}
