#version 460
// ibl/dfg: the split-sum table, (A, B) with specular albedo = F0 * A + f90 * B, over
// (NoV, perceptual roughness) at texel centres, integrated by GGX importance sampling with the
// same height-correlated Smith visibility as direct light (common/pbr.glsl), sampling GGX's
// visible normals (plain D(h) sampling needs ~10x the samples for 0.01 at grazing NoV).
#include "../common/cube.glsl"
#include "../common/pbr.glsl"

layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;
layout(set = 0, binding = 1, rgba16f) uniform writeonly image2DArray table;
layout(push_constant) uniform Push {
    uint size;
    uint samples;
} push;

void main() {
    uvec2 id = gl_GlobalInvocationID.xy;
    if (id.x >= push.size || id.y >= push.size) {
        return;
    }
    float NoV = (float(id.x) + 0.5) / float(push.size);
    float roughness = (float(id.y) + 0.5) / float(push.size);
    float alpha = roughness * roughness;
    vec3 V = vec3(sqrt(1.0 - NoV * NoV), 0.0, NoV);
    vec2 ab = vec2(0.0);
    for (uint i = 0u; i < push.samples; ++i) {
        vec3 H = sample_ggx_visible(hammersley(i, push.samples), V, alpha);
        float VoH = dot(V, H);
        vec3 L = 2.0 * VoH * H - V;
        float NoL = L.z;
        if (NoL > 0.0 && VoH > 0.0) {
            // D V NoL / pdf(L), pdf(L) = G1(V) D / (4 NoV).
            float w = 4.0 * v_smith_ggx_correlated(NoV, NoL, alpha) * NoL * NoV / g1_smith_ggx(NoV, alpha);
            float fc = pow(1.0 - VoH, 5.0);
            ab += vec2((1.0 - fc) * w, fc * w);
        }
    }
    imageStore(table, ivec3(id, 0), vec4(ab / float(push.samples), 0.0, 1.0));
}
