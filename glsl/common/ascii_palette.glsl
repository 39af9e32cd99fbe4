// The ASCII effect's palette (src/scene/palette.rs is the CPU reference of every function here):
// a `levels` cube computed from the index, or a list in a small uniform array (buffers index
// freely on lavapipe; sampler arrays would not).
#ifndef PIAZZA_ASCII_PALETTE_GLSL
#define PIAZZA_ASCII_PALETTE_GLSL

#include "common/ascii.glsl"

#define ASCII_PALETTE_MAX 64
// CHROMA_WEIGHT, PAIR_LENGTH_WEIGHT and PAIR_NEAREST in src/scene/palette.rs.
#define ASCII_CHROMA_WEIGHT 3.0
#define ASCII_PAIR_LENGTH_WEIGHT 0.05
#define ASCII_PAIR_NEAREST 8u
// TONE_PAIR_LENGTH_WEIGHT and TONE_PAIR_HUE_WEIGHT in src/scene/palette.rs.
#define ASCII_TONE_PAIR_LENGTH_WEIGHT 0.01
#define ASCII_TONE_PAIR_HUE_WEIGHT 0.05

struct AsciiPaletteEntry {
    vec4 color; // linear rgb
    vec4 lab;   // OKLab, a and b scaled by ASCII_CHROMA_WEIGHT
};
layout(set = 1, binding = ASCII_BINDING_PALETTE) uniform AsciiPalette {
    AsciiPaletteEntry entries[ASCII_PALETTE_MAX];
} palette;

uint palette_levels() {
    return uint(ascii.palette_info.x + 0.5);
}

// Linear sRGB to OKLab (Björn Ottosson, 2020), a and b scaled by ASCII_CHROMA_WEIGHT.
vec3 ascii_lab(vec3 c) {
    vec3 lms = vec3(dot(c, vec3(0.4122214708, 0.5363325363, 0.0514459929)),
                    dot(c, vec3(0.2119034982, 0.6806995451, 0.1073969566)),
                    dot(c, vec3(0.0883024619, 0.2817188376, 0.6299787005)));
    lms = pow(max(lms, vec3(0.0)), vec3(1.0 / 3.0));
    return vec3(dot(lms, vec3(0.2104542553, 0.7936177850, -0.0040720468)),
                ASCII_CHROMA_WEIGHT * dot(lms, vec3(1.9779984951, -2.4285922050, 0.4505937099)),
                ASCII_CHROMA_WEIGHT * dot(lms, vec3(0.0259040371, 0.7827717662, -0.8086757660)));
}

// Entry `index` (levels: red fastest, then green, blue), linear rgb.
vec3 palette_color(uint index) {
    uint n = palette_levels();
    if (n == 0u) {
        return palette.entries[min(index, ASCII_PALETTE_MAX - 1)].color.rgb;
    }
    uvec3 level = uvec3(index % n, (index / n) % n, index / (n * n));
    return srgb_decode(vec3(level) / float(n - 1u));
}

// The entries a colour is bracketed from: a list's every entry; for levels, the 4 levels per
// channel around the colour's own (all of them for 4 levels or fewer; a CPU test checks that
// this finds what a search of the whole cube finds). At most 64, in rising palette index.
struct Candidates {
    uint count;
    uint width;   // levels per channel in the block
    uvec3 origin; // the block's lowest levels
};

Candidates palette_candidates(vec3 linear) {
    uint n = palette_levels();
    if (n == 0u) {
        return Candidates(uint(ascii.palette_info.y + 0.5), 0u, uvec3(0u));
    }
    uint width = min(n, 4u);
    ivec3 k = ivec3(floor(srgb_encode(linear) * float(n - 1u))) - 1;
    uvec3 origin = uvec3(clamp(k, ivec3(0), ivec3(n - width)));
    return Candidates(width * width * width, width, origin);
}

// Candidate i: its OKLab colour (xyz, chroma weighted) and palette index (w).
vec4 candidate(Candidates c, uint i) {
    uint n = palette_levels();
    if (n == 0u) {
        return vec4(palette.entries[i].lab.xyz, float(i));
    }
    uvec3 level = c.origin + uvec3(i % c.width, (i / c.width) % c.width, i / (c.width * c.width));
    uint index = level.x + level.y * n + level.z * n * n;
    return vec4(ascii_lab(srgb_decode(vec3(level) / float(n - 1u))), float(index));
}

