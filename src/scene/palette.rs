//! The ASCII effect's palettes and how a colour is drawn with one: the two palette colours that
//! bracket it along a line in OKLab (hue weighted over lightness), and where it lies between
//! them. No Vulkan: the shaders
//! (`glsl/common/ascii_palette.glsl`) do the same per cell; this is their reference and what the
//! renderer uses to pick the paper colour.

use glam::{Vec2, Vec3};
use serde::Deserialize;

/// The most colours a palette given as a list may hold (the GPU array's length).
pub const PALETTE_MAX: usize = 64;

/// How much more a difference of hue and chroma counts than one of lightness when pairs are
/// chosen (OKLab's a and b are scaled by it). A glyph's ink already carries the cell's
/// lightness, so the palette colours are there for its hue; and at 1, OKLab puts complementary
/// pairs (dark teal and dark red) nearer a grey than the greys around it, which is the
/// "mosaic of mixed hues" this is meant to end. 3 is the smallest that keeps every grey of
/// every `levels` palette on grey entries (a test checks it).
pub const CHROMA_WEIGHT: f32 = 3.0;

/// What a pair's squared length costs next to its squared miss of the colour: a small
/// preference for neighbours over a long pair across the palette that passes as near.
pub const PAIR_LENGTH_WEIGHT: f32 = 0.05;

/// The same for `color` mode's pairs ([`Palette::tone_split`]), where a pair's miss is only its
/// hue (the mix makes the lightness): enough to choose the nearer of greys that all mix to a
/// grey, and small beside a hue's miss (at 0.05 a light grey of `levels` 2 took red dots on
/// white over black ones).
pub const TONE_PAIR_LENGTH_WEIGHT: f32 = 0.01;

/// What the partner's own difference of hue and chroma from the colour costs in `color` mode:
/// its dots are seen as well as the mix, so a grey takes greys (a light grey of `levels` 2
/// would otherwise take red dots on white, whose mix is as grey as black dots on white).
pub const TONE_PAIR_HUE_WEIGHT: f32 = 0.05;

/// A palette known by name (sRGB hex values as the machines and the PICO-8 defined them).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NamedPalette {
    /// The 16 colours of IBM's CGA (RGBI, with the brown fix-up).
    Cga,
    /// The 64 colours of IBM's EGA (2 bits per channel).
    Ega,
    /// The 16 colours of the PICO-8 fantasy console.
    Pico8,
    /// The original Game Boy's four greens.
    Gameboy,
}

const CGA: [u32; 16] = [
    0x000000, 0x0000aa, 0x00aa00, 0x00aaaa, 0xaa0000, 0xaa00aa, 0xaa5500, 0xaaaaaa, 0x555555, 0x5555ff, 0x55ff55,
    0x55ffff, 0xff5555, 0xff55ff, 0xffff55, 0xffffff,
];
const PICO8: [u32; 16] = [
    0x000000, 0x1d2b53, 0x7e2553, 0x008751, 0xab5236, 0x5f574f, 0xc2c3c7, 0xfff1e8, 0xff004d, 0xffa300, 0xffec27,
    0x00e436, 0x29adff, 0x83769c, 0xff77a8, 0xffccaa,
];
const GAMEBOY: [u32; 4] = [0x0f380f, 0x306230, 0x8bac0f, 0x9bbc0f];

impl NamedPalette {
    /// Its colours, linear RGB.
    pub fn colors(self) -> Vec<Vec3> {
        let hex = |h: &u32| {
            let byte = |shift: u32| srgb_decode(((h >> shift) & 0xff) as f32 / 255.0);
            Vec3::new(byte(16), byte(8), byte(0))
        };
        match self {
            NamedPalette::Cga => CGA.iter().map(hex).collect(),
            NamedPalette::Ega => levels_colors(4),
            NamedPalette::Pico8 => PICO8.iter().map(hex).collect(),
            NamedPalette::Gameboy => GAMEBOY.iter().map(hex).collect(),
        }
    }
}

/// Up to [`PALETTE_MAX`] colours held by value, so the post chain stays `Copy`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaletteList {
    len: usize,
    colors: [Vec3; PALETTE_MAX],
}

impl PaletteList {
    /// `None` when `colors` holds more than [`PALETTE_MAX`].
    pub fn new(colors: &[Vec3]) -> Option<PaletteList> {
        let mut list = PaletteList { len: colors.len(), colors: [Vec3::ZERO; PALETTE_MAX] };
        list.colors.get_mut(..colors.len())?.copy_from_slice(colors);
        Some(list)
    }

