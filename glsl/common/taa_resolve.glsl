// Temporal anti-aliasing and upscaling, included by post/taa.frag (at the native resolution) and
// post/taa_upscale.frag (below it, where TAA_UPSCALE is defined): each output pixel blends this
// frame's jittered sample with the history (every earlier frame's, reprojected), after Karis
// ("High Quality Temporal Supersampling", 2014) and Playdead's INSIDE TAA (Pedersen 2016). It
// looks at the neighbourhood of the input texel its sample comes from (the texel and its four
// edge neighbours): at the native resolution it fetches it here; when upscaling, many output
// pixels share each texel, so post/taa_neighbourhood.frag has summed it up once per texel:
// - the history is fetched where the pixel was last frame: the velocity of the nearest surface
//   in the neighbourhood (dilated, so edges move with their object), or for the sky the
//   camera's motion alone; through a 5-tap Catmull-Rom filter (sharp where bilinear blurs);
// - it is clipped towards the neighbourhood's mean, into the box of mean +- gamma sigma in YCoCg
//   (Salvi 2016, variance clipping), which rejects what the current frame no longer shows
//   (disocclusion, lighting change) without the flicker of a min/max clamp;
// - where the history cannot be stale it is not clipped: the lights are as the frame before and
//   the pixel's motion agrees with the motion its history was reprojected by (kept beside the
//   history), so it shows the surface it showed rather than one just uncovered. The clip is
//   what erases detail thinner than a pixel, which one jittered frame shows only now and then:
//   unclipped, a still view converges to a supersampled image and a moving one keeps it;
// - the history is a weighted mean whose weight (in alpha) grows by each sample's weight up to
//   a cap (3 samples where the pixel moves or its history is clipped, 32 where it is trusted
//   and still): the first frames average evenly, later ones blend exponentially;
// - the current sample counts fully in the output pixel it lands in and hardly at all in its
//   neighbours (a box, which on thin geometry beat a Gaussian fit of Blackman-Harris, Karis'
//   2014 slides: FLIP 0.0072 against 0.0090), so at a render scale below 1 each output pixel
//   accumulates the samples that land in it and the history is a supersampled image.
// TAA runs after tonemapping (as INSIDE's does): the values blended are what is displayed, so
// exposure and the operator are already in them and a bright sample cannot outweigh its
// neighbours (the 1 / (1 + luma) weights of a TAA before tonemapping are not needed).
// Written to the new history (16-bit UNORM) and to the LDR image the post chain starts from.
#include "common/shared.glsl"
#include "common/taa.glsl"

layout(set = SET_FRAME, binding = BINDING_FRAME_UNIFORMS) uniform Frame { FrameUniforms frame; };
layout(set = 1, binding = 0) uniform sampler2D current_image;   // tonemapped, render resolution
layout(set = 1, binding = 3) uniform sampler2D history_image;   // output resolution
layout(set = 1, binding = 4) uniform sampler2D motion_history;  // output resolution, UV units
#ifdef TAA_UPSCALE
// post/taa_neighbourhood.frag's, render resolution: the neighbourhood's mean and standard
// deviation in YCoCg, the dilated velocity's x and y in alpha (SKY_VELOCITY: only sky around).
layout(set = 1, binding = 5) uniform sampler2D neighbourhood_mean;
layout(set = 1, binding = 6) uniform sampler2D neighbourhood_sigma;
#else
layout(set = 1, binding = 1) uniform sampler2D depth_image;     // render resolution, reverse-Z
layout(set = 1, binding = 2) uniform sampler2D velocity_image;  // render resolution, UV units
#endif

layout(push_constant) uniform Push {
    // x 1 when the history holds last frame, y the most weight a moving pixel's history may
    // hold (in samples at a pixel's centre), zw the output size in pixels.
    vec4 params;
    // x 1 when the lights are as the frame before: history whose motion agrees is kept unclipped;
    // y the most weight a trusted, still pixel's history may hold.
    vec4 mode;
} push;

layout(location = 0) in vec2 in_uv;
layout(location = 0) out vec4 out_history;
layout(location = 1) out vec2 out_motion;
layout(location = 2) out vec4 out_color;

