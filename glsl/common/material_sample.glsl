// A material's surface at one fragment: every map sampled through its UV set, factors applied,
// the normal map in the MikkTSpace frame. Shared by the G-buffer (opaque, masked) and the
// forward pass (blended), so both read a material the same way.
#ifndef PIAZZA_MATERIAL_SAMPLE_GLSL
#define PIAZZA_MATERIAL_SAMPLE_GLSL
#include "common/shared.glsl"

// Its `temporal.z` is the texture LOD bias that goes with TAA's jitter (0 without TAA).
layout(set = SET_FRAME, binding = BINDING_FRAME_UNIFORMS) uniform Frame { FrameUniforms frame; };
layout(set = SET_MATERIAL, binding = BINDING_MATERIAL) uniform Material { MaterialUniforms material; };
layout(set = SET_MATERIAL, binding = BINDING_ALBEDO_MAP) uniform sampler2D albedo_map;
layout(set = SET_MATERIAL, binding = BINDING_NORMAL_MAP) uniform sampler2D normal_map;
layout(set = SET_MATERIAL, binding = BINDING_ROUGHNESS_MAP) uniform sampler2D roughness_map;
layout(set = SET_MATERIAL, binding = BINDING_METALLIC_MAP) uniform sampler2D metallic_map;
layout(set = SET_MATERIAL, binding = BINDING_AO_MAP) uniform sampler2D ao_map;
layout(set = SET_MATERIAL, binding = BINDING_EMISSIVE_MAP) uniform sampler2D emissive_map;

layout(location = 0) in vec3 in_normal;
layout(location = 1) in vec4 in_tangent;
layout(location = 2) in vec2 in_uv;
layout(location = 3) in vec2 in_uv1;
layout(location = 4) in vec4 in_color;
layout(location = 5) in vec3 in_world_position;

struct Surface {
    vec4 albedo; // linear rgb, a coverage
    vec3 normal; // world space, unit, facing the viewer's side for two-sided materials
    float roughness;
    float metallic;
    vec3 emissive;
    float ao;
};

// The UV set of the map at `binding` (bit binding-1 of map_flags.x picks TEXCOORD_1).
vec2 map_uv(uint binding) {
    return (material.map_flags.x & (1u << (binding - 1u))) != 0u ? in_uv1 : in_uv;
}

// Whether the material has the map at `binding` (bit binding-1 of map_flags.w). An absent map
// is not sampled at all: its neutral value is a constant here, where a sample of the bound 1x1
// texel would still cost a filtered fetch per fragment (the branch is uniform per draw).
// The map set is also a specialisation constant (PipelineKey.maps, src/render/resources/pipelines.rs), so
// the code of an absent map is compiled out: llvmpipe runs a branch's body for a group of pixels
// whenever the code holds it, taken or not. ANY reads the material's flags.
layout(constant_id = 0) const uint SPEC_MAPS = 0xffffffffu;
bool has_map(uint binding) {
    uint maps = SPEC_MAPS == 0xffffffffu ? material.map_flags.w : SPEC_MAPS;
    return (maps & (1u << (binding - 1u))) != 0u;
}

// 1: albedo, normal and emissive maps are filtered anisotropically here, their samplers being
// trilinear; 0: by their samplers (src/render/resources/anisotropy.rs says which and why).
layout(constant_id = 1) const uint SPEC_SHADER_ANISOTROPY = 0u;

