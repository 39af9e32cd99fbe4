#version 460
// cull/frustum: every object against each view's six planes (one invocation per object), appending
// a draw command for each survivor to its bucket (cull.glsl's p-vertex test). With occlusion
// culling this is phase 1: the camera draws only what was visible last frame.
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
// Occlusion culling: CULL_STATUS_VISIBLE where the object was visible last frame; only those
// are drawn here (the late pass, cull/late.comp, tests the rest against this frame's depth
// pyramid). Without occlusion culling this pass writes the status (frustum only).
layout(set = 0, binding = BINDING_CULL_VISIBILITY, std430) buffer Visibility { uint visible_last[]; };
layout(push_constant) uniform Push {
    uint object_count;
    uint bucket_count;      // counts[bucket_count] sums the camera's triangles
    uint view_count;        // views[0] the camera, then the shadow views
    uint occlusion;         // 1: the camera draws only the objects visible last frame
} push;

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= push.object_count) {
        return;
    }
    CullObject o = objects[i];
    if (o.local_extent.x < 0.0) {
        return; // an empty box (or no mesh) draws nothing
    }
    // The world box (the CPU culler's to the bit), computed once per object, then tested
    // against every view (not once per object and view).
    vec3 lo, hi;
    cull_world_box(models[i].model, o, lo, hi);
    // NaN bounds count as non-empty, as on the CPU.
    if (lo.x > hi.x || lo.y > hi.y || lo.z > hi.z) {
        return;
    }
    for (uint v = 0u; v < push.view_count; v++) {
        CullView view = views[v];
        bool camera = view.params.y != 0u;
        uint camera_bucket = o.draw.w & CULL_BUCKET_MASK;
        uint faces = o.draw.w >> CULL_SHADOW_FACES_SHIFT;
        if (camera && camera_bucket == CULL_NO_BUCKET) {
            continue; // blended: the forward pass sorts it on the CPU
        }
        if (!camera && faces == SHADOW_FACES_NONE) {
            continue; // casts no shadow
        }
        if (camera && push.occlusion != 0u && visible_last[i] != CULL_STATUS_VISIBLE) {
            continue; // hidden last frame: the late pass decides
        }
        bool visible = true;
        for (int p = 0; p < 6 && visible; p++) {
            visible = !cull_outside(view.planes[p], lo, hi);
        }
        if (camera && push.occlusion == 0u) {
            visible_last[i] = visible ? CULL_STATUS_VISIBLE : CULL_STATUS_CULLED;
        }
        if (!visible) {
            continue;
        }
        // A shadow view's buckets: one per casting class, each drawn with its face culling.
        uint bucket = view.params.x + (camera ? camera_bucket : faces - SHADOW_FACES_BOTH);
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