    pub fn colors(&self) -> &[Vec3] {
        &self.colors[..self.len]
    }
}

/// The colours the ASCII effect draws with.
// A list is held by value (776 bytes) so the post chain stays `Copy`; a scene has a few effects.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Palette {
    /// `n` even steps per channel in sRGB-encoded values (`n`^3 colours), 2..=16.
    Levels(u32),
    Named(NamedPalette),
    /// Linear RGB colours, each channel 0..=1.
    List(PaletteList),
}

impl Palette {
    /// Every colour, linear RGB, in index order (for `Levels`: red fastest, then green, blue).
    pub fn colors(&self) -> Vec<Vec3> {
        match self {
            Palette::Levels(n) => levels_colors(*n),
            Palette::Named(p) => p.colors(),
            Palette::List(l) => l.colors().to_vec(),
        }
    }

    /// The index of the colour nearest `linear` in OKLab (the first of equals).
    pub fn nearest(&self, linear: Vec3) -> u32 {
        let target = oklab(linear);
        let mut best = (0, f32::INFINITY);
        for (i, c) in self.colors().into_iter().enumerate() {
            let d = oklab(c).distance_squared(target);
            if d < best.1 {
                best = (i, d);
            }
        }
        best.0 as u32
    }

    /// How the shader draws `linear` with this palette: [`bracket`] over the entries it
    /// searches (a list's every entry; for `levels`, [`levels_candidates`]), as palette indices.
    pub fn bracket(&self, linear: Vec3) -> Bracket {
        let colors = self.colors();
        let ids: Vec<usize> = match self {
            Palette::Levels(n) => levels_candidates(*n, linear),
            _ => (0..colors.len()).collect(),
        };
        let labs: Vec<Vec3> = ids.iter().map(|&i| ascii_lab(colors[i])).collect();
        let b = bracket(&labs, ascii_lab(linear));
        Bracket { low: ids[b.low], high: ids[b.high], high_share: b.high_share }
    }

    /// How `color` mode draws a cell of colour `linear`: two entries, the darker as paper, and
    /// the share of the cell the brighter must cover for their mix to have the colour's
    /// luminance ([`ink_coverage`]). One is the candidate nearest the colour in [`ascii_lab`]
    /// space (the first of equals); the other, of the candidates on the colour's other side in
    /// luminance, the one whose mix with it at the colour's lightness misses the colour least,
    /// plus [`TONE_PAIR_LENGTH_WEIGHT`] x the pair's squared length (the mix taken along the pair's
    /// segment in that space at the colour's L). Lightness comes from the mix, so the pair is
    /// chosen for hue: a warm grey pairs with a paler grey, not with an orange of its own
    /// luminance. One entry alone where it is within 1% of the colour's luminance or nothing
    /// lies beyond. `palette_tone_split` in `glsl/common/ascii_palette.glsl` is the same.
    pub fn tone_split(&self, linear: Vec3) -> ToneSplit {
        let colors = self.colors();
        let ids: Vec<usize> = match self {
            Palette::Levels(n) => levels_candidates(*n, linear),
            _ => (0..colors.len()).collect(),
        };
        let labs: Vec<Vec3> = ids.iter().map(|&i| ascii_lab(colors[i])).collect();
        let target = ascii_lab(linear);
        let mut nearest = 0;
        for (k, lab) in labs.iter().enumerate() {
            if lab.distance_squared(target) < labs[nearest].distance_squared(target) {
                nearest = k;
            }
        }
        let (keep, kept) = (ids[nearest], labs[nearest]);
        let (y, kept_y) = (luminance(linear), luminance(colors[keep]));
        let (mut paper, mut ink) = (keep, keep);
        if (y - kept_y).abs() > 0.01 * y + 1e-4 {
            let darker = y < kept_y;
            let mut best = f32::INFINITY;
            for (&id, &lab) in ids.iter().zip(&labs) {
                let other_y = luminance(colors[id]);
                if (darker && other_y >= y) || (!darker && other_y <= y) {
                    continue;
                }
                let span = lab - kept;
                let s = if span.x.abs() > 1e-6 { ((target.x - kept.x) / span.x).clamp(0.0, 1.0) } else { 0.0 };
                let hue = Vec2::new(lab.y - target.y, lab.z - target.z);
                let cost = (target - (kept + s * span)).length_squared()
                    + TONE_PAIR_LENGTH_WEIGHT * span.length_squared()
                    + TONE_PAIR_HUE_WEIGHT * hue.length_squared();
                if cost < best {
                    best = cost;
                    (paper, ink) = if darker { (id, keep) } else { (keep, id) };
                }
            }
        }
        ToneSplit { paper, ink, coverage: ink_coverage(colors[paper], colors[ink], linear) }
    }
}

