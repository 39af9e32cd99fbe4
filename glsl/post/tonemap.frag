#version 460
// Composite and tonemap, in HDR: the sky where depth is empty (cube map, else a vertical
// gradient), fog from depth (linear, exponential, exponential squared; the sky fogged towards
// the horizon), then exposure and the scene's operator into an sRGB target.
#include "common/shared.glsl"
#include "common/tonemap.glsl"
#include "common/ibl.glsl"

layout(set = SET_FRAME, binding = BINDING_FRAME_UNIFORMS) uniform Frame { FrameUniforms frame; };
#include "common/sample_viewer_sky.glsl"
layout(set = 1, binding = 0) uniform sampler2D hdr;
layout(set = 1, binding = 1) uniform sampler2D depth_buffer;
layout(set = 1, binding = 2) uniform samplerCube skybox;

// Which part runs (`TonemapStage` in src/render/passes/tonemap.rs): with bloom the composite writes HDR
// radiance, bloom runs on it, and the tonemap reads the result back from `hdr`.
layout(push_constant) uniform TonemapPush { uint stage; } push;
const uint STAGE_COMPOSITE_ONLY = 1u;

// The scene's operator and fog mode as specialisation constants (render/passes/tonemap.rs builds one
// pipeline per pair in use): llvmpipe runs every branch a group of pixels has in its code, so
// seven unused operators and two fog modes cost as if taken. ANY reads them from the frame.
const uint ANY = 0xffffffffu;
layout(constant_id = 0) const uint SPEC_OPERATOR = ANY;
layout(constant_id = 1) const uint SPEC_FOG = ANY;
uint tonemap_operator() {
    return SPEC_OPERATOR == ANY ? frame.post.x : SPEC_OPERATOR;
}
uint fog_mode() {
    return SPEC_FOG == ANY ? uint(frame.fog_color.w) : SPEC_FOG;
}
const uint STAGE_TONEMAP_ONLY = 2u;
// Which pixels a pipeline runs on (src/render/passes/tonemap.rs draws both in one pass, each depth-tested
// against the scene depth so a pixel runs one of them): geometry's, which need no sky, or the
// sky's, which need no fog from depth. ANY: both, by the sampled depth.
layout(constant_id = 2) const uint SPEC_REGION = ANY;
const uint REGION_GEOMETRY = 1u;
const uint REGION_SKY = 2u;
bool is_sky(float depth) {
    return SPEC_REGION == ANY ? depth <= 0.0 : SPEC_REGION == REGION_SKY;
}
// The depth test runs before the shader (it writes no depth and discards nothing).
layout(early_fragment_tests) in;

layout(location = 0) in vec2 in_uv;
layout(location = 0) out vec4 out_color;

vec3 world_at(vec2 ndc, float depth) {
    vec4 p = frame.inverse_view_proj * vec4(ndc, depth, 1.0);
    return p.xyz / p.w;
}

vec3 sky(vec3 dir) {
    if (frame.post.y != 0u) {
        // An environment's background turns and scales live, as its light does (identity for a
        // skybox); `blur` reads the prefiltered cube at its mip, the others their own LOD.
        vec3 d = environment_direction(frame.environment, dir);
        vec3 radiance =
            frame.environment.w >= 0.0 ? textureLod(skybox, d, frame.environment.w).rgb : texture(skybox, d).rgb;
        return frame.environment.x * radiance;
    }
    // Zenith at the sky colour, a paler horizon, a darker ground below it.
    vec3 zenith = frame.sky_color.rgb;
    vec3 horizon = mix(zenith, vec3(1.0), 0.35);
    float up = dir.y;
    return up >= 0.0 ? mix(horizon, zenith, sqrt(up)) : mix(horizon, zenith * 0.4, sqrt(-up));
}

float fog_amount(float distance) {
    uint mode = fog_mode();
    if (mode == FOG_LINEAR) {
        return clamp((distance - frame.fog_params.x) / max(frame.fog_params.y - frame.fog_params.x, 1e-4), 0.0, 1.0);
    }
    if (mode == FOG_EXPONENTIAL) {
        return 1.0 - exp(-frame.fog_params.z * distance);
    }
    if (mode == FOG_EXPONENTIAL_SQUARED) {
        float x = frame.fog_params.z * distance;
        return 1.0 - exp(-x * x);
    }
    return 0.0;
}

