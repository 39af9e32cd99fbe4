//! Finds where a field path points in (comment-stripped, already parsed) JSON text, so errors
//! found after parsing (a duplicate name, an unknown material) can still say line:column.
//!
//! It scans without recursion, so documents thousands of levels deep are fine.

use super::error::Seg;

/// Where a path landed: the value's first byte, and the key's opening quote when the last
/// segment was a key.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Found {
    pub key: Option<usize>,
    pub value: usize,
}

/// Locates `path` in `text`, or `None` if it is not there (or the text is not valid JSON).
pub fn locate(text: &str, path: &[Seg]) -> Option<Found> {
    let b = text.as_bytes();
    let mut pos = skip_ws(b, 0);
    let mut key = None;
    for seg in path {
        match seg {
            Seg::Key(k) => {
                let (key_at, value_at) = find_key(b, pos, k)?;
                key = Some(key_at);
                pos = value_at;
            }
            Seg::Index(i) => {
                pos = find_index(b, pos, *i)?;
                key = None;
            }
        }
    }
    Some(Found { key, value: pos })
}

/// In the object at `pos`, the offsets of key `want` and of its value.
pub fn find_key(b: &[u8], pos: usize, want: &str) -> Option<(usize, usize)> {
    if b.get(pos) != Some(&b'{') {
        return None;
    }
    let mut i = skip_ws(b, pos + 1);
    while b.get(i) == Some(&b'"') {
        let key_start = i;
        let key_end = skip_string(b, i)?;
        let name: String = serde_json::from_slice(&b[key_start..key_end]).ok()?;
        i = skip_ws(b, key_end);
        if b.get(i) != Some(&b':') {
            return None;
        }
        i = skip_ws(b, i + 1);
        if name == want {
            return Some((key_start, i));
        }
        i = skip_ws(b, skip_value(b, i)?);
        if b.get(i) == Some(&b',') {
            i = skip_ws(b, i + 1);
        }
    }
    None
}

fn find_index(b: &[u8], pos: usize, want: usize) -> Option<usize> {
    if b.get(pos) != Some(&b'[') {
        return None;
    }
    let mut i = skip_ws(b, pos + 1);
    for _ in 0..want {
        if b.get(i) == Some(&b']') {
            return None;
        }
        i = skip_ws(b, skip_value(b, i)?);
        if b.get(i) != Some(&b',') {
            return None;
        }
        i = skip_ws(b, i + 1);
    }
    (b.get(i) != Some(&b']') && i < b.len()).then_some(i)
}

fn skip_ws(b: &[u8], mut i: usize) -> usize {
    while i < b.len() && b[i].is_ascii_whitespace() {
        i += 1;
    }
    i
}

/// Index just past the string starting at `i`.
fn skip_string(b: &[u8], mut i: usize) -> Option<usize> {
    i += 1;
    while i < b.len() {
        match b[i] {
            b'\\' => i += 2,
            b'"' => return Some(i + 1),
            _ => i += 1,
        }
    }
    None
}

/// Index just past the value starting at `i`, counting brackets instead of recursing.
fn skip_value(b: &[u8], mut i: usize) -> Option<usize> {
    match b.get(i)? {
        b'"' => skip_string(b, i),
        b'{' | b'[' => {
            let mut depth = 0usize;
            while i < b.len() {
                match b[i] {
                    b'"' => {
                        i = skip_string(b, i)?;
                        continue;
                    }
                    b'{' | b'[' => depth += 1,
                    b'}' | b']' => {
                        depth -= 1;
                        if depth == 0 {
                            return Some(i + 1);
                        }
                    }
                    _ => {}
                }
                i += 1;
            }
            None
        }
        _ => {
            while i < b.len() && !matches!(b[i], b',' | b'}' | b']') && !b[i].is_ascii_whitespace() {
                i += 1;
            }
            Some(i)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(k: &str) -> Seg {
        Seg::Key(k.into())
    }

    #[test]
    fn finds_nested_values_and_keys() {
        let t = r#"{ "a": [1, {"b": "x]}"}, {"c" : [true, null]}], "d": 2 }"#;
        let f = locate(t, &[key("a"), Seg::Index(2), key("c"), Seg::Index(1)]).unwrap();
        assert_eq!(&t[f.value..f.value + 4], "null");
        let d = locate(t, &[key("d")]).unwrap();
        assert_eq!(&t[d.key.unwrap()..d.value], "\"d\": ");
        assert_eq!(locate(t, &[key("a"), Seg::Index(3)]), None);
        assert_eq!(locate(t, &[key("zz")]), None);
    }

    #[test]
    fn escaped_keys_compare_decoded() {
        let t = r#"{"a\"b": 1, "\u0063": 2}"#;
        assert_eq!(&t[locate(t, &[key("c")]).unwrap().value..][..1], "2");
        assert_eq!(&t[locate(t, &[key("a\"b")]).unwrap().value..][..1], "1");
    }

    #[test]
    fn deep_documents_do_not_recurse() {
        let depth = 50_000;
        let t = format!("{}1{}", "[".repeat(depth), "]".repeat(depth));
        let path = vec![Seg::Index(0); depth];
        assert_eq!(locate(&t, &path).unwrap().value, depth);
    }
}