/// A cell drawn in two palette colours: `ink` (the brighter) on `paper`, the ink covering
/// `coverage` of the cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ToneSplit {
    pub paper: usize,
    pub ink: usize,
    pub coverage: f32,
}

/// Rec. 709 luminance of linear RGB.
pub fn luminance(c: Vec3) -> f32 {
    c.dot(Vec3::new(0.2126, 0.7152, 0.0722))
}

/// The share of a cell that `ink` must cover on `paper` for the cell, seen from a distance,
/// to have `target`'s luminance: light adds linearly, so `paper + c (ink - paper)` in linear
/// light, solved for `c` (0..=1). Where the two have (nearly) one luminance, the tone is
/// theirs whatever `c` is, and `c` is where `target` projects onto their segment in linear RGB,
/// for its hue. `ink_coverage` in `glsl/post/ascii_cells.frag` is the same.
pub fn ink_coverage(paper: Vec3, ink: Vec3, target: Vec3) -> f32 {
    let rise = luminance(ink) - luminance(paper);
    let e = ink - paper;
    let c = if rise.abs() > 1e-3 {
        (luminance(target) - luminance(paper)) / rise
    } else if e.length_squared() > 0.0 {
        (target - paper).dot(e) / e.length_squared()
    } else {
        0.0
    };
    c.clamp(0.0, 1.0)
}

fn levels_colors(n: u32) -> Vec<Vec3> {
    let step = |k: u32| srgb_decode(k as f32 / (n - 1) as f32);
    let mut out = Vec::with_capacity((n * n * n) as usize);
    for b in 0..n {
        for g in 0..n {
            for r in 0..n {
                out.push(Vec3::new(step(r), step(g), step(b)));
            }
        }
    }
    out
}

/// The two palette entries a colour is drawn with, lower index first, and the share of the
/// glyph's ink that takes `high` (0..=1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bracket {
    pub low: usize,
    pub high: usize,
    pub high_share: f32,
}

/// How many of the entries nearest the colour a pair must start from: the search is these x
/// every entry, instead of every pair (a quarter of the work for 64 entries); the result is the
/// same for every grey of every `levels` palette (a test checks it).
pub const PAIR_NEAREST: usize = 8;

/// Brackets `target` with two of `labs` (both in [`ascii_lab`] space): of the pairs from one of
/// the [`PAIR_NEAREST`] entries nearest `target` to any other whose segment `target` projects
/// onto, the one it lies nearest, plus [`PAIR_LENGTH_WEIGHT`] x the pair's squared length; or
/// the nearest entry alone where that is nearer still (the colour is an entry, or lies beyond
/// every pair). The first of equal costs wins. The high entry's share is where the projection
/// falls between the two. `palette_bracket` in `glsl/common/ascii_palette.glsl` is the same.
pub fn bracket(labs: &[Vec3], target: Vec3) -> Bracket {
    let distance = |i: usize| labs[i].distance_squared(target);
    let mut order: Vec<usize> = (0..labs.len()).collect();
    order.sort_by(|&i, &j| distance(i).total_cmp(&distance(j)));
    let mut best = (distance(order[0]), Bracket { low: order[0], high: order[0], high_share: 0.0 });
    for &a in order.iter().take(PAIR_NEAREST) {
        let d = target - labs[a];
        for (j, b) in labs.iter().enumerate() {
            let e = *b - labs[a];
            let length2 = e.length_squared();
            if j == a || length2 <= 0.0 {
                continue;
            }
            let t = d.dot(e) / length2;
            if !(0.0..=1.0).contains(&t) {
                continue;
            }
            let cost = (d - t * e).length_squared() + PAIR_LENGTH_WEIGHT * length2;
            if cost < best.0 {
                let pair = if a < j {
                    Bracket { low: a, high: j, high_share: t }
                } else {
                    Bracket { low: j, high: a, high_share: 1.0 - t }
                };
                best = (cost, pair);
            }
        }
    }
    best.1
}

