//! Reading accessors from buffer bytes with every range checked: the accessor against its view,
//! the view against its buffer, sparse indices against the count. Integer components are
//! converted as the spec says (normalised or not, KHR_mesh_quantization), so callers get `f32`s.

use super::error::{At, GltfError};
use gltf::accessor::{DataType, Dimensions};
use gltf::Accessor;

/// The most elements one accessor may hold (2^24): far above any real mesh, low enough that a
/// forged count cannot ask for gigabytes, and every integer below it is exact as an `f32`.
pub const MAX_ELEMENTS: usize = 1 << 24;

/// An accessor's elements as `f32`, `components` per element, one after another.
pub struct Floats {
    pub data: Vec<f32>,
    pub components: usize,
}

impl Floats {
    pub fn count(&self) -> usize {
        self.data.len() / self.components.max(1)
    }

    pub fn get<const N: usize>(&self, i: usize) -> [f32; N] {
        let mut out = [0.0; N];
        let c = self.components.min(N);
        out[..c].copy_from_slice(&self.data[i * self.components..i * self.components + c]);
        out
    }
}

fn component(bytes: &[u8], ty: DataType, normalized: bool) -> f32 {
    // Normalised signed values clamp at -1 (the spec's max(c / MAX, -1.0)).
    match ty {
        DataType::I8 => {
            let v = bytes[0] as i8 as f32;
            if normalized {
                (v / 127.0).max(-1.0)
            } else {
                v
            }
        }
        DataType::U8 => {
            let v = bytes[0] as f32;
            if normalized {
                v / 255.0
            } else {
                v
            }
        }
        DataType::I16 => {
            let v = i16::from_le_bytes([bytes[0], bytes[1]]) as f32;
            if normalized {
                (v / 32767.0).max(-1.0)
            } else {
                v
            }
        }
        DataType::U16 => {
            let v = u16::from_le_bytes([bytes[0], bytes[1]]) as f32;
            if normalized {
                v / 65535.0
            } else {
                v
            }
        }
        DataType::U32 => u32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]) as f32,
        DataType::F32 => f32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]),
    }
}

/// The bytes of buffer view `view`, checked against its buffer.
pub fn view_bytes<'b>(at: At, view: &gltf::buffer::View, buffers: &'b [Vec<u8>]) -> Result<&'b [u8], GltfError> {
    let buffer = view.buffer();
    let data = buffers.get(buffer.index()).ok_or_else(|| {
        at.err(format!("bufferViews[{}].buffer", view.index()), format!("no buffers[{}] loaded", buffer.index()))
    })?;
    if data.is_empty() && view.length() > 0 && matches!(buffer.source(), gltf::buffer::Source::Bin) {
        return Err(at.err(
            format!("bufferViews[{}]", view.index()),
            format!("buffers[{}] has no data (no uri, and not the GLB's BIN chunk)", buffer.index()),
        ));
    }
    let end = view.offset().checked_add(view.length());
    match end {
        Some(end) if end <= data.len() => Ok(&data[view.offset()..end]),
        _ => Err(at.err(
            format!("bufferViews[{}]", view.index()),
            format!(
                "bytes {}..{} lie past the end of buffers[{}] ({} bytes)",
                view.offset(),
                view.offset().saturating_add(view.length()),
                buffer.index(),
                data.len()
            ),
        )),
    }
}

/// Checks that `count` elements of `elem` bytes every `stride` from `offset` fit in `len` bytes.
fn check_span(count: usize, offset: usize, stride: usize, elem: usize, len: usize) -> Option<()> {
    if count == 0 {
        return Some(());
    }
    let last = stride.checked_mul(count - 1)?.checked_add(offset)?.checked_add(elem)?;
    (last <= len).then_some(())
}

