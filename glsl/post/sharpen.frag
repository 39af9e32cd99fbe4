#version 460
// Contrast-adaptive sharpening (after AMD's CAS): the sharpening weight shrinks where the local
// neighbourhood already spans a wide range, so edges do not ring. params0.x = strength in [0, 1]
// blends from the unsharpened image, so 0 is the identity.
#include "common/post.glsl"

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    vec3 c = source_at(p);
    vec3 n = source_at(p + ivec2(0, -1));
    vec3 s = source_at(p + ivec2(0, 1));
    vec3 w = source_at(p + ivec2(-1, 0));
    vec3 e = source_at(p + ivec2(1, 0));
    vec3 lo = min(c, min(min(n, s), min(w, e)));
    vec3 hi = max(c, max(max(n, s), max(w, e)));
    // Headroom to the nearer of 0 and 1, relative to the peak: small where contrast is high.
    vec3 amount = sqrt(clamp(min(lo, 1.0 - hi) / max(hi, 1e-5), 0.0, 1.0));
    // Peak negative lobe -1/5 (CAS's sharpest setting).
    vec3 lobe = -amount / 5.0;
    vec3 sharpened = clamp((c + (n + s + w + e) * lobe) / (1.0 + 4.0 * lobe), 0.0, 1.0);
    out_color = vec4(mix(c, sharpened, clamp(effect.params0.x, 0.0, 1.0)), 1.0);
}
