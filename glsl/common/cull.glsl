// GPU culling's buffers (src/render/gpu_cull.rs; Rust mirrors in src/render/prep/gpu_types.rs).
#ifndef PIAZZA_CULL_GLSL
#define PIAZZA_CULL_GLSL

#define BINDING_CULL_OBJECTS 0
#define BINDING_CULL_VIEWS 1
#define BINDING_CULL_BUCKETS 2
#define BINDING_CULL_COMMANDS 3
#define BINDING_CULL_COUNTS 4
#define BINDING_CULL_MODELS 5
// Per object, what last frame's camera culling found (occlusion culling's visibility words,
// read back for the debug view): CULL_STATUS_* (src/shaders/constants.rs).
#define BINDING_CULL_VISIBILITY 6
#define CULL_GROUP_SIZE 64
// CULL_NO_BUCKET (an object in no camera bucket: blended, sorted on the CPU), CULL_BUCKET_MASK,
// CULL_SHADOW_FACES_SHIFT and SHADOW_FACES_* come from src/shaders/constants.rs.

struct CullObject {
    vec4 local_center;      // the mesh's local box: centre and half extent (x < 0: empty)
    vec4 local_extent;
    uvec4 draw;             // x first index in the mesh pool, y index count, z vertex offset (int bits), w camera bucket | shadow faces << CULL_SHADOW_FACES_SHIFT
};

struct CullView {
    vec4 planes[6];         // src/render/prep/cull.rs's Frustum, inward unit normals
    uvec4 params;           // x first bucket, y 1: add the object's camera bucket (0: one bucket for all)
};

struct CullBucket {
    uint first_command;     // where its commands begin in the command buffer
    uint capacity;          // how many it has room for (the objects that can land in it)
    uint pad0;
    uint pad1;
};

// VkDrawIndexedIndirectCommand.
struct DrawCommand {
    uint index_count;
    uint instance_count;
    uint first_index;
    int vertex_offset;
    uint first_instance;    // the object index: gl_InstanceIndex in the vertex shaders
};

// The p-vertex test of one inward plane: per axis, the box's max where the normal is >= 0, else
// its min (src/render/prep/cull.rs term for term: `precise`, so no fused multiply-add changes a
// borderline answer).
bool cull_outside(vec4 p, vec3 lo, vec3 hi) {
    precise float x = p.x >= 0.0 ? hi.x : lo.x;
    precise float y = p.y >= 0.0 ? hi.y : lo.y;
    precise float z = p.z >= 0.0 ? hi.z : lo.z;
    precise float d = p.x * x + p.y * y + p.z * z + p.w;
    return d < 0.0;
}

// The world box as Aabb::transformed computes it (centre through M, extent through |M|),
// operation for operation, so it is the CPU culler's box to the bit.
void cull_world_box(mat4 m, CullObject o, out vec3 lo, out vec3 hi) {
    vec3 c = o.local_center.xyz, e = o.local_extent.xyz;
    precise vec3 center = ((m[0].xyz * c.x + m[1].xyz * c.y) + m[2].xyz * c.z) + m[3].xyz;
    precise vec3 extent = (abs(m[0].xyz) * e.x + abs(m[1].xyz) * e.y) + abs(m[2].xyz) * e.z;
    precise vec3 l = center - extent;
    precise vec3 h = center + extent;
    lo = l;
    hi = h;
}

#endif
