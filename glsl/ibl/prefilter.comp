#version 460
// ibl/prefilter and ibl/sheen: one mip of the specular cube, the environment convolved with GGX
// around N = V = R by importance sampling (or, for the sheen cube, with the Charlie distribution
// as the glTF Sample Renderer samples it), each sample read from the source mip its PDF calls
// for (Colbert & Krivanek, GPU Gems 3 ch. 20) so few samples give no fireflies.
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
    uint distribution;   // DISTRIBUTION_GGX or DISTRIBUTION_CHARLIE
} push;

const uint DISTRIBUTION_GGX = 0u;
const uint DISTRIBUTION_CHARLIE = 1u;

// The Charlie distribution (Estevez & Kulla 2017) at `alpha`, the perceptual roughness squared.
float d_charlie(float alpha, float NoH) {
    float inv_r = 1.0 / max(alpha, 1e-6);
    return (2.0 + inv_r) * pow(max(1.0 - NoH * NoH, 0.0), inv_r * 0.5) / (2.0 * PI);
}

// A half vector around N drawn from that distribution, and its pdf over L (D / 4, V = N).
vec3 importance_sample_charlie(vec2 xi, vec3 N, float alpha, out float pdf) {
    float sin_theta = pow(xi.y, alpha / (2.0 * alpha + 1.0));
    float cos_theta = sqrt(max(1.0 - sin_theta * sin_theta, 0.0));
    float phi = 2.0 * PI * xi.x;
    pdf = d_charlie(alpha, cos_theta) * 0.25;
    vec3 up = abs(N.z) < 0.999 ? vec3(0.0, 0.0, 1.0) : vec3(1.0, 0.0, 0.0);
    vec3 t = normalize(cross(up, N));
    vec3 b = cross(N, t);
    return normalize(t * (sin_theta * cos(phi)) + b * (sin_theta * sin(phi)) + N * cos_theta);
}

void main() {
    uvec3 id = gl_GlobalInvocationID;
    if (id.x >= push.size || id.y >= push.size) {
        return;
    }
    vec3 N = normalize(cube_face_direction(id.z, (vec2(id.xy) + 0.5) / float(push.size)));
    vec3 color;
    bool charlie = push.distribution == DISTRIBUTION_CHARLIE;
    if (charlie && push.roughness <= 0.0) {
        // Charlie at roughness 0 draws every half vector at the horizon, so nothing reflects
        // above it: the Sample Renderer's filter writes black (its weight sum stays 0). Written
        // so here rather than left to pow(x, 0) at x = 0, which drivers approximate apart.
        color = vec3(0.0);
    } else if (push.roughness <= 0.0) {
        // A mirror: the environment itself, from the mip of this face's size.
        color = textureLod(environment, N, log2(push.source_size / float(push.size))).rgb;
    } else {
        float alpha = push.roughness * push.roughness;
        float texel_angle = 4.0 * PI / (6.0 * push.source_size * push.source_size);
        vec3 sum = vec3(0.0);
        float weight = 0.0;
        for (uint i = 0u; i < push.samples; ++i) {
            float pdf;
            vec3 H;
            if (charlie) {
                H = importance_sample_charlie(hammersley(i, push.samples), N, alpha, pdf);
            } else {
                H = importance_sample_ggx(hammersley(i, push.samples), N, alpha);
                // V = N, so VoH = NoH and the pdf of L is D / 4.
                pdf = d_ggx(dot(N, H), alpha) * 0.25;
            }
            pdf += 1e-6;
            float NoH = dot(N, H);
            vec3 L = 2.0 * NoH * H - N;
            float NoL = dot(N, L);
            if (NoL > 0.0) {
                float sample_angle = 1.0 / (float(push.samples) * pdf);
                float lod = clamp(0.5 * log2(sample_angle / texel_angle), 0.0, push.source_lods);
                sum += textureLod(environment, L, lod).rgb * NoL;
                weight += NoL;
            }
        }
        color = weight > 0.0 ? sum / weight : vec3(0.0);
    }
    imageStore(faces, ivec3(id), vec4(color, 1.0));
}