// The two entries that bracket `linear` (low index first) and the share of the ink the high
// one takes: of the pairs from one of the ASCII_PAIR_NEAREST entries nearest the colour to any
// other whose segment the colour projects onto, the one it lies nearest, plus a small cost on
// the pair's length; or the nearest entry alone where that is nearer still. `bracket` in
// src/scene/palette.rs.
uvec2 palette_bracket(vec3 linear, out float high_share) {
    vec3 target = ascii_lab(linear);
    Candidates c = palette_candidates(linear);
    vec4 entries[ASCII_PALETTE_MAX];
    // The nearest entries in order, equals in index order (a stable sort, as on the CPU).
    uint nearest[ASCII_PAIR_NEAREST];
    float nearest_distance[ASCII_PAIR_NEAREST];
    for (uint k = 0u; k < ASCII_PAIR_NEAREST; ++k) {
        nearest[k] = 0u;
        nearest_distance[k] = 1e30;
    }
    for (uint i = 0u; i < c.count; ++i) {
        entries[i] = candidate(c, i);
        vec3 d = target - entries[i].xyz;
        float distance = dot(d, d);
        for (uint k = 0u; k < ASCII_PAIR_NEAREST; ++k) {
            if (distance < nearest_distance[k]) {
                for (uint m = ASCII_PAIR_NEAREST - 1u; m > k; --m) {
                    nearest[m] = nearest[m - 1u];
                    nearest_distance[m] = nearest_distance[m - 1u];
                }
                nearest[k] = i;
                nearest_distance[k] = distance;
                break;
            }
        }
    }
    float best = nearest_distance[0];
    uvec2 pair = uvec2(nearest[0]);
    high_share = 0.0;
    for (uint k = 0u; k < min(c.count, ASCII_PAIR_NEAREST); ++k) {
        uint a = nearest[k];
        vec3 d = target - entries[a].xyz;
        for (uint j = 0u; j < c.count; ++j) {
            vec3 e = entries[j].xyz - entries[a].xyz;
            float length2 = dot(e, e);
            if (j == a || length2 <= 0.0) {
                continue;
            }
            float t = dot(d, e) / length2;
            if (t < 0.0 || t > 1.0) {
                continue;
            }
            vec3 miss = d - t * e;
            float cost = dot(miss, miss) + ASCII_PAIR_LENGTH_WEIGHT * length2;
            if (cost < best) {
                best = cost;
                pair = a < j ? uvec2(a, j) : uvec2(j, a);
                high_share = a < j ? t : 1.0 - t;
            }
        }
    }
    return uvec2(entries[pair.x].w + 0.5, entries[pair.y].w + 0.5);
}

float luminance(vec3 c) {
    return dot(c, vec3(0.2126, 0.7152, 0.0722));
}

// The share of the cell `ink` must cover on `paper` to give `target`'s luminance in linear
// light (or, for two colours of one luminance, where it projects between them). `ink_coverage`
// in src/scene/palette.rs.
float ink_coverage(vec3 paper, vec3 ink, vec3 target) {
    float rise = luminance(ink) - luminance(paper);
    vec3 e = ink - paper;
    float c = 0.0;
    if (abs(rise) > 1e-3) {
        c = (luminance(target) - luminance(paper)) / rise;
    } else if (dot(e, e) > 0.0) {
        c = dot(target - paper, e) / dot(e, e);
    }
    return clamp(c, 0.0, 1.0);
}

// `color` mode's two entries for a cell of colour `linear`: paper (x, the darker) and ink (y),
// and the share of the cell the ink covers to give the colour's luminance. One entry is the
// candidate nearest the colour; the other, of the candidates on the colour's other side in
// luminance, the one whose mix with it at the colour's lightness misses the colour least (the
// mix taken along the pair's segment in OKLab at the colour's L, so no cube roots beyond the
// candidates'), plus small costs on the pair's length and on the partner's own hue difference.
// Lightness comes from the mix, so the pair is chosen for hue. `Palette::tone_split` in
// src/scene/palette.rs.
uvec2 palette_tone_split(vec3 linear, out float coverage) {
    vec3 target = ascii_lab(linear);
    float y = luminance(linear);
    Candidates c = palette_candidates(linear);
    vec4 entries[ASCII_PALETTE_MAX];
    uint nearest = 0u;
    float nearest_distance = 1e30;
    for (uint i = 0u; i < c.count; ++i) {
        entries[i] = candidate(c, i);
        vec3 d = target - entries[i].xyz;
        if (dot(d, d) < nearest_distance) {
            nearest_distance = dot(d, d);
            nearest = i;
        }
    }
    uint keep = uint(entries[nearest].w + 0.5);
    float kept_y = luminance(palette_color(keep));
    uvec2 pair = uvec2(keep);
    float tolerance = 0.01 * y + 1e-4;
    if (abs(y - kept_y) > tolerance) {
        bool darker = y < kept_y;
        vec3 kept = entries[nearest].xyz;
        float best = 1e30;
        for (uint i = 0u; i < c.count; ++i) {
            uint index = uint(entries[i].w + 0.5);
            float other_y = luminance(palette_color(index));
            if (darker ? other_y >= y : other_y <= y) {
                continue;
            }
            vec3 span = entries[i].xyz - kept;
            float s = abs(span.x) > 1e-6 ? clamp((target.x - kept.x) / span.x, 0.0, 1.0) : 0.0;
            vec3 miss = target - (kept + s * span);
            vec2 hue = entries[i].yz - target.yz;
            float cost = dot(miss, miss) + ASCII_TONE_PAIR_LENGTH_WEIGHT * dot(span, span) +
                         ASCII_TONE_PAIR_HUE_WEIGHT * dot(hue, hue);
            if (cost < best) {
                best = cost;
                pair = darker ? uvec2(index, keep) : uvec2(keep, index);
            }
        }
    }
    coverage = ink_coverage(palette_color(pair.x), palette_color(pair.y), linear);
    return pair;
}

#endif
