// GPU culling's buffers (src/render/gpu_cull.rs; Rust mirrors in src/render/gpu_types.rs).
#ifndef PIAZZA_CULL_GLSL
#define PIAZZA_CULL_GLSL

#define BINDING_CULL_OBJECTS 0
#define BINDING_CULL_VIEWS 1
#define BINDING_CULL_BUCKETS 2
#define BINDING_CULL_COMMANDS 3
#define BINDING_CULL_COUNTS 4
#define BINDING_CULL_MODELS 5
#define CULL_GROUP_SIZE 64
// An object in no camera bucket (blended: the forward pass sorts those on the CPU).
#define CULL_NO_BUCKET 0xFFFFFFFFu

struct CullObject {
    vec4 local_center;      // the mesh's local box: centre and half extent (x < 0: empty)
    vec4 local_extent;
    uvec4 draw;             // x first index in the mesh pool, y index count, z vertex offset (int bits), w camera bucket
};

struct CullView {
    vec4 planes[6];         // src/render/cull.rs's Frustum, inward unit normals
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

#endif
