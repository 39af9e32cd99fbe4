//! The text of an OBJ or MTL file from its bytes: UTF-8 (a byte-order mark dropped), UTF-16 with
//! a byte-order mark (some Windows tools write it) decoded, and anything else read as UTF-8 with
//! replacement characters and a warning naming the first bad line (Latin-1 comments and object
//! names are common and harmless).

use std::borrow::Cow;

/// Decodes `bytes` of the file `name`; what had to be repaired is pushed onto `warnings`.
pub fn decode_text<'a>(name: &str, bytes: &'a [u8], warnings: &mut Vec<String>) -> Cow<'a, str> {
    if let Some(rest) = bytes.strip_prefix(b"\xEF\xBB\xBF") {
        return decode_utf8(name, rest, warnings);
    }
    let utf16 = match bytes {
        [0xFF, 0xFE, rest @ ..] => Some((rest, u16::from_le_bytes as fn([u8; 2]) -> u16, "UTF-16LE")),
        [0xFE, 0xFF, rest @ ..] => Some((rest, u16::from_be_bytes as fn([u8; 2]) -> u16, "UTF-16BE")),
        _ => None,
    };
    let Some((rest, unit, encoding)) = utf16 else { return decode_utf8(name, bytes, warnings) };
    let units = rest.chunks(2).map(|c| if let [a, b] = *c { unit([a, b]) } else { 0xFFFD });
    let mut text = String::with_capacity(rest.len() / 2);
    let mut bad_line = None;
    for c in char::decode_utf16(units) {
        let c = c.unwrap_or_else(|_| {
            bad_line.get_or_insert(1 + text.matches('\n').count());
            char::REPLACEMENT_CHARACTER
        });
        text.push(c);
    }
    if rest.len() % 2 == 1 || bad_line.is_some() {
        let line = bad_line.unwrap_or(1 + text.matches('\n').count());
        warnings.push(format!("{name}:{line}: not valid {encoding} text; read with replacement characters"));
    }
    Cow::Owned(text)
}

fn decode_utf8<'a>(name: &str, bytes: &'a [u8], warnings: &mut Vec<String>) -> Cow<'a, str> {
    match std::str::from_utf8(bytes) {
        Ok(text) => Cow::Borrowed(text),
        Err(e) => {
            let line = 1 + bytes[..e.valid_up_to()].iter().filter(|&&b| b == b'\n').count();
            warnings.push(format!("{name}:{line}: not UTF-8 text; read with replacement characters"));
            String::from_utf8_lossy(bytes)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn utf16(text: &str, le: bool) -> Vec<u8> {
        let mut out = if le { vec![0xFF, 0xFE] } else { vec![0xFE, 0xFF] };
        for u in text.encode_utf16() {
            out.extend(if le { u.to_le_bytes() } else { u.to_be_bytes() });
        }
        out
    }

    #[test]
    fn utf16_with_a_byte_order_mark_is_decoded_both_ways_round() {
        let mut w = Vec::new();
        assert_eq!(decode_text("a.obj", &utf16("v 1 2 3\n# é\n", true), &mut w), "v 1 2 3\n# é\n");
        assert_eq!(decode_text("a.obj", &utf16("f 1 2 3", false), &mut w), "f 1 2 3");
        assert!(w.is_empty(), "{w:?}");
    }

    #[test]
    fn a_utf8_byte_order_mark_is_dropped_and_bad_bytes_name_their_line() {
        let mut w = Vec::new();
        assert_eq!(decode_text("a.obj", b"\xEF\xBB\xBFv 1 2 3", &mut w), "v 1 2 3");
        assert!(w.is_empty());
        assert_eq!(decode_text("a.obj", b"v 1 2 3\n# caf\xe9\n", &mut w), "v 1 2 3\n# caf\u{FFFD}\n");
        assert_eq!(w, ["a.obj:2: not UTF-8 text; read with replacement characters"]);
        w.clear();
        let mut odd = utf16("v 1\n", true);
        odd.push(b'x');
        decode_text("b.obj", &odd, &mut w);
        assert_eq!(w, ["b.obj:2: not valid UTF-16LE text; read with replacement characters"]);
    }
}
