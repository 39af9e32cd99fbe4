// Layouts shared with Rust (src/render/gpu_types.rs mirrors every struct here, with size and
// offset asserts). Binding numbers are named once, here and in the pass files.
#ifndef PIAZZA_SHARED_GLSL
#define PIAZZA_SHARED_GLSL

// Set 0: per frame.
#define SET_FRAME 0
#define BINDING_FRAME_UNIFORMS 0

struct FrameUniforms {
    mat4 view_proj;
    mat4 view;
    vec4 camera_position;   // xyz world position, w unused
    vec4 sun_direction;     // xyz unit vector towards the light, w unused
    vec4 sun_radiance;      // rgb colour x intensity, w unused
    vec4 ambient;           // rgb colour x intensity, w unused
    vec4 sky_color;         // rgb, w unused
    vec4 exposure;          // x exposure multiplier, yzw unused
};

// Push constants of mesh draws (96 of the 128 bytes lavapipe allows).
struct DrawPush {
    mat4 model;
    vec4 albedo_roughness;  // rgb linear albedo, a perceptual roughness
    vec4 metallic;          // x metallic, yzw unused
};

#endif