/// Reads `accessor` (with its sparse substitutions) as floats. `path` is the JSON path of the
/// reference being read, for messages; the accessor's own index is added to it (empty: the
/// accessor is named alone).
pub fn read_floats(at: At, path: &str, accessor: &Accessor, buffers: &[Vec<u8>]) -> Result<Floats, GltfError> {
    let here = if path.is_empty() {
        format!("accessors[{}]", accessor.index())
    } else {
        format!("{path} (accessors[{}])", accessor.index())
    };
    let ty = accessor.data_type();
    let components = accessor.dimensions().multiplicity();
    let csize = ty.size();
    let elem = components * csize;
    let count = accessor.count();
    if count > MAX_ELEMENTS {
        return Err(at.err(here, format!("count {count} is above the {MAX_ELEMENTS} elements piazza reads")));
    }
    let mut data = vec![0.0f32; count * components];
    let normalized = accessor.normalized();
    // Matrix columns start on 4-byte boundaries; with 1- and 2-byte components that pads rows
    // (spec 3.6.2.4), so element k's column c sits at c * column_stride.
    let (columns, rows) = match accessor.dimensions() {
        Dimensions::Mat2 => (2, 2),
        Dimensions::Mat3 => (3, 3),
        Dimensions::Mat4 => (4, 4),
        _ => (1, components),
    };
    let column_stride = if columns > 1 { (rows * csize).next_multiple_of(4) } else { rows * csize };
    let packed_elem = columns * column_stride - (column_stride - rows * csize);
    if let Some(view) = accessor.view() {
        let bytes = view_bytes(at, &view, buffers)?;
        let stride = view.stride().unwrap_or(column_stride * columns);
        if stride < packed_elem {
            return Err(at
                .err(here, format!("byteStride {stride} is smaller than one element ({packed_elem} bytes)"))
                .with_code("ACCESSOR_SMALL_BYTESTRIDE"));
        }
        if check_span(count, accessor.offset(), stride, packed_elem, bytes.len()).is_none() {
            return Err(at.err(
                here,
                format!(
                    "{count} elements of {packed_elem} bytes from byte {} lie past the end of bufferViews[{}] ({} bytes)",
                    accessor.offset(),
                    view.index(),
                    bytes.len()
                ),
            )
            .with_code("ACCESSOR_TOO_LONG"));
        }
        for k in 0..count {
            let base = accessor.offset() + k * stride;
            for c in 0..columns {
                for r in 0..rows {
                    let o = base + c * column_stride + r * csize;
                    data[k * components + c * rows + r] = component(&bytes[o..o + csize], ty, normalized);
                }
            }
        }
    }
    if let Some(sparse) = accessor.sparse() {
        let n = sparse.count();
        let sparse_path = format!("accessors[{}].sparse", accessor.index());
        if n > count {
            return Err(at.err(sparse_path, format!("count {n} is above the accessor's count {count}")));
        }
        let iview = sparse.indices().view();
        let ibytes = view_bytes(at, &iview, buffers)?;
        let isize = match sparse.indices().index_type() {
            gltf::accessor::sparse::IndexType::U8 => 1,
            gltf::accessor::sparse::IndexType::U16 => 2,
            gltf::accessor::sparse::IndexType::U32 => 4,
        };
        let ioff = sparse.indices().offset();
        if check_span(n, ioff, isize, isize, ibytes.len()).is_none() {
            return Err(at.err(format!("{sparse_path}.indices"), "indices lie past the end of their bufferView"));
        }
        let vview = sparse.values().view();
        let vbytes = view_bytes(at, &vview, buffers)?;
        let voff = sparse.values().offset();
        if check_span(n, voff, elem, elem, vbytes.len()).is_none() {
            return Err(at.err(format!("{sparse_path}.values"), "values lie past the end of their bufferView"));
        }
        for s in 0..n {
            let o = ioff + s * isize;
            let index = match isize {
                1 => ibytes[o] as usize,
                2 => u16::from_le_bytes([ibytes[o], ibytes[o + 1]]) as usize,
                _ => u32::from_le_bytes([ibytes[o], ibytes[o + 1], ibytes[o + 2], ibytes[o + 3]]) as usize,
            };
            if index >= count {
                return Err(at.err(
                    format!("{sparse_path}.indices"),
                    format!("index {index} (entry {s}) is past the accessor's count {count}"),
                ));
            }
            for c in 0..components {
                let o = voff + s * elem + c * csize;
                data[index * components + c] = component(&vbytes[o..o + csize], ty, normalized);
            }
        }
    }
    Ok(Floats { data, components })
}

