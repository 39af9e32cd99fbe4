#version 460
// cull/frustum: every object against each view's six planes (one invocation per object), appending
// a draw command for each survivor to its bucket. The test is src/render/cull.rs's p-vertex
// test written term for term (`precise`, so no fused multiply-add changes a borderline answer).
#include "../common/shared.glsl"
#include "../common/cull.glsl"

layout(local_size_x = CULL_GROUP_SIZE) in;
layout(set = 0, binding = BINDING_CULL_OBJECTS, std430) readonly buffer Objects { CullObject objects[]; };
layout(set = 0, binding = BINDING_CULL_VIEWS, std430) readonly buffer Views { CullView views[]; };
layout(set = 0, binding = BINDING_CULL_BUCKETS, std430) readonly buffer Buckets { CullBucket buckets[]; };
layout(set = 0, binding = BINDING_CULL_COMMANDS, std430) writeonly buffer Commands { DrawCommand commands[]; };
layout(set = 0, binding = BINDING_CULL_COUNTS, std430) buffer Counts { uint counts[]; };
// The frame's per-object matrices (the frame set's objects buffer): the model matrix places the box.
layout(set = 0, binding = BINDING_CULL_MODELS, std430) readonly buffer Models { ObjectData models[]; };
layout(push_constant) uniform Push {
    uint object_count;
    uint bucket_count;      // counts[bucket_count] sums the camera's triangles
    uint view_count;        // views[0] the camera, then the shadow views
    uint pad2;
} push;

bool outside(vec4 p, vec3 lo, vec3 hi) {
    // The p-vertex: per axis, the box's max where the normal is >= 0, else its min.
    precise float x = p.x >= 0.0 ? hi.x : lo.x;
    precise float y = p.y >= 0.0 ? hi.y : lo.y;
    precise float z = p.z >= 0.0 ? hi.z : lo.z;
    precise float d = p.x * x + p.y * y + p.z * z + p.w;
    return d < 0.0;
}

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= push.object_count) {
        return;
    }
    CullObject o = objects[i];
    if (o.local_extent.x < 0.0) {
        return; // an empty box (or no mesh) draws nothing
    }
    // The world box as Aabb::transformed computes it (centre through M, extent through |M|),
    // operation for operation, so it is the CPU culler's box to the bit. Computed once per
    // object, then tested against every view (not once per object and view).
    mat4 m = models[i].model;
    vec3 c = o.local_center.xyz, e = o.local_extent.xyz;
    precise vec3 center = ((m[0].xyz * c.x + m[1].xyz * c.y) + m[2].xyz * c.z) + m[3].xyz;
    precise vec3 extent = (abs(m[0].xyz) * e.x + abs(m[1].xyz) * e.y) + abs(m[2].xyz) * e.z;
    precise vec3 lo = center - extent;
    precise vec3 hi = center + extent;
    // NaN bounds count as non-empty, as on the CPU.
    if (lo.x > hi.x || lo.y > hi.y || lo.z > hi.z) {
        return;
    }
    for (uint v = 0u; v < push.view_count; v++) {
        CullView view = views[v];
        bool camera = view.params.y != 0u;
        if (camera && o.draw.w == CULL_NO_BUCKET) {
            continue; // blended: the forward pass sorts it on the CPU
        }
        bool visible = true;
        for (int p = 0; p < 6 && visible; p++) {
            visible = !outside(view.planes[p], lo, hi);
        }
        if (!visible) {
            continue;
        }
        uint bucket = view.params.x + (camera ? o.draw.w : 0u);
        uint slot = atomicAdd(counts[bucket], 1u);
        CullBucket b = buckets[bucket];
        if (slot < b.capacity) {
            commands[b.first_command + slot] = DrawCommand(o.draw.y, 1u, o.draw.x, int(o.draw.z), i);
            if (camera) {
                atomicAdd(counts[push.bucket_count], o.draw.y / 3u);
            }
        }
    }
}
