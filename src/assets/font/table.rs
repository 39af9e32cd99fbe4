//! The glyph table: `glyphs.txt` parsed at compile time into 8x8 bitmaps, and the indices of
//! the glyphs beyond ASCII.

/// First printable ASCII character; it has glyph index 0.
pub const ASCII_FIRST: char = ' ';
/// Last printable ASCII character.
pub const ASCII_LAST: char = '~';
/// Number of printable ASCII glyphs (0x20..=0x7E); they occupy indices `0..ASCII_COUNT`.
pub const ASCII_COUNT: usize = 95;
/// A fully inked cell (64/64), the top of the fill ramp; `█` maps to it.
pub const BLOCK: usize = ASCII_COUNT;
/// Ordered-dither density glyphs with 29, 38, 46 and 55 of 64 pixels inked, lightest first.
/// Letters top out near 21/64 (`@`), so these carry the fill ramp evenly up to [`BLOCK`].
pub const SHADES: [usize; 4] = [BLOCK + 1, BLOCK + 2, BLOCK + 3, BLOCK + 4];
/// Number of glyphs in the font: ASCII, then [`BLOCK`], then [`SHADES`].
pub const GLYPH_COUNT: usize = ASCII_COUNT + 1 + SHADES.len();
/// Names the data file gives the extra glyphs, in index order from [`BLOCK`].
pub const EXTRA_NAMES: [&str; 5] = ["block", "shade1", "shade2", "shade3", "shade4"];

/// The hand-drawn glyph art (format described at the top of the file).
pub(crate) const SOURCE: &str = include_str!("glyphs.txt");

/// Every glyph at 8x8: 8 rows top to bottom, bit 7 (`0x80`) is column 0 (the left edge).
pub const GLYPHS_8: [[u8; 8]; GLYPH_COUNT] = parse(SOURCE);

/// Glyph index of a character: printable ASCII and `█`; `None` for anything else (text
/// rendering draws those as `?`).
pub const fn glyph_index(ch: char) -> Option<usize> {
    match ch {
        ASCII_FIRST..=ASCII_LAST => Some(ch as usize - ASCII_FIRST as usize),
        '█' => Some(BLOCK),
        _ => None,
    }
}

/// Whether pixel (`x`, `y`) of an 8x8 bitmap is inked; `x` and `y` must be below 8.
pub const fn ink8(rows: &[u8; 8], x: usize, y: usize) -> bool {
    rows[y] & (0x80 >> x) != 0
}

/// Inked pixels of an 8x8 glyph: its measured coverage out of 64.
pub const fn ink_count8(index: usize) -> u32 {
    let rows = &GLYPHS_8[index];
    let mut total = 0;
    let mut y = 0;
    while y < 8 {
        total += rows[y].count_ones();
        y += 1;
    }
    total
}

/// Parses the band format of `glyphs.txt`. Runs in a `const`, so every `panic!` here is a
/// compile error pointing at the data rather than a bad glyph found at run time.
const fn parse(src: &str) -> [[u8; 8]; GLYPH_COUNT] {
    let b = src.as_bytes();
    let mut glyphs = [[0u8; 8]; GLYPH_COUNT];
    let mut base = 0; // index of the current band's first glyph
    let mut width = 0; // glyphs in the current band
    let mut row = 0; // next row of the current band; 0 between bands
    let mut i = 0;
    while i < b.len() {
        let start = i;
        while i < b.len() && b[i] != b'\n' {
            i += 1;
        }
        let mut end = i;
        i += 1;
        if end > start && b[end - 1] == b'\r' {
            end -= 1;
        }
        let len = end - start;
        let is_comment = len >= 2 && b[start] == b'/' && b[start + 1] == b'/';
        if len == 0 || b[start] == b'>' || is_comment {
            if row != 0 {
                panic!("glyphs.txt: a band has fewer than 8 rows");
            }
            continue;
        }
        if (len + 1) % 9 != 0 {
            panic!("glyphs.txt: a row is not 8-character tokens separated by single spaces");
        }
        let count = (len + 1) / 9;
        if row == 0 {
            width = count;
            if base + count > GLYPH_COUNT {
                panic!("glyphs.txt: more glyphs than GLYPH_COUNT");
            }
        } else if count != width {
            panic!("glyphs.txt: rows of one band hold different numbers of glyphs");
        }
        let mut g = 0;
        while g < count {
            let token = start + g * 9;
            let mut bits = 0u8;
            let mut x = 0;
            while x < 8 {
                match b[token + x] {
                    b'#' => bits |= 0x80 >> x,
                    b'.' => {}
                    _ => panic!("glyphs.txt: a glyph row holds a character other than '#' or '.'"),
                }
                x += 1;
            }
            if g + 1 < count && b[token + 8] != b' ' {
                panic!("glyphs.txt: glyph tokens must be separated by one space");
            }
            glyphs[base + g][row] = bits;
            g += 1;
        }
        row += 1;
        if row == 8 {
            row = 0;
            base += width;
        }
    }
    if row != 0 {
        panic!("glyphs.txt: the last band has fewer than 8 rows");
    }
    if base != GLYPH_COUNT {
        panic!("glyphs.txt: fewer glyphs than GLYPH_COUNT");
    }
    glyphs
}
