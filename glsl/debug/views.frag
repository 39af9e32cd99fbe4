#version 460
// Full-screen debug views of the G-buffer and shadow maps, shown raw. Data (normals, roughness,
// metallic, depth, AO, shadow depth) is written so the display byte is the value x 255: the
// output is sRGB, so the value is decoded first and the hardware's encode undoes it. Colours
// (albedo, emissive) are written linear, so the display shows them as the material stored them.
// The cascades view tints the shaded image (alpha-blended) by the cascade each pixel samples.
#include "common/shared.glsl"

layout(set = SET_FRAME, binding = BINDING_FRAME_UNIFORMS) uniform Frame { FrameUniforms frame; };
layout(set = SET_FRAME, binding = BINDING_SHADOW_VIEWS, std430) readonly buffer Views { ShadowView views[]; };
layout(set = SET_FRAME, binding = BINDING_LIGHT_TILES, std430) readonly buffer LightTiles { uint light_tiles[]; };
layout(set = 1, binding = 0) uniform sampler2D albedo_metallic;
layout(set = 1, binding = 1) uniform sampler2D normal_roughness;
layout(set = 1, binding = 2) uniform sampler2D emissive_ao;
layout(set = 1, binding = 3) uniform sampler2D depth_buffer;
layout(set = 1, binding = 4) uniform sampler2D ao;
layout(set = 1, binding = 5) uniform sampler2DArray shadow_maps;
layout(set = 1, binding = 6) uniform sampler2DArray cube_faces;  // every cube's six faces
layout(set = 1, binding = 7) uniform sampler2D velocity;          // UV units a frame

// Modes: DebugView's order (src/render/passes/debug/mod.rs).
#define VIEW_ALBEDO 0u
#define VIEW_NORMAL 1u
#define VIEW_ROUGHNESS 2u
#define VIEW_METALLIC 3u
#define VIEW_DEPTH 4u
#define VIEW_AO 5u
#define VIEW_EMISSIVE 6u
#define VIEW_SHADOW 7u
#define VIEW_CASCADES 8u
#define VIEW_LIGHT_TILES 9u
#define VIEW_VELOCITY 10u

layout(push_constant) uniform Push {
    uint mode;
    uint first_layer;   // shadow: first 2D layer shown
    uint layer_count;   // shadow: layers tiled
    uint first_view;    // cascades: the sun's first shadow view
    uint view_count;    // cascades: its cascades (0: no shadowed sun)
    uint face_count;    // shadow: point-light cube faces tiled after the layers
    uint pad1;
    uint pad2;
    vec4 params;        // x camera near, y camera far
} view;

layout(location = 0) in vec2 in_uv;
layout(location = 0) out vec4 out_color;

const vec3 CASCADE_COLORS[4] = vec3[4](
    vec3(1.0, 0.15, 0.15), vec3(0.15, 1.0, 0.15), vec3(0.2, 0.4, 1.0), vec3(1.0, 1.0, 0.15));

vec3 srgb_to_linear(vec3 c) {
    return mix(c / 12.92, pow((c + 0.055) / 1.055, vec3(2.4)), greaterThan(c, vec3(0.04045)));
}

vec4 data(vec3 value) {
    return vec4(srgb_to_linear(clamp(value, 0.0, 1.0)), 1.0);
}

