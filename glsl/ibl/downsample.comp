#version 460
// ibl/mips: one mip of the environment cube, each texel the mean of the 2 x 2 texels of the
// mip above (a compute pass rather than blits: lavapipe compiles its blit shaders on first use,
// inside the GPU's timeline).

layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;
layout(set = 0, binding = 0) uniform sampler2DArray above;
layout(set = 0, binding = 1, rgba16f) uniform writeonly image2DArray faces;
layout(push_constant) uniform Push {
    uint size;   // this mip's face size
} push;

void main() {
    uvec3 id = gl_GlobalInvocationID;
    if (id.x >= push.size || id.y >= push.size) {
        return;
    }
    ivec2 p = ivec2(id.xy) * 2;
    int face = int(id.z);
    vec4 sum = texelFetch(above, ivec3(p, face), 0) + texelFetch(above, ivec3(p + ivec2(1, 0), face), 0)
             + texelFetch(above, ivec3(p + ivec2(0, 1), face), 0) + texelFetch(above, ivec3(p + ivec2(1, 1), face), 0);
    imageStore(faces, ivec3(id), sum * 0.25);
}