// How wide the clip box is, in standard deviations.
const float GAMMA = 1.0;
// Motion disagreement (output pixels a frame) below which the history is trusted unclipped and
// above which it is clipped fully.
const float TRUSTED_DISAGREEMENT = 0.1;
const float CLIPPED_DISAGREEMENT = 0.5;
// The history's alpha holds its weight (in samples) over this, to fit the 16-bit UNORM format.
const float HISTORY_WEIGHT_SCALE = 64.0;
// What a sample counts for in an output pixel it does not land in (see `confidence`).
const float FAR_SAMPLE_WEIGHT = 0.02;

float luma(vec3 c) {
    return dot(c, vec3(0.2126, 0.7152, 0.0722));
}

// Catmull-Rom of the history at `uv`: the 4x4 taps' weights folded into 5 bilinear fetches
// (the four corner taps, whose weights are smallest, dropped and the rest renormalised); in
// alpha, the history's weight there, bilinear.
vec4 history_catmull_rom(vec2 uv, vec2 size) {
    vec2 position = uv * size;
    vec2 centre = floor(position - 0.5) + 0.5;
    vec2 f = position - centre;
    vec2 w0 = f * (-0.5 + f * (1.0 - 0.5 * f));
    vec2 w1 = 1.0 + f * f * (-2.5 + 1.5 * f);
    vec2 w2 = f * (0.5 + f * (2.0 - 1.5 * f));
    vec2 w3 = f * f * (-0.5 + 0.5 * f);
    vec2 w12 = w1 + w2;
    vec2 t0 = (centre - 1.0) / size;
    vec2 t3 = (centre + 2.0) / size;
    vec2 t12 = (centre + w2 / w12) / size;
    vec3 sum = texture(history_image, vec2(t12.x, t0.y)).rgb * (w12.x * w0.y)
             + texture(history_image, vec2(t0.x, t12.y)).rgb * (w0.x * w12.y)
             + texture(history_image, t12).rgb * (w12.x * w12.y)
             + texture(history_image, vec2(t3.x, t12.y)).rgb * (w3.x * w12.y)
             + texture(history_image, vec2(t12.x, t3.y)).rgb * (w12.x * w3.y);
    float weight = w12.x * w0.y + w0.x * w12.y + w12.x * w12.y + w3.x * w12.y + w12.x * w3.y;
    // Catmull-Rom's negative lobes overshoot at an edge; resampled every frame, an unclipped
    // history would keep the overshoot and build a halo beside every edge. Clamped to the four
    // texels around the point (what bilinear would blend), it stays sharp without ringing.
    ivec2 corner = ivec2(centre - 0.5);
    ivec2 last = ivec2(size) - 1;
    vec4 a = texelFetch(history_image, clamp(corner, ivec2(0), last), 0);
    vec4 b = texelFetch(history_image, clamp(corner + ivec2(1, 0), ivec2(0), last), 0);
    vec4 c = texelFetch(history_image, clamp(corner + ivec2(0, 1), ivec2(0), last), 0);
    vec4 d = texelFetch(history_image, clamp(corner + ivec2(1, 1), ivec2(0), last), 0);
    vec3 lo = min(min(a.rgb, b.rgb), min(c.rgb, d.rgb));
    vec3 hi = max(max(a.rgb, b.rgb), max(c.rgb, d.rgb));
    // The four texels are the bilinear footprint and `f` its fraction: the weight without a
    // sixth fetch.
    float history_weight = mix(mix(a.a, b.a, f.x), mix(c.a, d.a, f.x), f.y);
    return vec4(clamp(sum / weight, lo, hi), history_weight);
}

// `h` moved towards the box's centre until it is inside the box (INSIDE's clip, not a clamp,
// which would shift its hue).
vec3 clip_to_box(vec3 lo, vec3 hi, vec3 h) {
    vec3 centre = 0.5 * (hi + lo);
    vec3 extent = 0.5 * (hi - lo) + 1e-5;
    vec3 v = h - centre;
    vec3 a = abs(v / extent);
    float m = max(a.x, max(a.y, a.z));
    return m > 1.0 ? centre + v / m : h;
}