// Distance in front of the camera (along its view axis) of the pixel at depth `d`.
float view_distance(vec2 ndc, float d) {
    vec4 p = frame.inverse_projection * vec4(ndc, d, 1.0);
    return -p.z / p.w;
}

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    vec2 ndc = vec2(in_uv.x * 2.0 - 1.0, 1.0 - in_uv.y * 2.0);
    float depth = texelFetch(depth_buffer, pixel, 0).r;
    if (view.mode == VIEW_ALBEDO) {
        out_color = vec4(texelFetch(albedo_metallic, pixel, 0).rgb, 1.0);
    } else if (view.mode == VIEW_NORMAL) {
        vec3 n = texelFetch(normal_roughness, pixel, 0).xyz;
        out_color = depth > 0.0 ? data(normalize(n) * 0.5 + 0.5) : data(vec3(0.0));
    } else if (view.mode == VIEW_ROUGHNESS) {
        out_color = data(vec3(texelFetch(normal_roughness, pixel, 0).a));
    } else if (view.mode == VIEW_METALLIC) {
        out_color = data(vec3(texelFetch(albedo_metallic, pixel, 0).a));
    } else if (view.mode == VIEW_DEPTH) {
        // Log scale from near (0) to far (1): even steps per doubling of distance; empty is far.
        float near = view.params.x, far = view.params.y;
        float t = 1.0;
        if (depth > 0.0) {
            float dist = max(view_distance(ndc, depth), near);
            t = log(dist / near) / log(far / near);
        }
        out_color = data(vec3(t));
    } else if (view.mode == VIEW_AO) {
        out_color = data(vec3(texelFetch(ao, pixel, 0).r));
    } else if (view.mode == VIEW_EMISSIVE) {
        out_color = vec4(clamp(texelFetch(emissive_ao, pixel, 0).rgb, 0.0, 1.0), 1.0);
    } else if (view.mode == VIEW_SHADOW) {
        // Square tiles (every map is square) from the top-left, as large as the screen allows:
        // the 2D layers, then the cube faces (+X, -X, +Y, -Y, +Z, -Z of each point light).
        uint n = max(view.layer_count + view.face_count, 1u);
        vec2 screen = vec2(textureSize(albedo_metallic, 0));
        uint cols = 1u;
        float side = 0.0;
        for (uint c = 1u; c <= n; ++c) {
            float s = min(screen.x / float(c), screen.y / float((n + c - 1u) / c));
            if (s > side) {
                side = s;
                cols = c;
            }
        }
        vec2 grid = gl_FragCoord.xy / side;
        uvec2 tile = uvec2(grid);
        uint index = tile.x < cols ? tile.y * cols + tile.x : n;
        vec2 uv = fract(grid);
        if (index < view.layer_count) {
            out_color = data(vec3(texture(shadow_maps, vec3(uv, float(view.first_layer + index))).r));
        } else if (index < view.layer_count + view.face_count) {
            out_color = data(vec3(texture(cube_faces, vec3(uv, float(index - view.layer_count))).r));
        } else {
            out_color = data(vec3(0.1, 0.0, 0.1));
        }
    } else if (view.mode == VIEW_CASCADES) {
        out_color = vec4(0.0);
        if (depth > 0.0 && view.view_count > 0u) {
            float dist = view_distance(ndc, depth);
            for (uint c = 0u; c < view.view_count; ++c) {
                if (dist <= views[view.first_view + c].params.y) {
                    out_color = vec4(CASCADE_COLORS[c % 4u], 0.35);
                    break;
                }
            }
        }
    } else if (view.mode == VIEW_LIGHT_TILES) {
        // Over the shaded image: the tile's light count as a heat colour, tile edges darker.
        uvec2 tile = uvec2(gl_FragCoord.xy) / LIGHT_TILE_SIZE;
        uint count = light_tiles[2u * (tile.y * frame.counts.z + tile.x) + 1u];
        vec3 heat = count <= 4u ? mix(vec3(0.0, 0.2, 1.0), vec3(0.0, 1.0, 0.2), float(count - 1u) / 3.0)
                  : count <= 8u ? mix(vec3(0.0, 1.0, 0.2), vec3(1.0, 1.0, 0.0), float(count - 4u) / 4.0)
                                : mix(vec3(1.0, 1.0, 0.0), vec3(1.0, 0.0, 0.0), min(float(count - 8u) / 8.0, 1.0));
        uvec2 in_tile = uvec2(gl_FragCoord.xy) % LIGHT_TILE_SIZE;
        bool edge = in_tile.x == 0u || in_tile.y == 0u;
        out_color = count == 0u ? vec4(0.0, 0.0, 0.0, edge ? 0.3 : 0.0) : vec4(edge ? heat * 0.5 : heat, 0.45);
    } else if (view.mode == VIEW_VELOCITY) {
        vec2 pixels = texelFetch(velocity, pixel, 0).xy * frame.viewport.xy * vec2(1.0, -1.0);
        out_color = data(vec3(clamp(0.5 + pixels / 16.0, 0.0, 1.0), 0.5));
    } else {
        out_color = vec4(1.0, 0.0, 1.0, 1.0);
    }
}
