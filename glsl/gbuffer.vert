#version 460
// G-buffer geometry: world-space normal and tangent frame, both UV sets through the material's
// transform, the vertex colour.
#include "common/shared.glsl"

layout(set = SET_FRAME, binding = BINDING_FRAME_UNIFORMS) uniform Frame { FrameUniforms frame; };
layout(set = SET_FRAME, binding = BINDING_OBJECTS, std430) readonly buffer Objects { ObjectData objects[]; };
layout(set = SET_MATERIAL, binding = BINDING_MATERIAL) uniform Material { MaterialUniforms material; };
layout(push_constant) uniform Push { DrawPush draw; };
// The mesh pool's vertices (VERTEX_FLOATS each, position first): a deformed mesh's copy keeps
// each vertex's position of the frame before `object.motion.x` vertices after it.
layout(set = SET_FRAME, binding = BINDING_VERTICES, std430) readonly buffer Vertices { float vertex_floats[]; };

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec2 in_uv;
layout(location = 3) in vec4 in_tangent;
layout(location = 4) in vec2 in_uv1;
layout(location = 5) in vec4 in_color;

layout(location = 0) out vec3 out_normal;
layout(location = 1) out vec4 out_tangent;
layout(location = 2) out vec2 out_uv;
layout(location = 3) out vec2 out_uv1;
layout(location = 4) out vec4 out_color;
layout(location = 5) out vec3 out_world_position;
// Motion: this frame's clip position without the jitter, and last frame's (its camera, its
// model matrix), divided per pixel by the G-buffer's fragment stage.
layout(location = 6) out vec4 out_clip_now;
layout(location = 7) out vec4 out_clip_before;
// The model matrix's scale per axis, for the layered forward shader (a volume's thickness is in
// the mesh's units). The layered pass shades over the G-buffer's own depth (depth test
// GREATER_OR_EQUAL), relying on every mesh pipeline running this same stage on the same inputs.
layout(location = 8) flat out vec3 out_model_scale;

// Scale, then rotate, then offset (KHR_texture_transform's order; rotation 0 for OBJ materials).
// The rotation turns the UVs counter-clockwise in the image (v points down), which is
// u' = c u + s v, v' = -s u + c v: what the glTF Sample Viewer and three.js do and the
// TextureTransformTest model's markers check (its README's GLSL matrix is the transpose).
vec2 transform_uv(vec2 uv) {
    float c = material.uv_rotation.x, r = material.uv_rotation.y;
    if (r == 0.0 && c == 1.0) {
        // Unrotated (every OBJ and scene material): the expression as it always was.
        return uv * material.uv_transform.xy + material.uv_transform.zw;
    }
    vec2 s = uv * material.uv_transform.xy;
    return vec2(c * s.x + r * s.y, -r * s.x + c * s.y) + material.uv_transform.zw;
}

void main() {
    // CPU-recorded draws push the object; GPU-culled ones pass it as firstInstance (push 0).
    ObjectData object = objects[draw.object + gl_InstanceIndex];
    out_model_scale = vec3(length(object.model[0].xyz), length(object.model[1].xyz), length(object.model[2].xyz));
    mat3 normal_matrix = mat3(object.normal_matrix);
    out_normal = normal_matrix * in_normal;
    // Tangents transform with the model matrix (they lie in the surface); w keeps handedness,
    // flipped again by a mirroring transform (normal_matrix[3][3] carries the determinant's sign).
    out_tangent = vec4(mat3(object.model) * in_tangent.xyz, in_tangent.w * object.normal_matrix[3][3]);
    out_uv = transform_uv(in_uv);
    out_uv1 = transform_uv(in_uv1);
    out_color = in_color;
    vec4 world = object.model * vec4(in_position, 1.0);
    out_world_position = world.xyz;
    gl_Position = frame.view_proj * world;
    out_clip_now = vec4(gl_Position.xy - frame.temporal.xy * gl_Position.w, gl_Position.zw);
    // gl_VertexIndex includes the draw's vertex offset: it is the vertex's index in the pool.
    vec3 before = in_position;
    if (object.motion.x != 0u) {
        uint at = (uint(gl_VertexIndex) + object.motion.x) * VERTEX_FLOATS;
        before = vec3(vertex_floats[at], vertex_floats[at + 1], vertex_floats[at + 2]);
    }
    out_clip_before = frame.previous_view_proj * (object.previous_model * vec4(before, 1.0));
}
