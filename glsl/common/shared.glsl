// Layouts shared with Rust (src/render/prep/gpu_types.rs mirrors every struct here, with size and
// offset asserts). Binding numbers are named once, here.
#ifndef PIAZZA_SHARED_GLSL
#define PIAZZA_SHARED_GLSL

// Set 0: per frame (one copy per frame in flight).
#define SET_FRAME 0
#define BINDING_FRAME_UNIFORMS 0
#define BINDING_LIGHTS 1
#define BINDING_OBJECTS 2
#define BINDING_SHADOW_VIEWS 3
#define BINDING_LIGHT_TILES 4
#define BINDING_VERTICES 5

// Set 1 of mesh passes: the material.
#define SET_MATERIAL 1
#define BINDING_MATERIAL 0
#define BINDING_ALBEDO_MAP 1
#define BINDING_NORMAL_MAP 2
#define BINDING_ROUGHNESS_MAP 3
#define BINDING_METALLIC_MAP 4
#define BINDING_AO_MAP 5
#define BINDING_EMISSIVE_MAP 6
// The PBR extensions' maps (assets::material_layers::LayerMap order), bound by every material
// (neutral texels where absent) and read only by the layered forward shader.
#define BINDING_LAYER_FIRST 7
#define LAYER_MAPS 12

struct FrameUniforms {
    mat4 view_proj;
    mat4 inverse_view_proj;
    mat4 view;
    vec4 camera_position;   // xyz world position, w unused
    vec4 ambient;           // rgb colour x intensity (no map), w the prefiltered cube's last mip (0: no map)
    vec4 sky_color;         // rgb, w unused
    vec4 exposure;          // x exposure multiplier, yzw unused
    uvec4 counts;           // x lights, y objects, z light tiles per row, w unused
    vec4 viewport;          // xy size in pixels, zw 1 / size
    mat4 projection;
    mat4 inverse_projection;
    vec4 fog_color;         // rgb linear, w mode (FOG_*)
    vec4 fog_params;        // x start, y end (linear), z density (exponential), w unused
    uvec4 post;             // x tonemap operator (TONEMAP_*), y skybox bound (0/1), z transparent background (0/1), w the Sample Viewer's sky projection (0/1)
    vec4 fog_height;        // height fog: x base height, y falloff, z density, w 1 when on
    vec4 environment;       // x intensity, y cos / z sin of the rotation about +Y, w background mip (-1: own LOD)
    mat4 previous_view_proj; // last frame's view-projection without its jitter (this frame's with no history)
    vec4 temporal;          // xy this frame's sub-pixel jitter in NDC (in view_proj), z texture LOD bias, w unused
};

// FOG_*, TONEMAP_*, LIGHT_* (kinds) and LIGHT_TILE_SIZE are defined by the compiler from
// src/shaders/constants.rs, the one source Rust reads too.

struct GpuLight {
    vec4 position_range;    // xyz world position, w range (point, spot)
    vec4 direction_kind;    // xyz unit direction the light shines along, w kind (as float)
    vec4 radiance;          // rgb colour x intensity, w unused
    vec4 cone;              // x cos(inner), y cos(outer) (spot), z first shadow view (-1: none), w shadow views
    vec4 shadow;            // x depth bias, y normal bias (texels), z PCF tent half-width (texels), w PCSS size (0: off)
};

// One view a shadow map was rendered from. Directional lights own `cone.w` consecutive views
// (their cascades) starting at `cone.z`; spot lights one; point lights six (their cube faces).
struct ShadowView {
    mat4 view_proj;
    vec4 params;            // x texel size (world; per unit view depth if perspective), y cascade split or far plane,
                            // z layer, w depth range in world units (orthographic) or minus the near plane (perspective)
};

struct ObjectData {
    mat4 model;
    mat4 normal_matrix;     // inverse transpose of the model's upper 3x3, in a mat4 for layout
    mat4 previous_model;    // last frame's model matrix (the same when the object did not move)
    uvec4 motion;           // x: pool vertices from each vertex to its position of the frame before (a deformed mesh's; 0: its own), yzw unused
};

struct MaterialUniforms {
    vec4 albedo;            // linear rgb, a alpha
    vec4 emissive;          // rgb linear, a unused
    vec4 params;            // x roughness, y metallic, z normal scale, w alpha cutoff (0: opaque)
    vec4 uv_transform;      // xy scale, zw offset
    vec4 uv_rotation;       // x cos, y sin of the UV rotation (after scale, before offset); z occlusion strength
    uvec4 map_flags;        // x bit i: map at binding i+1 reads the second UV set; y 1: roughness in G and metallic in B (glTF); z 1: vertex colour multiplies albedo; w bit i: the material has the map at binding i+1
    uvec4 anisotropy;       // most probes of the shader's anisotropic filter: x albedo, y normal, z emissive map
    // glTF PBR extensions (assets/material_layers.rs); read by the layered forward shader only.
    vec4 clearcoat;         // x factor, y roughness, z normal map scale, w ior (the base's, for the coat's F0)
    vec4 sheen;             // rgb colour, a roughness
    vec4 specular;          // rgb F0 colour factor, a factor
    vec4 transmission;      // x factor, y thickness, z attenuation distance (0: none), w dispersion
    vec4 attenuation;       // rgb attenuation colour, w ior
    vec4 iridescence;       // x factor, y film ior, z thickness minimum nm, w maximum nm
    vec4 anisotropy_layer;  // x cos, y sin of the direction's rotation, z strength
    uvec4 layers;           // x extension bits (LAYER_*), y bit i: layer map i present, z bit i: layer map i reads the second UV set
};

// Push constants of mesh draws.
struct DrawPush {
    uint object;
    uint pad0;
    uint pad1;
    uint pad2;
};

#endif
