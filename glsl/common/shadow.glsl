// Shadow lookups for the lighting pass (docs/architecture.md, "Shadows", has the formulas).
//
// Every map (cascades, spot maps and the six faces of each point-light cube, the latter through a
// 2D-array view of the cube array) is read the same way: the receiver is offset by biases sized in
// texels of the map it is read from, then a tent of half-width R texels is centred on its
// continuous position and every texel under it is compared and weighted by the tent's height at
// that texel's centre. That is PCF with bilinear-weighted taps (Castano's optimised PCF, as in The
// Witness): the weights move continuously with the receiver, so an edge crossing the texels
// diagonally gives a straight ramp, not stair-steps. Depth formats are not linearly filterable on
// lavapipe, so the taps are textureGather of 2x2 texels and the weights are done here; gather reads
// the base level and needs no derivatives, so nothing here depends on the quad's other pixels (this
// runs in the per-light loop, whose control flow diverges).
//
// Each tap compares against the receiver's plane, not its centre depth (receiver-plane depth bias):
// the plane's depth at the tap texel's centre, from the geometric normal, so a sloped receiver does
// not shadow itself at the kernel's far taps. Reverse-Z: a receiver is lit when its depth is at
// least the stored occluder depth.
//
// With a light `soft.size`, PCSS (Fernando 2005): a blocker search averages the occluders' distance
// from the light, and the tent's half-width follows the penumbra that blocker-receiver distance
// gives, so shadows are hard at contact and soften away from it.
#ifndef PIAZZA_SHADOW_GLSL
#define PIAZZA_SHADOW_GLSL

#include "common/shared.glsl"
#include "common/lights.glsl"

layout(set = SET_FRAME, binding = BINDING_SHADOW_VIEWS, std430) readonly buffer ShadowViews { ShadowView shadow_views[]; };
// The lighting pass reads the maps from its set 1; the forward pass defines SHADOW_SET 2 (its set
// 1 is the material's).
#ifndef SHADOW_SET
#define SHADOW_SET 1
#endif
layout(set = SHADOW_SET, binding = 5) uniform sampler2DArray shadow_maps;
// Every point-light cube's six faces as layers of a 2D array (face f of cube c is layer 6c + f).
layout(set = SHADOW_SET, binding = 6) uniform sampler2DArray shadow_faces;

// SHADOW_NEAR (point and spot near plane from half a unit of range up), SHADOW_MAX_KERNEL
// (widest PCSS tent, texels) and SHADOW_FACE_GUARD (the point faces' guard band) come from
// src/shaders/constants.rs.

// Where a receiver lands in one shadow view, and the plane it lies in there.
struct ShadowCoord {
    vec2 texel;        // continuous position in texels (texel i's centre is at i + 0.5)
    float depth;       // reverse-Z depth of the (biased) receiver
    vec2 gradient;     // depth change per texel across the receiver's plane
    float layer;
    float texel_world; // world size of one texel at the receiver
    float map_size;
    bool inside;       // false: outside the view, where nothing casts
};

vec3 shadow_project(mat4 view_proj, vec3 p, float size) {
    vec4 clip = view_proj * vec4(p, 1.0);
    vec3 ndc = clip.xyz / clip.w;
    // Rendered with the negative-height viewport: NDC +y is row 0.
    return vec3((ndc.x * 0.5 + 0.5) * size, (0.5 - ndc.y * 0.5) * size, ndc.z);
}

