#version 460
// Morph targets, then linear blend skinning, for one deformed mesh object: reads the rest
// mesh's vertices in the mesh pool and writes the object's copy (src/render/passes/deform.rs;
// the CPU reference, term for term, is src/scene/animation/deform.rs).

layout(local_size_x = DEFORM_GROUP) in;

// The mesh pool's vertices: VERTEX_FLOATS each (position, normal, uv, tangent, uv1, colour).
layout(set = 0, binding = 0, std430) buffer Pool { float v[]; } pool;
// Per rest mesh: influences (4 words of joints, two u16 each, then 8 weights), morph deltas.
layout(set = 0, binding = 1, std430) readonly buffer Rest { uint w[]; } rest;
// Per frame: each object's joints (skin matrix, normal matrix as a mat4) and weights.
layout(set = 0, binding = 2, std430) readonly buffer Frame { uint w[]; } frame;

layout(push_constant) uniform Push {
    uint source;
    uint target;
    uint vertices;
    uint targets;
    uint influences;  // 0xffffffff: not skinned
    uint deltas;
    uint joints;
    uint joint_count;
    uint weights;
    uint history;     // pool vertex of last frame's positions (0xffffffff: none kept)
    uint fresh;       // 1: the copy does not hold last frame's pose (its first frame)
} pc;

const uint NONE = 0xffffffffu;

float rest_f(uint i) { return uintBitsToFloat(rest.w[i]); }
float frame_f(uint i) { return uintBitsToFloat(frame.w[i]); }
vec3 rest_v3(uint i) { return vec3(rest_f(i), rest_f(i + 1), rest_f(i + 2)); }

mat4 frame_mat(uint at) {
    return mat4(frame_f(at), frame_f(at + 1), frame_f(at + 2), frame_f(at + 3),
                frame_f(at + 4), frame_f(at + 5), frame_f(at + 6), frame_f(at + 7),
                frame_f(at + 8), frame_f(at + 9), frame_f(at + 10), frame_f(at + 11),
                frame_f(at + 12), frame_f(at + 13), frame_f(at + 14), frame_f(at + 15));
}

vec3 unit_or_zero(vec3 x) {
    float l = length(x);
    return l > 0.0 ? x / l : vec3(0.0);
}

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= pc.vertices) {
        return;
    }
    uint s = (pc.source + i) * VERTEX_FLOATS;
    uint d = (pc.target + i) * VERTEX_FLOATS;
    precise vec3 p = vec3(pool.v[s], pool.v[s + 1], pool.v[s + 2]);
    precise vec3 n = vec3(pool.v[s + 3], pool.v[s + 4], pool.v[s + 5]);
    precise vec3 t = vec3(pool.v[s + 8], pool.v[s + 9], pool.v[s + 10]);
    for (uint k = 0; k < pc.targets; k++) {
        float w = frame_f(pc.weights + k);
        if (w != 0.0) {
            uint b = pc.deltas + (k * pc.vertices + i) * DEFORM_TARGET_WORDS;
            p += w * rest_v3(b);
            n += w * rest_v3(b + 3);
            t += w * rest_v3(b + 6);
        }
    }
    if (pc.influences != NONE && pc.joint_count > 0) {
        uint b = pc.influences + i * DEFORM_INFLUENCE_WORDS;
        precise mat4 skin = mat4(0.0);
        precise mat3 normal = mat3(0.0);
        for (uint k = 0; k < 8; k++) {
            uint packed = rest.w[b + k / 2];
            uint j = min((k % 2 == 0) ? (packed & 0xffffu) : (packed >> 16), pc.joint_count - 1);
            float w = rest_f(b + 4 + k);
            if (w > 0.0) {
                uint at = pc.joints + j * DEFORM_JOINT_WORDS;
                skin += frame_mat(at) * w;
                normal += mat3(frame_mat(at + DEFORM_JOINT_WORDS / 2)) * w;
            }
        }
        p = (skin * vec4(p, 1.0)).xyz;
        n = normal * n;
        t = mat3(skin) * t;
    }
    n = unit_or_zero(n);
    t = unit_or_zero(t);
    if (pc.history != NONE) {
        // Motion vectors: the copy holds last frame's pose until the writes below, so it moves
        // to the history first. On a first frame it holds the rest pose: this frame's stands in
        // (no motion from deforming rather than a jump from rest).
        uint h = (pc.history + i) * VERTEX_FLOATS;
        vec3 before = pc.fresh != 0u ? p : vec3(pool.v[d], pool.v[d + 1], pool.v[d + 2]);
        pool.v[h] = before.x;
        pool.v[h + 1] = before.y;
        pool.v[h + 2] = before.z;
    }
    pool.v[d] = p.x;
    pool.v[d + 1] = p.y;
    pool.v[d + 2] = p.z;
    pool.v[d + 3] = n.x;
    pool.v[d + 4] = n.y;
    pool.v[d + 5] = n.z;
    pool.v[d + 8] = t.x;
    pool.v[d + 9] = t.y;
    pool.v[d + 10] = t.z;
}