/// OKLab with hue and chroma scaled by [`CHROMA_WEIGHT`]: the space pairs are chosen in.
pub fn ascii_lab(linear: Vec3) -> Vec3 {
    let lab = oklab(linear);
    Vec3::new(lab.x, CHROMA_WEIGHT * lab.y, CHROMA_WEIGHT * lab.z)
}

/// Linear sRGB to OKLab (Björn Ottosson, 2020).
pub fn oklab(c: Vec3) -> Vec3 {
    let l = 0.412_221_47 * c.x + 0.536_332_55 * c.y + 0.051_445_99 * c.z;
    let m = 0.211_903_5 * c.x + 0.680_699_5 * c.y + 0.107_396_96 * c.z;
    let s = 0.088_302_46 * c.x + 0.281_718_85 * c.y + 0.629_978_7 * c.z;
    let (l, m, s) = (l.max(0.0).cbrt(), m.max(0.0).cbrt(), s.max(0.0).cbrt());
    Vec3::new(
        0.210_454_26 * l + 0.793_617_8 * m - 0.004_072_047 * s,
        1.977_998_5 * l - 2.428_592_2 * m + 0.450_593_7 * s,
        0.025_904_037 * l + 0.782_771_77 * m - 0.808_675_77 * s,
    )
}

/// The sRGB transfer function, encoding (0..=1 in and out).
pub fn srgb_encode(v: f32) -> f32 {
    let v = v.clamp(0.0, 1.0);
    if v <= 0.003_130_8 {
        v * 12.92
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    }
}