// The receiver P (geometric normal Ng, unit direction to the light L) in view `view_index`, offset
// along Ng by `normal_texels` texels (scaled by the sine of the angle to the light: no slope, no
// offset) and towards the light by `depth_texels` texels.
ShadowCoord shadow_coord(uint view_index, vec3 P, vec3 Ng, vec3 L, vec2 bias_texels, sampler2DArray maps) {
    ShadowView view = shadow_views[view_index];
    ShadowCoord c;
    c.map_size = float(textureSize(maps, 0).x);
    c.layer = view.params.z;
    // params.x is a texel's world size (orthographic) or its size per unit of view depth
    // (perspective); clip.w is 1 or that depth.
    c.texel_world = view.params.x * (view.view_proj * vec4(P, 1.0)).w;
    float NoL = clamp(dot(Ng, L), 0.1, 1.0);
    float sine = sqrt(1.0 - NoL * NoL);
    vec3 biased = P + c.texel_world * (Ng * (bias_texels.y * sine) + L * bias_texels.x);
    vec3 p0 = shadow_project(view.view_proj, biased, c.map_size);
    c.texel = p0.xy;
    c.depth = p0.z;
    c.inside = all(greaterThanEqual(p0.xy, vec2(0.0))) && all(lessThanEqual(p0.xy, vec2(c.map_size)))
        && p0.z >= 0.0 && p0.z <= 1.0;
    // The receiver's plane in the map: two tangents, one texel long, projected; solve for the depth
    // change per texel (x, y).
    vec3 t1 = normalize(abs(Ng.y) < 0.99 ? cross(Ng, vec3(0.0, 1.0, 0.0)) : cross(Ng, vec3(1.0, 0.0, 0.0)));
    vec3 t2 = cross(Ng, t1);
    vec3 d1 = shadow_project(view.view_proj, biased + t1 * c.texel_world, c.map_size) - p0;
    vec3 d2 = shadow_project(view.view_proj, biased + t2 * c.texel_world, c.map_size) - p0;
    float det = d1.x * d2.y - d1.y * d2.x;
    vec2 gradient = abs(det) > 1e-8 ? vec2(d2.y * d1.z - d1.y * d2.z, d1.x * d2.z - d2.x * d1.z) / det : vec2(0.0);
    // At most the slope of a plane 84 degrees from facing the light (tan = 10): beyond it the plane
    // is nearly edge-on and its light is near zero anyway.
    float per_texel = abs(shadow_project(view.view_proj, biased + L * c.texel_world, c.map_size).z - p0.z);
    float longest = length(gradient);
    c.gradient = longest > 10.0 * per_texel ? gradient * (10.0 * per_texel / longest) : gradient;
    return c;
}

// The tent weight of a texel whose centre is `offset` texels from the receiver.
float tent(vec2 offset, float radius) {
    vec2 w = max(vec2(radius) - abs(offset), vec2(0.0));
    return w.x * w.y;
}

// Fraction of the tent of half-width `radius` texels around the receiver that is lit.
float shadow_filter(ShadowCoord c, float radius, sampler2DArray maps) {
    // Texels with a positive weight: centres strictly within `radius` of the receiver.
    ivec2 first = ivec2(floor(c.texel - 0.5 - radius)) + 1;
    ivec2 last = ivec2(ceil(c.texel - 0.5 + radius)) - 1;
    int top = int(c.map_size) - 2;
    float lit = 0.0;
    float total = 0.0;
    for (int by = first.y; by <= last.y; by += 2) {
        for (int bx = first.x; bx <= last.x; bx += 2) {
            // One gather reads texels (b, b + 1): sampled at their shared corner. Blocks past the
            // map's edge are clamped inside it (their texels then count twice; the weights stay
            // those of the texels actually read).
            ivec2 b = clamp(ivec2(bx, by), ivec2(0), ivec2(top));
            vec4 stored = textureGather(maps, vec3((vec2(b) + 1.0) / c.map_size, c.layer));
            // Gather order: (0, 1), (1, 1), (1, 0), (0, 0) from the block's corner texel.
            vec2 centres[4] = vec2[4](vec2(b) + vec2(0.5, 1.5), vec2(b) + vec2(1.5, 1.5),
                                      vec2(b) + vec2(1.5, 0.5), vec2(b) + vec2(0.5, 0.5));
            for (int k = 0; k < 4; ++k) {
                vec2 offset = centres[k] - c.texel;
                float w = tent(offset, radius);
                float receiver = c.depth + dot(c.gradient, offset);
                lit += w * (receiver >= stored[k] ? 1.0 : 0.0);
                total += w;
            }
        }
    }
    return total > 0.0 ? lit / total : 1.0;
}

// A perspective (spot or point) view's near plane, which rides in -params.w: SHADOW_NEAR, or a
// tenth of a short light's range (views::perspective_planes).
float shadow_view_near(ShadowView view) {
    return -view.params.w;
}

// Distance from the light of a stored or receiver depth (world units): along the light from the
// view's near plane (orthographic), or the view depth (perspective, reverse-Z).
float shadow_distance(ShadowView view, float depth) {
    if (view.params.w > 0.0) {
        return (1.0 - depth) * view.params.w;
    }
    float far = view.params.y;
    float near = shadow_view_near(view);
    return near * far / (depth * (far - near) + near);
}