void main() {
    vec2 out_size = push.params.zw;
    vec2 in_size = frame.viewport.xy;
    vec2 uv = gl_FragCoord.xy / out_size;
    // The jitter moved the picture by `temporal.xy` in NDC (+y up): the unjittered point at `uv`
    // was rendered at uv + jitter_uv.
    vec2 jitter_uv = vec2(0.5, -0.5) * frame.temporal.xy;
    vec2 q = (uv + jitter_uv) * in_size - 0.5; // input texel coordinates, centres on integers
    ivec2 nearest = ivec2(floor(q + 0.5));
    ivec2 last = ivec2(in_size) - 1;

    // The neighbourhood of the texel the pixel's sample comes from: the texel and its four edge
    // neighbours (a plus; the full 3x3 costs twice the fetches, on a CPU device most of this
    // pass's time, for no measured gain).
    ivec2 at = clamp(nearest, ivec2(0), last);
    vec3 current = texelFetch(current_image, at, 0).rgb;
#ifdef TAA_UPSCALE
    vec4 mean_and_x = texelFetch(neighbourhood_mean, at, 0);
    vec4 sigma_and_y = texelFetch(neighbourhood_sigma, at, 0);
    vec3 mean = mean_and_x.rgb;
    vec3 sigma = sigma_and_y.rgb;
    vec2 velocity = vec2(mean_and_x.a, sigma_and_y.a);
#else
    vec3 mean, sigma;
    vec2 velocity;
    summarize_neighbourhood(current_image, depth_image, velocity_image, at, last, mean, sigma, velocity);
#endif
    if (velocity.x == SKY_VELOCITY) {
        // Only sky around: it moves with the camera's rotation (a point at the far plane, or
        // at infinity, where w = 0 still reprojects as a direction).
        vec2 ndc = vec2(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0) + frame.temporal.xy;
        vec4 before = frame.previous_view_proj * (frame.inverse_view_proj * vec4(ndc, 0.0, 1.0));
        vec2 before_uv = vec2(0.5 + 0.5 * before.x / before.w, 0.5 - 0.5 * before.y / before.w);
        velocity = uv - before_uv;
    }
    vec2 before_uv = uv - velocity;
    out_motion = velocity;
    bool on_screen = all(greaterThanEqual(before_uv, vec2(0.0))) && all(lessThanEqual(before_uv, vec2(1.0)));
    // The current sample's distance from the pixel's centre, in output pixels, and how much it
    // counts there: fully inside the output pixel, little outside it (at a render scale below 1
    // most output pixels have no sample of their own in a given frame).
    vec2 offset = (vec2(nearest) - q) * (out_size / in_size);
    float confidence = max(abs(offset.x), abs(offset.y)) <= 0.5 ? 1.0 : FAR_SAMPLE_WEIGHT;
    if (push.params.x < 0.5 || !on_screen) {
        // No history here (the first frame, a reset, or a pixel that was off screen): this
        // frame alone, filtered to the output pixel, weighing what the sample there weighs, so
        // the first sample that lands inside the pixel replaces an interpolated one.
        vec3 c = texture(current_image, uv + jitter_uv).rgb;
        out_history = vec4(c, confidence / HISTORY_WEIGHT_SCALE);
        out_color = vec4(c, 1.0);
        return;
    }
    vec4 fetched = history_catmull_rom(before_uv, out_size);
    vec3 history = fetched.rgb;
    float history_weight = fetched.a * HISTORY_WEIGHT_SCALE;
    vec2 previous_motion = texelFetch(motion_history, ivec2(clamp(before_uv * out_size, vec2(0.0), out_size - 1.0)), 0).xy;
    float disagreement = length((velocity - previous_motion) * out_size);
    float trust = push.mode.x * (1.0 - smoothstep(TRUSTED_DISAGREEMENT, CLIPPED_DISAGREEMENT, disagreement));
    vec3 clipped = from_ycocg(clip_to_box(mean - GAMMA * sigma, mean + GAMMA * sigma, to_ycocg(history)));
    history = mix(clipped, history, trust);

    // A long history only where it is trusted and its pixel nearly still (resampling a moving
    // history each frame blurs it a little more the longer it is kept).
    float settled = trust * (1.0 - smoothstep(0.0, 0.5, length(velocity * out_size)));
    float max_weight = mix(push.params.y, push.mode.y, settled);
    history_weight = min(history_weight, max_weight);
    float alpha = confidence / (history_weight + confidence + 1e-4);
    vec3 result = mix(history, current, alpha);
    out_history = vec4(result, min(history_weight + confidence, max_weight) / HISTORY_WEIGHT_SCALE);
    out_color = vec4(result, 1.0);
}
