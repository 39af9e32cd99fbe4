//! The GLB container (spec 4.4): a 12-byte header, a JSON chunk, at most one BIN chunk, other
//! chunk types skipped. Read here rather than by the `gltf` crate so that every layout error
//! the Khronos validator names is refused with its byte offset and code (the crate accepted a
//! chunk running past the end or a second BIN chunk, and refused padding after the last chunk,
//! which the spec allows).

use super::error::{At, GltfError};

const MAGIC: &[u8; 4] = b"glTF";
const JSON: u32 = 0x4E4F_534A;
const BIN: u32 = 0x004E_4942;
const HEADER: usize = 12;
const CHUNK_HEADER: usize = 8;

/// Whether `bytes` are a GLB rather than glTF JSON (GLB starts with its magic).
pub fn is_glb(bytes: &[u8]) -> bool {
    bytes.starts_with(MAGIC)
}

/// A GLB's JSON chunk and BIN chunk, borrowed from the file's bytes.
pub struct Glb<'a> {
    pub json: &'a [u8],
    pub bin: Option<&'a [u8]>,
}

fn u32_at(bytes: &[u8], at: usize) -> Option<u32> {
    let b = bytes.get(at..at.checked_add(4)?)?;
    Some(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
}

/// Splits a GLB into its chunks; a warning goes to `warnings` for bytes after the declared
/// length (GLB_EXTRA_DATA: the spec's length is the file's, what follows is not read).
pub fn split<'a>(at: At, bytes: &'a [u8], warnings: &mut Vec<String>) -> Result<Glb<'a>, GltfError> {
    let fail = |offset: usize, code: &'static str, message: String| {
        Err(at.err("", format!("GLB byte {offset}: {message}")).with_code(code))
    };
    if bytes.len() < HEADER {
        return fail(
            bytes.len().min(8),
            "GLB_UNEXPECTED_END_OF_HEADER",
            format!("the file ends inside the 12-byte header ({} bytes)", bytes.len()),
        );
    }
    if !is_glb(bytes) {
        return fail(0, "GLB_INVALID_MAGIC", "expected the magic \"glTF\"".into());
    }
    let version = u32_at(bytes, 4).unwrap_or(0);
    if version != 2 {
        return fail(4, "GLB_INVALID_VERSION", format!("version {version}; piazza reads GLB version 2"));
    }
    let length = u32_at(bytes, 8).unwrap_or(0) as usize;
    if length < HEADER + CHUNK_HEADER {
        return fail(8, "GLB_LENGTH_TOO_SMALL", format!("length {length} leaves no room for a chunk"));
    }
    if length > bytes.len() {
        return fail(
            8,
            "GLB_LENGTH_MISMATCH",
            format!("length {length} is past the end of the file ({} bytes)", bytes.len()),
        );
    }
    if length < bytes.len() {
        warnings.push(format!(
            "{}: GLB byte {length}: {} bytes after the GLB's declared length are not read (GLB_EXTRA_DATA)",
            at.0.display(),
            bytes.len() - length
        ));
    }
    let bytes = &bytes[..length];
    let (mut json, mut bin) = (None, None);
    let mut offset = HEADER;
    while offset < length {
        let (Some(chunk_length), Some(kind)) = (u32_at(bytes, offset), u32_at(bytes, offset + 4)) else {
            return fail(offset, "GLB_UNEXPECTED_END_OF_CHUNK_HEADER", "the file ends inside a chunk header".into());
        };
        let chunk_length = chunk_length as usize;
        let start = offset + CHUNK_HEADER;
        if chunk_length % 4 != 0 {
            return fail(
                offset,
                "GLB_CHUNK_LENGTH_UNALIGNED",
                format!("chunk length {chunk_length} is not a multiple of 4"),
            );
        }
        let Some(data) = start.checked_add(chunk_length).and_then(|end| bytes.get(start..end)) else {
            return fail(
                offset,
                "GLB_CHUNK_TOO_BIG",
                format!("a chunk of {chunk_length} bytes runs past the end of the GLB ({length} bytes)"),
            );
        };
        match kind {
            JSON if offset != HEADER || json.is_some() => {
                return fail(offset, "GLB_DUPLICATE_CHUNK", "a second JSON chunk".into());
            }
            JSON if chunk_length == 0 => return fail(offset, "GLB_EMPTY_CHUNK", "the JSON chunk is empty".into()),
            JSON => json = Some(data),
            _ if offset == HEADER => {
                return fail(offset, "GLB_UNEXPECTED_FIRST_CHUNK", "the first chunk is not the JSON chunk".into());
            }
            BIN if bin.is_some() => return fail(offset, "GLB_DUPLICATE_CHUNK", "a second BIN chunk".into()),
            BIN if offset != HEADER + CHUNK_HEADER + json.map_or(0, <[u8]>::len) => {
                return fail(
                    offset,
                    "GLB_UNEXPECTED_BIN_CHUNK",
                    "the BIN chunk must come right after the JSON chunk".into(),
                );
            }
            BIN => bin = Some(data),
            _ => {} // unknown chunk types are skipped (spec 4.4.3.1)
        }
        offset = start + chunk_length;
    }
    match json {
        Some(json) => Ok(Glb { json, bin }),
        None => fail(HEADER, "GLB_UNEXPECTED_FIRST_CHUNK", "no JSON chunk".into()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn glb(chunks: &[(u32, &[u8])]) -> Vec<u8> {
        let mut out = b"glTF".to_vec();
        out.extend(2u32.to_le_bytes());
        out.extend(0u32.to_le_bytes());
        for (kind, data) in chunks {
            out.extend((data.len() as u32).to_le_bytes());
            out.extend(kind.to_le_bytes());
            out.extend(*data);
        }
        let n = out.len() as u32;
        out[8..12].copy_from_slice(&n.to_le_bytes());
        out
    }

    fn code(bytes: &[u8]) -> Option<&'static str> {
        split(At(Path::new("t.glb")), bytes, &mut Vec::new()).err().and_then(|e| e.code)
    }

    #[test]
    fn json_then_bin_splits_and_layout_errors_carry_the_validators_code() {
        let ok = glb(&[(JSON, b"{}  "), (BIN, &[1, 2, 3, 4])]);
        let g = split(At(Path::new("t.glb")), &ok, &mut Vec::new()).ok().unwrap();
        assert_eq!((g.json, g.bin), (&b"{}  "[..], Some(&[1u8, 2, 3, 4][..])));
        assert_eq!(code(&glb(&[(JSON, b"{}  "), (BIN, b"abcd"), (BIN, b"abcd")])), Some("GLB_DUPLICATE_CHUNK"));
        assert_eq!(code(&glb(&[(BIN, b"abcd")])), Some("GLB_UNEXPECTED_FIRST_CHUNK"));
        assert_eq!(code(&glb(&[(JSON, b"{} ")])), Some("GLB_CHUNK_LENGTH_UNALIGNED"));
        assert_eq!(code(&ok[..5]), Some("GLB_UNEXPECTED_END_OF_HEADER"));
        assert_eq!(code(&ok[..ok.len() - 4]), Some("GLB_LENGTH_MISMATCH"));
        let mut padded = ok.clone();
        padded.push(0);
        let mut warnings = Vec::new();
        assert!(split(At(Path::new("t.glb")), &padded, &mut warnings).is_ok());
        assert!(warnings[0].contains("GLB_EXTRA_DATA"), "{warnings:?}");
    }
}
