#version 460
// Calibration: `taps` texel fetches per pixel from one target, summed into another. One tap is
// the copy floor (read one texel, write one); more taps sit at offsets inside a 5x5 window, as
// the blur, SSAO and PCF loops read their neighbourhoods.
layout(set = 0, binding = 0) uniform sampler2D source;
layout(push_constant) uniform Push { uint taps; } push;
layout(location = 0) out vec4 out_color;

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    ivec2 last = textureSize(source, 0) - 1;
    vec4 sum = vec4(0.0);
    for (uint i = 0u; i < push.taps; i++) {
        ivec2 offset = ivec2(int(i % 5u) - 2, int(i / 5u) - 2) * int(min(push.taps - 1u, 1u));
        sum += texelFetch(source, clamp(p + offset, ivec2(0), last), 0);
    }
    out_color = sum / float(max(push.taps, 1u));
}