/// Reads an index accessor (unsigned byte, short or int scalars) as `u32`.
pub fn read_indices(at: At, path: &str, accessor: &Accessor, buffers: &[Vec<u8>]) -> Result<Vec<u32>, GltfError> {
    let here = format!("{path} (accessors[{}])", accessor.index());
    if accessor.dimensions() != Dimensions::Scalar
        || !matches!(accessor.data_type(), DataType::U8 | DataType::U16 | DataType::U32)
    {
        return Err(at.err(here, "expected unsigned byte, short or int scalars for indices"));
    }
    // Every u32 is exact in the f32 path only below 2^24, so read integers directly.
    if accessor.data_type() == DataType::U32 && accessor.sparse().is_none() {
        if let Some(view) = accessor.view() {
            let bytes = view_bytes(at, &view, buffers)?;
            let count = accessor.count();
            let stride = view.stride().unwrap_or(4);
            if count > MAX_ELEMENTS
                || stride < 4
                || check_span(count, accessor.offset(), stride, 4, bytes.len()).is_none()
            {
                return Err(at.err(here, format!("{count} indices lie past the end of bufferViews[{}]", view.index())));
            }
            return Ok((0..count)
                .map(|k| {
                    let o = accessor.offset() + k * stride;
                    u32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]])
                })
                .collect());
        }
    }
    let floats = read_floats(at, path, accessor, buffers)?;
    Ok(floats.data.iter().map(|&v| v as u32).collect())
}

/// Reads every accessor no mesh primitive reads (animation and skin data, unused ones), as the
/// validator does, and returns a warning for each that is broken (past its view, NaN or
/// infinite floats): nothing piazza draws reads them, so they do not stop the load, but the
/// file is broken. Accessors of an unknown type (a warning of the validator's) are skipped.
pub fn check_unread(at: At, doc: &gltf::Document, buffers: &[Vec<u8>]) -> Vec<String> {
    use gltf::json::validation::Checked;
    let mut read = vec![false; doc.accessors().len()];
    for mesh in doc.meshes() {
        for prim in mesh.primitives() {
            for a in prim.attributes().map(|(_, a)| a).chain(prim.indices()) {
                read[a.index()] = true;
            }
        }
    }
    let json = doc.as_json();
    let mut warnings = Vec::new();
    for accessor in doc.accessors().filter(|a| !read[a.index()]) {
        let j = &json.accessors[accessor.index()];
        if matches!(j.type_, Checked::Invalid) || matches!(j.component_type, Checked::Invalid) {
            continue;
        }
        let path = format!("accessors[{}]", accessor.index());
        let no_data = accessor.view().is_some_and(|v| buffers.get(v.buffer().index()).is_some_and(Vec::is_empty));
        let warning = match read_floats(at, "", &accessor, buffers) {
            Err(_) if no_data => continue, // a placeholder buffer: nothing to check
            Err(e) => format!("{}: {}", at.0.display(), e.detail()),
            Ok(f) => match f.data.iter().position(|v| !v.is_finite()) {
                Some(i) => at.warning(
                    &path,
                    format_args!("element {} is not a finite number", i / f.components.max(1)),
                    "ACCESSOR_INVALID_FLOAT",
                ),
                None => continue,
            },
        };
        warnings.push(format!("{warning}; nothing piazza draws reads it"));
    }
    warnings
}
