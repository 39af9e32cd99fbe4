#version 460
// The HUD: a pre-rasterised text image (piazza's bitmap font, drawn on the CPU) blended over
// the output inside its own viewport, texel for texel.
layout(set = 0, binding = 0) uniform sampler2D hud;
layout(push_constant) uniform Push { ivec2 origin; } panel; // the panel's top-left, in pixels

layout(location = 0) in vec2 in_uv;
layout(location = 0) out vec4 out_color;

void main() {
    out_color = texelFetch(hud, ivec2(gl_FragCoord.xy) - panel.origin, 0);
}
