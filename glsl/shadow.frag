#version 460
// Depth-only pass: the rasteriser writes depth; there is no colour.
void main() {
}