// Exponential height fog between `from` and `to`: the density `d * exp(-falloff * (y - base))`
// integrated exactly along the segment (its limit when the segment is level).
float height_fog_amount(vec3 from, vec3 to) {
    if (frame.fog_height.w == 0.0) {
        return 0.0;
    }
    float base = frame.fog_height.x;
    float falloff = frame.fog_height.y;
    float density = frame.fog_height.z;
    float k = falloff * (to.y - from.y);
    float along = abs(k) > 1e-4 ? (1.0 - exp(-k)) / k : 1.0;
    float optical_depth = density * length(to - from) * exp(-falloff * (from.y - base)) * along;
    return 1.0 - exp(-optical_depth);
}

void main() {
    if (push.stage == STAGE_TONEMAP_ONLY) {
        vec3 composited = texelFetch(hdr, ivec2(gl_FragCoord.xy), 0).rgb;
        out_color = vec4(tonemap(composited * frame.exposure.x, tonemap_operator()), 1.0);
        return;
    }
    vec2 ndc = vec2(in_uv.x * 2.0 - 1.0, 1.0 - in_uv.y * 2.0);
    float depth = texelFetch(depth_buffer, ivec2(gl_FragCoord.xy), 0).r;
    vec3 color;
    // How much of the pixel is covered: 1 but where only blended surfaces are (their alpha).
    float coverage = 0.0;
    bool has_fog = fog_mode() != FOG_NONE;
    bool sky_pixel = is_sky(depth);
    if (sky_pixel) {
        // Reverse-Z: nothing drawn. The ray runs from the near plane (depth 1) to the far (0).
        vec3 dir = normalize(world_at(ndc, 0.0) - world_at(ndc, 1.0));
        if (frame.post.w != 0u) {
            dir = sample_viewer_sky_direction(dir);
        }
        color = sky(dir);
        if (has_fog) {
            // Geometry at infinity is fully fogged; the sky follows it at the horizon and
            // clears towards the zenith.
            float toward_horizon = 1.0 - smoothstep(0.0, 0.25, max(dir.y, 0.0));
            // Height fog thins upwards: the sky sees it over a long ray, most near the horizon.
            float height = height_fog_amount(frame.camera_position.xyz, frame.camera_position.xyz + dir * 1000.0);
            color = mix(color, frame.fog_color.rgb, max(toward_horizon, height));
        }
        // Blended surfaces over empty depth (the forward pass): premultiplied colour with its
        // coverage in alpha, over the sky. Without them the lighting pass left (0, 0, 0, 0).
        vec4 blended = texelFetch(hdr, ivec2(gl_FragCoord.xy), 0);
        coverage = blended.a;
        if (frame.post.z != 0u) {
            // Transparent background: the blended colour alone, its coverage in alpha.
            color = coverage > 0.0 ? blended.rgb / coverage : vec3(0.0);
        } else {
            color = blended.rgb + color * (1.0 - coverage);
        }
    } else {
        color = texelFetch(hdr, ivec2(gl_FragCoord.xy), 0).rgb;
        if (has_fog) {
            vec3 P = world_at(ndc, depth);
            float distance = length(P - frame.camera_position.xyz);
            float amount = 1.0 - (1.0 - fog_amount(distance)) * (1.0 - height_fog_amount(frame.camera_position.xyz, P));
            color = mix(color, frame.fog_color.rgb, amount);
        }
    }
    if (push.stage == STAGE_COMPOSITE_ONLY) {
        out_color = vec4(color, 1.0);
        return;
    }
    // A transparent background (Render-Fidelity scenarios) leaves alpha 0 where nothing is drawn
    // (and the coverage of blended surfaces alone).
    float alpha = (sky_pixel && frame.post.z != 0u) ? coverage : 1.0;
    out_color = vec4(tonemap(color * frame.exposure.x, tonemap_operator()), alpha);
}
