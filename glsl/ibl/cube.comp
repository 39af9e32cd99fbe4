#version 460
// ibl/cube: the equirectangular map, turned about +Y and scaled by the intensity, into mip 0 of
// the environment cube (one invocation per texel of each face).
#include "../common/cube.glsl"

layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;
layout(set = 0, binding = 0) uniform sampler2D equirect;
layout(set = 0, binding = 1, rgba16f) uniform writeonly image2DArray faces;
layout(push_constant) uniform Push {
    uint size;
    float intensity;
    float cos_rotation;
    float sin_rotation;
} push;

void main() {
    uvec3 id = gl_GlobalInvocationID;
    if (id.x >= push.size || id.y >= push.size) {
        return;
    }
    vec3 d = normalize(cube_face_direction(id.z, (vec2(id.xy) + 0.5) / float(push.size)));
    // The map is turned by +rotation about +Y, so direction d sees the map at R(-rotation) d.
    vec3 m = vec3(push.cos_rotation * d.x - push.sin_rotation * d.z, d.y, push.sin_rotation * d.x + push.cos_rotation * d.z);
    vec3 radiance = textureLod(equirect, direction_to_equirect(m), 0.0).rgb * push.intensity;
    imageStore(faces, ivec3(id), vec4(radiance, 1.0));
}
