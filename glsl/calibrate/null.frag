#version 460
// Calibration (`piazza profile --calibrate`): the cheapest full-screen pass, a constant into
// every colour attachment, so its time is the driver's per-pixel cost of rasterising and
// storing the attachment formats alone. Unused outputs (fewer attachments) are discarded.
layout(location = 0) out vec4 out_0;
layout(location = 1) out vec4 out_1;
layout(location = 2) out vec4 out_2;

void main() {
    out_0 = vec4(0.25, 0.5, 0.75, 1.0);
    out_1 = vec4(0.5);
    out_2 = vec4(0.125);
}
