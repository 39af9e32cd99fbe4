#version 460
// Calibration: a full-screen pass that writes depth only (no colour attachment, no output).
void main() {}
