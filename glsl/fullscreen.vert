#version 460
// One triangle that overfills the viewport (no two-triangle quad, no diagonal seam); `out_uv`
// has its origin at the top-left, like every texture and target in piazza.
layout(location = 0) out vec2 out_uv;

void main() {
    vec2 p = vec2((gl_VertexIndex << 1) & 2, gl_VertexIndex & 2);
    // The viewport has negative height (NDC +Y up), so NDC y = +1 is the top row: flip v.
    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
    out_uv = vec2(p.x, 1.0 - p.y);
}