/// The sRGB transfer function, decoding.
pub fn srgb_decode(v: f32) -> f32 {
    if v <= 0.040_45 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

/// The candidates the shader searches for a `levels` palette: the 4 levels per channel around
/// the colour's own (all of them for 4 levels or fewer), as palette indices.
pub fn levels_candidates(n: u32, linear: Vec3) -> Vec<usize> {
    let width = n.min(4);
    let origin = |v: f32| {
        let k = (srgb_encode(v) * (n - 1) as f32).floor() as i32 - 1;
        k.clamp(0, (n - width) as i32) as u32
    };
    let o = [origin(linear.x), origin(linear.y), origin(linear.z)];
    let mut out = Vec::new();
    for b in 0..width {
        for g in 0..width {
            for r in 0..width {
                out.push(((o[0] + r) + (o[1] + g) * n + (o[2] + b) * n * n) as usize);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small deterministic generator (no dependency for a test).
    fn lcg(state: &mut u64) -> f32 {
        *state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (*state >> 40) as f32 / (1u64 << 24) as f32
    }

    #[test]
    fn oklab_of_white_and_black_and_greys_has_no_chroma() {
        let white = oklab(Vec3::ONE);
        assert!((white.x - 1.0).abs() < 1e-3 && white.y.abs() < 1e-3 && white.z.abs() < 1e-3, "{white}");
        assert_eq!(oklab(Vec3::ZERO), Vec3::ZERO);
        let grey = oklab(Vec3::splat(0.2));
        assert!(grey.y.abs() < 1e-3 && grey.z.abs() < 1e-3, "{grey}");
    }

    #[test]
    fn a_grey_is_bracketed_by_the_two_greys_around_it_in_every_levels_palette() {
        for n in 2..=16 {
            let p = Palette::Levels(n);
            let colors = p.colors();
            let is_grey = |i: usize| colors[i].x == colors[i].y && colors[i].y == colors[i].z;
            for k in 0..=200 {
                let s = k as f32 / 200.0;
                let b = p.bracket(Vec3::splat(srgb_decode(s)));
                assert!(is_grey(b.low) && is_grey(b.high), "levels {n}, grey {s}: {b:?}");
                let (lo, hi) = (srgb_encode(colors[b.low].x), srgb_encode(colors[b.high].x));
                let step = 1.0 / (n - 1) as f32;
                if b.low == b.high {
                    assert!((lo - s).abs() <= step / 2.0 + 1e-3, "levels {n}: {s} drawn as {lo} alone");
                } else {
                    assert!(lo <= s + 1e-3 && s <= hi + 1e-3, "levels {n}: {s} not in [{lo}, {hi}]");
                }
                assert!(hi - lo <= step + 1e-4, "levels {n}: neighbouring greys, not {lo}..{hi}");
            }
        }
    }

    #[test]
    fn the_shaders_search_of_a_levels_palette_finds_what_a_full_search_finds() {
        let mut state = 7;
        for n in 2..=7 {
            let p = Palette::Levels(n);
            let all: Vec<Vec3> = p.colors().into_iter().map(ascii_lab).collect();
            for _ in 0..300 {
                let c = Vec3::new(lcg(&mut state), lcg(&mut state), lcg(&mut state));
                let full = bracket(&all, ascii_lab(c));
                let block = p.bracket(c);
                assert_eq!((block.low, block.high), (full.low, full.high), "levels {n}, colour {c}");
            }
        }
    }

    #[test]
    fn the_bracket_mixes_back_to_the_colour_on_its_line() {
        let p = Palette::Named(NamedPalette::Pico8);
        let labs: Vec<Vec3> = p.colors().into_iter().map(ascii_lab).collect();
        // Halfway between two neighbouring entries: exactly those two, half and half.
        let target = (labs[7] + labs[6]) * 0.5;
        let b = bracket(&labs, target);
        assert_eq!((b.low, b.high), (6, 7));
        assert!((b.high_share - 0.5).abs() < 1e-4, "{b:?}");
        // An entry itself: that entry alone.
        let b = bracket(&labs, labs[12]);
        assert_eq!((b.low, b.high, b.high_share), (12, 12, 0.0));
    }

    #[test]
    fn a_tone_split_mixes_back_to_the_colours_luminance_in_linear_light() {
        let p = Palette::Levels(6);
        let colors = p.colors();
        // Halfway in linear light between two greys: half the cell inked, not the sRGB middle.
        let at = |v: f32| colors[p.nearest(Vec3::splat(v)) as usize];
        let (dark, light) = (at(0.133), at(0.319));
        let split = p.tone_split((dark + light) * 0.5);
        assert_eq!((colors[split.paper], colors[split.ink]), (dark, light), "{split:?}");
        assert!((split.coverage - 0.5).abs() < 1e-3, "{split:?}");
        let mut state = 3;
        for _ in 0..500 {
            let c = Vec3::new(lcg(&mut state), lcg(&mut state), lcg(&mut state));
            let s = p.tone_split(c);
            let (paper, ink) = (colors[s.paper], colors[s.ink]);
            assert!(luminance(paper) <= luminance(ink), "{c}: paper {paper} is brighter than ink {ink}");
            assert!((0.0..=1.0).contains(&s.coverage), "{c}: {s:?}");
            // Every colour is drawn at its own luminance (to the tolerance a pair is kept by).
            let (mix, y) = (luminance(paper + s.coverage * (ink - paper)), luminance(c));
            assert!((mix - y).abs() <= 0.01 * y + 1e-4, "{c}: {s:?} mixes to {mix}, not {y}");
        }
    }

    #[test]
    fn a_grey_is_drawn_in_greys_and_a_warm_grey_in_greys_not_in_an_orange() {
        for n in 2..=16 {
            let p = Palette::Levels(n);
            let colors = p.colors();
            let is_grey = |i: usize| colors[i].x == colors[i].y && colors[i].y == colors[i].z;
            for k in 0..=200 {
                let s = p.tone_split(Vec3::splat(srgb_decode(k as f32 / 200.0)));
                assert!(is_grey(s.paper) && is_grey(s.ink), "levels {n}, grey {k}/200: {s:?}");
            }
        }
        // The demo's floor, a warm grey: its two colours mix back to it, hue and all.
        let p = Palette::Levels(6);
        let colors = p.colors();
        let floor = Vec3::new(164.0, 154.0, 142.0).map(|v| srgb_decode(v / 255.0));
        let s = p.tone_split(floor);
        let mix = colors[s.paper] + s.coverage * (colors[s.ink] - colors[s.paper]);
        assert!(mix.distance(floor) < 0.05 * floor.length(), "the floor {floor} mixes to {mix}: {s:?}");
    }

    #[test]
    fn named_palettes_hold_their_machines_colours() {
        assert_eq!(NamedPalette::Cga.colors().len(), 16);
        assert_eq!(NamedPalette::Ega.colors().len(), 64);
        assert_eq!(NamedPalette::Pico8.colors().len(), 16);
        let gb = NamedPalette::Gameboy.colors();
        assert_eq!(gb.len(), 4);
        assert!((srgb_encode(gb[0].y) * 255.0 - 56.0).abs() < 0.01, "0x0f380f green is 56");
        assert!(PaletteList::new(&[Vec3::ZERO; PALETTE_MAX + 1]).is_none());
    }
}
