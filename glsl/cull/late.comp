#version 460
// cull/late: phase 2 of occlusion culling. Every camera object inside the frustum is tested
// against the depth pyramid built from phase 1's depth (cull/hiz.comp); those that pass and
// were not drawn in phase 1 are appended to the late buckets, and every object's visibility
// bit is rewritten for the next frame's phase 1.
#include "../common/shared.glsl"
#include "../common/cull.glsl"

layout(local_size_x = CULL_GROUP_SIZE) in;
layout(set = 0, binding = BINDING_CULL_OBJECTS, std430) readonly buffer Objects { CullObject objects[]; };
layout(set = 0, binding = BINDING_CULL_VIEWS, std430) readonly buffer Views { CullView views[]; };
layout(set = 0, binding = BINDING_CULL_BUCKETS, std430) readonly buffer Buckets { CullBucket buckets[]; };
layout(set = 0, binding = BINDING_CULL_COMMANDS, std430) writeonly buffer Commands { DrawCommand commands[]; };
layout(set = 0, binding = BINDING_CULL_COUNTS, std430) buffer Counts { uint counts[]; };
layout(set = 0, binding = BINDING_CULL_MODELS, std430) readonly buffer Models { ObjectData models[]; };
layout(set = 0, binding = BINDING_CULL_VISIBILITY, std430) buffer Visibility { uint visible_last[]; };
// The pyramid's every level (texelFetch picks one; no filtering).
layout(set = 1, binding = 0) uniform sampler2D pyramid;
layout(push_constant) uniform Push {
    mat4 view_proj;         // the camera that drew the depth
    uint object_count;
    uint bucket_count;      // counts[bucket_count]: triangles, counts[bucket_count + 1]: occluded
    uint late_base;         // the first late bucket (late bucket = late_base + camera bucket)
    uint levels;            // pyramid levels; the last is 1x1
    vec2 screen;            // the depth target's size in pixels
    vec2 pad;
} push;

// True when every point of the box lies behind the pyramid's farthest depth over the pixels
// the box can cover. Conservative throughout: a box reaching behind the camera's plane, or in
// front of the near plane, is never occluded.
bool occluded(vec3 lo, vec3 hi) {
    if (any(isnan(lo)) || any(isnan(hi)) || any(isinf(lo)) || any(isinf(hi))) {
        return false;
    }
    vec2 ndc_lo = vec2(1e30), ndc_hi = vec2(-1e30);
    float nearest = 0.0; // reverse-Z: larger is nearer
    for (int k = 0; k < 8; k++) {
        vec3 corner = vec3((k & 1) != 0 ? hi.x : lo.x, (k & 2) != 0 ? hi.y : lo.y, (k & 4) != 0 ? hi.z : lo.z);
        vec4 clip = push.view_proj * vec4(corner, 1.0);
        if (clip.w <= 1e-6) {
            return false;
        }
        vec3 ndc = clip.xyz / clip.w;
        ndc_lo = min(ndc_lo, ndc.xy);
        ndc_hi = max(ndc_hi, ndc.xy);
        nearest = max(nearest, ndc.z);
    }
    if (nearest >= 1.0) {
        return false;
    }
    // NDC to pixels; the negative-height viewport puts NDC +Y at row 0.
    vec2 px_lo = vec2(ndc_lo.x * 0.5 + 0.5, 0.5 - ndc_hi.y * 0.5) * push.screen;
    vec2 px_hi = vec2(ndc_hi.x * 0.5 + 0.5, 0.5 - ndc_lo.y * 0.5) * push.screen;
    // Every pixel whose centre the box may cover, one more each side for rounding.
    ivec2 last = ivec2(push.screen) - 1;
    ivec2 a = clamp(ivec2(floor(px_lo)) - 1, ivec2(0), last);
    ivec2 b = clamp(ivec2(floor(px_hi)) + 1, ivec2(0), last);
    // The finest level where the rectangle spans at most 2x2 texels (level m: 2^(m+1) pixels).
    uint m = 0u;
    while (m + 1u < push.levels && any(greaterThan((b >> int(m + 1u)) - (a >> int(m + 1u)), ivec2(1)))) {
        m++;
    }
    // Inside the level, since a and b are inside the screen (level m is ceil(screen / 2^(m+1))
    // texels; no textureSize clamp: lavapipe answers it for the wrong level with a varying lod).
    ivec2 ta = a >> int(m + 1u);
    ivec2 tb = b >> int(m + 1u);
    float farthest = 1.0;
    for (int y = ta.y; y <= tb.y; y++) {
        for (int x = ta.x; x <= tb.x; x++) {
            farthest = min(farthest, texelFetch(pyramid, ivec2(x, y), int(m)).r);
        }
    }
    // A relative margin, so rounding in the projection never hides a touching surface.
    return nearest * (1.0 + 1e-4) < farthest;
}

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= push.object_count) {
        return;
    }
    CullObject o = objects[i];
    uint camera_bucket = o.draw.w & CULL_BUCKET_MASK;
    if (o.local_extent.x < 0.0 || camera_bucket == CULL_NO_BUCKET) {
        return; // no mesh, or blended (sorted on the CPU): not the camera's to test
    }
    vec3 lo, hi;
    cull_world_box(models[i].model, o, lo, hi);
    bool visible = !(lo.x > hi.x || lo.y > hi.y || lo.z > hi.z);
    CullView camera = views[0];
    for (int p = 0; p < 6 && visible; p++) {
        visible = !cull_outside(camera.planes[p], lo, hi);
    }
    bool drawn_early = visible_last[i] == CULL_STATUS_VISIBLE;
    uint status = visible ? CULL_STATUS_VISIBLE : CULL_STATUS_CULLED;
    if (visible && occluded(lo, hi)) {
        visible = false;
        status = drawn_early ? CULL_STATUS_HIDDEN_NOW : CULL_STATUS_OCCLUDED;
        if (!drawn_early) {
            atomicAdd(counts[push.bucket_count + 1u], 1u);
        }
    }
    visible_last[i] = status;
    if (!visible || drawn_early) {
        return;
    }
    uint bucket = push.late_base + camera_bucket;
    uint slot = atomicAdd(counts[bucket], 1u);
    CullBucket b = buckets[bucket];
    if (slot < b.capacity) {
        commands[b.first_command + slot] = DrawCommand(o.draw.y, 1u, o.draw.x, int(o.draw.z), i);
        atomicAdd(counts[push.bucket_count], o.draw.y / 3u);
    }
}
