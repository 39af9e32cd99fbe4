//! JSON with comments: `//` and `/* */` are blanked out in place so a plain JSON parser can read
//! the text and its line:column positions still point into the file as the user wrote it.
//!
//! Every byte of a comment becomes a space except `\n`, which stays, so no line moves and no
//! column shifts (multi-byte characters inside comments become several spaces: columns are in
//! bytes, as serde_json counts them).

/// Where an unterminated block comment starts (a byte offset), the one comment error there is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct UnterminatedComment(pub usize);

/// Returns `text` with its comments blanked. Comment markers inside strings are left alone.
pub fn strip_comments(text: &str) -> Result<String, UnterminatedComment> {
    let mut out = text.as_bytes().to_vec();
    let b = text.as_bytes();
    let mut i = 0;
    // A UTF-8 byte-order mark (Windows editors write one) is blanked like a comment, so the
    // parser does not stop at 1:1 with "expected value".
    if b.starts_with(&[0xEF, 0xBB, 0xBF]) {
        out[..3].fill(b' ');
        i = 3;
    }
    while i < b.len() {
        match b[i] {
            b'"' => i = skip_string(b, i),
            b'/' if b.get(i + 1) == Some(&b'/') => {
                while i < b.len() && b[i] != b'\n' {
                    out[i] = b' ';
                    i += 1;
                }
            }
            b'/' if b.get(i + 1) == Some(&b'*') => {
                let start = i;
                let end = find_block_end(b, i + 2).ok_or(UnterminatedComment(start))?;
                for (o, &c) in out[start..end].iter_mut().zip(&b[start..end]) {
                    if c != b'\n' {
                        *o = b' ';
                    }
                }
                i = end;
            }
            _ => i += 1,
        }
    }
    // Whole comment bytes were replaced by ASCII spaces, so the result is still UTF-8; the
    // fallback keeps this function total without an unwrap.
    Ok(String::from_utf8(out).unwrap_or_else(|e| String::from_utf8_lossy(e.as_bytes()).into_owned()))
}

/// The index just past the string that starts at `start` (or the end of the text if it never
/// closes: the JSON parser reports that).
fn skip_string(b: &[u8], start: usize) -> usize {
    let mut i = start + 1;
    while i < b.len() {
        match b[i] {
            b'\\' => i += 2,
            b'"' => return i + 1,
            _ => i += 1,
        }
    }
    b.len()
}

/// The index just past the `*/` that closes a block comment whose body starts at `from`.
fn find_block_end(b: &[u8], from: usize) -> Option<usize> {
    (from..b.len().saturating_sub(1)).find(|&i| b[i] == b'*' && b[i + 1] == b'/').map(|i| i + 2)
}

/// 1-based line and byte column of `offset`, counted the way serde_json counts them.
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text.as_bytes()[..offset.min(text.len())];
    let line_start = before.iter().rposition(|&c| c == b'\n').map_or(0, |p| p + 1);
    let line = 1 + before.iter().filter(|&&c| c == b'\n').count();
    (line, offset - line_start + 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn comments_become_spaces_and_newlines_stay() {
        let src = "{ // one\n  \"a\": /* two\n three */ 1 }";
        let out = strip_comments(src).unwrap();
        assert_eq!(out, "{       \n  \"a\":       \n          1 }");
        assert_eq!(out.len(), src.len());
    }

    #[test]
    fn comment_markers_inside_strings_are_kept() {
        let src = r#"{"url": "http://x/*y*/", "q": "a\"//b"} // end"#;
        assert_eq!(strip_comments(src).unwrap(), r#"{"url": "http://x/*y*/", "q": "a\"//b"}       "#);
    }

    #[test]
    fn multibyte_characters_in_comments_keep_byte_columns() {
        let src = "// héllo ☃\n1";
        let out = strip_comments(src).unwrap();
        assert_eq!(out.len(), src.len());
        assert!(out.ends_with("\n1"));
    }

    #[test]
    fn unterminated_block_comment_reports_its_start() {
        assert_eq!(strip_comments("{\n  /* open"), Err(UnterminatedComment(4)));
        assert_eq!(strip_comments("/*/"), Err(UnterminatedComment(0)));
    }

    #[test]
    fn line_col_is_one_based_in_bytes() {
        let t = "ab\ncd\n";
        assert_eq!(line_col(t, 0), (1, 1));
        assert_eq!(line_col(t, 4), (2, 2));
        assert_eq!(line_col(t, 6), (3, 1));
    }
}
