#version 460
// ibl/irradiance: the cosine-convolved environment (irradiance / pi, so diffuse = this x
// albedo), each texel a sum over every texel of a small source mip weighted by its exact solid
// angle, normalised by the sum of the weights (a uniform sky gives exactly its radiance).
#include "../common/cube.glsl"

layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;
layout(set = 0, binding = 0) uniform samplerCube environment;
layout(set = 0, binding = 1, rgba16f) uniform writeonly image2DArray faces;
layout(push_constant) uniform Push {
    uint size;          // output face size
    uint source_size;   // face size of the source mip
    float source_lod;
} push;

void main() {
    uvec3 id = gl_GlobalInvocationID;
    if (id.x >= push.size || id.y >= push.size) {
        return;
    }
    vec3 N = normalize(cube_face_direction(id.z, (vec2(id.xy) + 0.5) / float(push.size)));
    vec3 sum = vec3(0.0);
    float weight = 0.0;
    uint n = push.source_size;
    for (uint face = 0u; face < 6u; ++face) {
        for (uint y = 0u; y < n; ++y) {
            for (uint x = 0u; x < n; ++x) {
                vec3 L = normalize(cube_face_direction(face, (vec2(x, y) + 0.5) / float(n)));
                float w = max(dot(N, L), 0.0) * texel_solid_angle(x, y, n);
                // At the texel centre a linear fetch is that texel alone.
                sum += textureLod(environment, L, push.source_lod).rgb * w;
                weight += w;
            }
        }
    }
    imageStore(faces, ivec3(id), vec4(sum / weight, 1.0));
}
