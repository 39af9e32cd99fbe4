#version 460
// ibl/prefilter: one mip of the specular cube, the environment convolved with GGX around
// N = V = R by importance sampling, each sample read from the source mip its PDF calls for
// (Colbert & Krivanek, GPU Gems 3 ch. 20) so few samples give no fireflies.
#include "../common/cube.glsl"
#include "../common/pbr.glsl"

layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;
layout(set = 0, binding = 0) uniform samplerCube environment;
layout(set = 0, binding = 1, rgba16f) uniform writeonly image2DArray faces;
layout(push_constant) uniform Push {
    uint size;           // this mip's face size
    uint samples;
    float roughness;     // perceptual
    float source_size;   // the environment's mip-0 face size
    float source_lods;   // its mip count - 1
} push;

void main() {
    uvec3 id = gl_GlobalInvocationID;
    if (id.x >= push.size || id.y >= push.size) {
        return;
    }
    vec3 N = normalize(cube_face_direction(id.z, (vec2(id.xy) + 0.5) / float(push.size)));
    vec3 color;
    if (push.roughness <= 0.0) {
        // A mirror: the environment itself, from the mip of this face's size.
        color = textureLod(environment, N, log2(push.source_size / float(push.size))).rgb;
    } else {
        float alpha = push.roughness * push.roughness;
        float texel_angle = 4.0 * PI / (6.0 * push.source_size * push.source_size);
        vec3 sum = vec3(0.0);
        float weight = 0.0;
        for (uint i = 0u; i < push.samples; ++i) {
            vec3 H = importance_sample_ggx(hammersley(i, push.samples), N, alpha);
            float NoH = dot(N, H);
            vec3 L = 2.0 * NoH * H - N;
            float NoL = dot(N, L);
            if (NoL > 0.0) {
                // V = N, so VoH = NoH and the pdf of L is D / 4.
                float pdf = d_ggx(NoH, alpha) * 0.25 + 1e-6;
                float sample_angle = 1.0 / (float(push.samples) * pdf);
                float lod = clamp(0.5 * log2(sample_angle / texel_angle), 0.0, push.source_lods);
                sum += textureLod(environment, L, lod).rgb * NoL;
                weight += NoL;
            }
        }
        color = sum / max(weight, 1e-6);
    }
    imageStore(faces, ivec3(id), vec4(color, 1.0));
}
