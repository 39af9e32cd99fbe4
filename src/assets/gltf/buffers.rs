//! Where a glTF's bytes live: the GLB binary chunk, `data:` URIs (base64) or files beside the
//! glTF (percent-encoded relative URIs).

use super::error::{At, GltfError};
use base64::Engine;
use std::path::{Path, PathBuf};

/// Decodes a `data:[<mime>][;base64],<data>` URI; `None` when `uri` is not a data URI.
pub fn decode_data_uri(at: At, path: &str, uri: &str) -> Option<Result<Vec<u8>, GltfError>> {
    let rest = uri.strip_prefix("data:")?;
    Some(match rest.split_once(',') {
        Some((meta, data)) if meta.ends_with(";base64") => base64::engine::general_purpose::STANDARD
            .decode(data.trim_end())
            .map_err(|e| at.err(path, format!("bad base64 in data URI: {e}")).with_code("INVALID_URI")),
        Some((_, data)) => Ok(percent_decode(data).into_bytes()),
        None => Err(at.err(path, "expected a data URI of the form data:<mime>;base64,<data>").with_code("INVALID_URI")),
    })
}

/// Undoes %XX escapes (URIs in glTF are percent-encoded); malformed escapes stay as written.
pub fn percent_decode(s: &str) -> String {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        let hex = |c: u8| (c as char).to_digit(16);
        if b[i] == b'%' && i + 2 < b.len() {
            if let (Some(h), Some(l)) = (hex(b[i + 1]), hex(b[i + 2])) {
                out.push((h * 16 + l) as u8);
                i += 3;
                continue;
            }
        }
        out.push(b[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// The file a relative URI names, beside `gltf_file`. Absolute URIs with a scheme are refused:
/// piazza reads files beside the glTF, not the network.
pub fn uri_file(at: At, path: &str, gltf_file: &Path, uri: &str) -> Result<PathBuf, GltfError> {
    if uri.contains("://") {
        return Err(at.err(
            path,
            format!("\"{uri}\" is an absolute URI; piazza reads no network, only files beside the glTF and data URIs"),
        ));
    }
    Ok(gltf_file.parent().unwrap_or(Path::new("")).join(percent_decode(uri)))
}

/// Every buffer's bytes, in order, each checked to hold its declared `byteLength`. A buffer with
/// no `uri` other than a GLB's first has no bytes here (a placeholder an extension may fill): an
/// empty buffer, so reading a view of it is an error naming the view.
pub fn load_buffers(
    at: At,
    doc: &gltf::Document,
    blob: Option<Vec<u8>>,
    gltf_file: &Path,
) -> Result<Vec<Vec<u8>>, GltfError> {
    let mut blob = blob;
    let mut out = Vec::new();
    for buffer in doc.buffers() {
        let path = format!("buffers[{}]", buffer.index());
        let data = match buffer.source() {
            gltf::buffer::Source::Bin => match blob.take().filter(|_| buffer.index() == 0) {
                Some(bin) => bin,
                None => {
                    out.push(Vec::new());
                    continue;
                }
            },
            gltf::buffer::Source::Uri(uri) => match decode_data_uri(at, &format!("{path}.uri"), uri) {
                Some(decoded) => decoded?,
                None => {
                    let file = uri_file(at, &format!("{path}.uri"), gltf_file, uri)?;
                    std::fs::read(&file).map_err(|e| {
                        at.err(format!("{path}.uri"), format!("cannot read {}: {e}", file.display()))
                            .with_code("IO_ERROR")
                    })?
                }
            },
        };
        if data.len() < buffer.length() {
            return Err(at
                .err(path, format!("byteLength is {} but only {} bytes are there", buffer.length(), data.len()))
                .with_code("BUFFER_BYTE_LENGTH_MISMATCH"));
        }
        out.push(data);
    }
    Ok(out)
}