// The anisotropic filter of the Vulkan specification's "Texel Anisotropic Filtering", taken in
// the shader: the pixel's footprint in texels has axes rho_x and rho_y (the UV derivatives across
// one pixel); eta = min(rho_max / rho_min, max_probes) probes, N = ceil(eta), are spread along the
// major axis at i / (N + 1) - 1/2 of it, each a trilinear sample at LOD log2(rho_max / eta), and
// averaged. A face-on surface takes one probe (the trilinear sample an isotropic sampler takes),
// a grazing one up to `max_probes`; llvmpipe runs the loop as often as the most elongated pixel
// of each group of eight asks. The derivatives come from the caller, in uniform control flow.
vec4 sample_anisotropic(sampler2D map, vec2 uv, vec2 uv_dx, vec2 uv_dy, uint max_probes) {
    vec2 size = vec2(textureSize(map, 0));
    vec2 dx = uv_dx * size;
    vec2 dy = uv_dy * size;
    float rho_x = length(dx);
    float rho_y = length(dy);
    float rho_max = max(rho_x, rho_y);
    float rho_min = min(rho_x, rho_y);
    float eta = rho_min > 0.0 ? min(rho_max / rho_min, float(max_probes)) : float(max_probes);
    float probes = ceil(eta);
    float lod = log2(max(rho_max / eta, 1e-8)) + frame.temporal.z;
    vec2 axis = rho_x >= rho_y ? uv_dx : uv_dy;
    vec4 sum = vec4(0.0);
    for (float i = 1.0; i <= probes; i += 1.0) {
        sum += textureLod(map, uv + axis * (i / (probes + 1.0) - 0.5), lod);
    }
    return sum / probes;
}

// The map at `binding` sampled at the fragment: by its sampler, or anisotropically here with at
// most `max_probes` probes (MaterialUniforms.anisotropy).
vec4 sample_map(sampler2D map, uint binding, uint max_probes) {
    vec2 uv = map_uv(binding);
    if (SPEC_SHADER_ANISOTROPY == 0u) {
        return texture(map, uv, frame.temporal.z);
    }
    return sample_anisotropic(map, uv, dFdx(uv), dFdy(uv), max_probes);
}

Surface sample_surface() {
    Surface s;
    s.albedo = material.albedo;
    if (has_map(BINDING_ALBEDO_MAP)) {
        s.albedo *= sample_map(albedo_map, BINDING_ALBEDO_MAP, material.anisotropy.x);
    }
    if (material.map_flags.z != 0u) {
        // Only where asked (glTF): an interpolated constant white is not exactly 1, and OBJ and
        // scene materials should stay bit-identical to before vertex colours existed.
        s.albedo *= in_color;
    }
    // Green-up tangent-space normal; the bitangent is cross(N, T) * w (see assets/builtin.rs).
    vec3 N = normalize(in_normal);
    if (!gl_FrontFacing) {
        N = -N; // two-sided materials light their back faces from the back
    }
    vec3 T = in_tangent.xyz - N * dot(N, in_tangent.xyz);
    float t_len = length(T);
    if (t_len > 1e-6 && has_map(BINDING_NORMAL_MAP)) {
        T /= t_len;
        vec3 B = cross(N, T) * (in_tangent.w < 0.0 ? -1.0 : 1.0);
        vec3 m = sample_map(normal_map, BINDING_NORMAL_MAP, material.anisotropy.y).xyz * 2.0 - 1.0;
        m.xy *= material.params.z;
        N = normalize(T * m.x + B * m.y + N * max(m.z, 1e-4));
    }
    s.normal = N;
    bool packed = material.map_flags.y != 0u;
    vec4 r = has_map(BINDING_ROUGHNESS_MAP) ? texture(roughness_map, map_uv(BINDING_ROUGHNESS_MAP), frame.temporal.z) : vec4(1.0);
    vec4 m = has_map(BINDING_METALLIC_MAP) ? texture(metallic_map, map_uv(BINDING_METALLIC_MAP), frame.temporal.z) : vec4(1.0);
    s.roughness = material.params.x * (packed ? r.g : r.r);
    s.metallic = material.params.y * (packed ? m.b : m.r);
    s.emissive = material.emissive.rgb;
    if (has_map(BINDING_EMISSIVE_MAP)) {
        s.emissive *= sample_map(emissive_map, BINDING_EMISSIVE_MAP, material.anisotropy.z).rgb;
    }
    // glTF's occlusion strength k: 1 + k * (texel - 1), written so that k = 1 is the texel exactly.
    float k = material.uv_rotation.z;
    float ao = has_map(BINDING_AO_MAP) ? texture(ao_map, map_uv(BINDING_AO_MAP), frame.temporal.z).r : 1.0;
    s.ao = ao * k + (1.0 - k);
    return s;
}
#endif
