// piazza's bitmap font atlas, as laid out by src/assets/font/atlas.rs (R8: 255 ink, 0 empty).
// The numbers mirror the Rust constants; `glsl_font_constants_match_rust` checks them and
// compiles this file.
#ifndef PIAZZA_FONT_GLSL
#define PIAZZA_FONT_GLSL

// Glyph i sits at atlas column i % 16, row i / 16 (row 0 at the top).
const uint FONT_ATLAS_COLUMNS = 16u;
const uint FONT_ATLAS_ROWS = 8u;

// Glyph indices: printable ASCII c is c - 32; the extras follow.
const uint FONT_GLYPH_BLOCK = 95u;
const uint FONT_EDGE_VERTICAL = 92u;   // |
const uint FONT_EDGE_HORIZONTAL = 13u; // -
const uint FONT_EDGE_RISING = 15u;     // /  (45 degrees, y up)
const uint FONT_EDGE_FALLING = 60u;    // \  (135 degrees, y up)
// Their ink as a fraction of the 8x8 cell, in that order (|, -, /, \).
const float FONT_EDGE_INK[4] = float[](8.0 / 64.0, 5.0 / 64.0, 7.0 / 64.0, 7.0 / 64.0);

// Fill ramp by measured ink, and that ink as a fraction of the cell.
const uint FONT_FILL_RAMP_LEN = 11u;
const uint FONT_FILL_RAMP[FONT_FILL_RAMP_LEN] =
    uint[](0u, 14u, 26u, 79u, 47u, 32u, 96u, 97u, 98u, 99u, 95u);
const float FONT_FILL_RAMP_INK[FONT_FILL_RAMP_LEN] = float[](
    0.0 / 64.0, 4.0 / 64.0, 8.0 / 64.0, 12.0 / 64.0, 16.0 / 64.0, 21.0 / 64.0,
    29.0 / 64.0, 38.0 / 64.0, 46.0 / 64.0, 55.0 / 64.0, 64.0 / 64.0);

// Top-left texel of a glyph in an atlas of `cell`-pixel cells (for texelFetch).
uvec2 glyph_origin(uint index, uint cell) {
    return uvec2(index % FONT_ATLAS_COLUMNS, index / FONT_ATLAS_COLUMNS) * cell;
}

// Normalised rectangle (u0, v0, u1, v1) of a glyph; sample it with a nearest filter.
vec4 glyph_uv(uint index) {
    vec2 size = vec2(1.0 / float(FONT_ATLAS_COLUMNS), 1.0 / float(FONT_ATLAS_ROWS));
    vec2 origin = vec2(index % FONT_ATLAS_COLUMNS, index / FONT_ATLAS_COLUMNS) * size;
    return vec4(origin, origin + size);
}

#endif