// PCSS: the tent half-width (texels) for this receiver, or 0 where no blocker is near (lit).
// `size` is the light's world size (spot, point) or twice the tangent of half its angular
// diameter (directional: penumbra width per unit of blocker-receiver distance).
float penumbra_radius(ShadowCoord c, uint view_index, bool directional, float size, float base, sampler2DArray maps) {
    ShadowView view = shadow_views[view_index];
    // A 4 x 4 grid of gathers (64 texels) over the search square, centred on the receiver.
    float reach = SHADOW_MAX_KERNEL;
    float blockers = 0.0;
    float blocker_depth = 0.0;
    int top = int(c.map_size) - 2;
    for (int j = 0; j < 4; ++j) {
        for (int i = 0; i < 4; ++i) {
            vec2 at = c.texel + (vec2(i, j) - 1.5) * (reach / 2.0);
            ivec2 b = clamp(ivec2(floor(at - 0.5)), ivec2(0), ivec2(top));
            vec4 stored = textureGather(maps, vec3((vec2(b) + 1.0) / c.map_size, c.layer));
            vec2 centres[4] = vec2[4](vec2(b) + vec2(0.5, 1.5), vec2(b) + vec2(1.5, 1.5),
                                      vec2(b) + vec2(1.5, 0.5), vec2(b) + vec2(0.5, 0.5));
            for (int k = 0; k < 4; ++k) {
                float receiver = c.depth + dot(c.gradient, centres[k] - c.texel);
                if (stored[k] > receiver) {
                    blockers += 1.0;
                    blocker_depth += stored[k];
                }
            }
        }
    }
    if (blockers == 0.0) {
        return 0.0;
    }
    float d_blocker = shadow_distance(view, blocker_depth / blockers);
    float d_receiver = shadow_distance(view, c.depth);
    float gap = max(d_receiver - d_blocker, 0.0);
    float width = directional ? size * gap : size * gap / max(d_blocker, shadow_view_near(view));
    return clamp(0.5 * width / c.texel_world, base, SHADOW_MAX_KERNEL);
}

// How much of the light reaches the receiver through view `view_index`: PCF with the kernel
// `light.shadow.z` (shadow_filter + 1 texels), or PCSS with `light.shadow.w` > 0.
float view_visibility(GpuLight light, uint view_index, vec3 P, vec3 Ng, vec3 L, sampler2DArray maps) {
    ShadowCoord c = shadow_coord(view_index, P, Ng, L, light.shadow.xy, maps);
    if (!c.inside) {
        return 1.0;
    }
    float radius = light.shadow.z;
#ifndef PIAZZA_NO_SOFT_SHADOWS
    if (light.shadow.w > 0.0) {
        bool directional = uint(light.direction_kind.w) == LIGHT_DIRECTIONAL;
        radius = penumbra_radius(c, view_index, directional, light.shadow.w, 1.0, maps);
        if (radius == 0.0) {
            return 1.0;
        }
    }
#endif
    return shadow_filter(c, radius, maps);
}

// How much of `light` reaches P (1 lit, 0 in shadow) from its shadow maps. Directional: the
// cascade holding the point by camera distance, blended with the next over the last tenth of its
// range so seams do not show. Spot: its one map. Point: the cube face the receiver lies towards
// (the major axis of its direction from the light, in Vulkan's face order +X, -X, +Y, -Y, +Z,
// -Z), read like any other perspective map. The view is chosen first and filtered by one call
// (two in a cascade's blend band): llvmpipe runs a branch's body for a group of pixels as soon as
// one of them takes it, so a filter call per light kind and per cascade cost each of them.
float light_shadow(GpuLight light, vec3 P, vec3 Ng, vec3 L, float view_distance) {
    uint kind = uint(light.direction_kind.w);
    uint view = uint(light.cone.z);
    if (light_kind_is(PIAZZA_SHADOWED_KINDS, kind, LIGHT_POINT)) {
        vec3 d = P - light.position_range.xyz;
        vec3 a = abs(d);
        uint face = a.x >= a.y && a.x >= a.z ? (d.x > 0.0 ? 0u : 1u)
                  : a.y >= a.z               ? (d.y > 0.0 ? 2u : 3u)
                                             : (d.z > 0.0 ? 4u : 5u);
        return view_visibility(light, view + face, P, Ng, L, shadow_faces);
    }
    float blend = 0.0;
    if (light_kind_is(PIAZZA_SHADOWED_KINDS, kind, LIGHT_DIRECTIONAL)) {
        uint count = uint(light.cone.w);
        uint c = 0u;
        while (c + 1u < count && view_distance > shadow_views[view + c].params.y) {
            ++c;
        }
        float split = shadow_views[view + c].params.y;
        if (view_distance > split) {
            return 1.0; // beyond the last cascade: unshadowed
        }
        float start = c == 0u ? 0.0 : shadow_views[view + c - 1u].params.y;
        float band = (split - start) * 0.1;
        float t = clamp((view_distance - (split - band)) / max(band, 1e-4), 0.0, 1.0);
        blend = c + 1u < count ? t : 0.0;
        view += c;
    }
    float v = view_visibility(light, view, P, Ng, L, shadow_maps);
    if (blend > 0.0) {
        v = mix(v, view_visibility(light, view + 1u, P, Ng, L, shadow_maps), blend);
    }
    return v;
}

#endif
