//! Checks on the raw JSON before the document is built: what gltf 1.4.1's validation leaves to
//! `unwrap`s in its accessors (found by fuzzing: each would panic on a file that parses), and
//! the data layout rules of the Khronos validator whose breach changes what piazza would read
//! (a view past its buffer, a stride out of range), each an error naming its JSON path and the
//! validator's code.

use super::error::{At, GltfError};
use gltf::json::validation::Checked;

/// The first problem found, if any.
pub fn precheck(at: At, json: &gltf::json::Root) -> Result<(), GltfError> {
    // validation's primitive hook indexes the accessor POSITION names without a bounds check.
    for (m, mesh) in json.meshes.iter().enumerate() {
        for (p, prim) in mesh.primitives.iter().enumerate() {
            let position = prim.attributes.get(&Checked::Valid(gltf::Semantic::Positions));
            if let Some(index) = position.filter(|i| i.value() >= json.accessors.len()) {
                return Err(at.err(
                    format!("meshes[{m}].primitives[{p}].attributes.POSITION"),
                    format!("names accessors[{}], but there are {}", index.value(), json.accessors.len()),
                ));
            }
        }
    }
    // The accessors a mesh reads go through Accessor::data_type and ::dimensions, which unwrap;
    // an unknown type elsewhere (the validator's VALUE_NOT_IN_LIST, a warning) is tolerated.
    for (m, mesh) in json.meshes.iter().enumerate() {
        for (p, prim) in mesh.primitives.iter().enumerate() {
            let path = format!("meshes[{m}].primitives[{p}]");
            let attributes = prim.attributes.iter().map(|(semantic, i)| {
                let name = match semantic {
                    Checked::Valid(s) => s.to_string(),
                    Checked::Invalid => "?".to_string(),
                };
                (format!("{path}.attributes.{name}"), i.value())
            });
            let indices = prim.indices.iter().map(|i| (format!("{path}.indices"), i.value()));
            for (here, i) in attributes.chain(indices) {
                let Some(a) = json.accessors.get(i) else { continue }; // validation reports it
                if matches!(a.type_, Checked::Invalid) || matches!(a.component_type, Checked::Invalid) {
                    return Err(at
                        .err(here, format!("accessors[{i}] has an unknown type or componentType"))
                        .with_code("VALUE_NOT_IN_LIST"));
                }
            }
        }
    }
    // Image::source unwraps the uri, or the mimeType beside a bufferView.
    for (i, image) in json.images.iter().enumerate() {
        match (&image.buffer_view, &image.mime_type, &image.uri) {
            (Some(_), Some(_), _) | (None, _, Some(_)) => {}
            (Some(_), None, _) => return Err(at.err(format!("images[{i}]"), "has a bufferView but no mimeType")),
            (None, _, None) => return Err(at.err(format!("images[{i}]"), "expected a uri or a bufferView")),
        }
    }
    // Camera::projection unwraps the object its type names.
    for (i, camera) in json.cameras.iter().enumerate() {
        let ok = match camera.type_ {
            Checked::Valid(gltf::json::camera::Type::Perspective) => camera.perspective.is_some(),
            Checked::Valid(gltf::json::camera::Type::Orthographic) => camera.orthographic.is_some(),
            Checked::Invalid => true, // validation reports it
        };
        if !ok {
            return Err(at.err(format!("cameras[{i}]"), "has no object for its type (perspective or orthographic)"));
        }
    }
    // Light::kind unwraps `spot` on a spot light.
    if let Some(lights) = json.extensions.as_ref().and_then(|e| e.khr_lights_punctual.as_ref()) {
        use gltf::json::extensions::scene::khr_lights_punctual::Type;
        for (i, light) in lights.lights.iter().enumerate() {
            if light.type_ == Checked::Valid(Type::Spot) && light.spot.is_none() {
                return Err(
                    at.err(format!("extensions.KHR_lights_punctual.lights[{i}]"), "a spot light needs \"spot\"")
                );
            }
        }
    }
    Ok(())
}

/// The validator's buffer and view layout rules whose breach changes what piazza
/// would read, over every object (not only those a mesh reads, as the validator does: a file
/// that breaks them is broken). `glb` is whether the file is a GLB, and `bin` its BIN chunk.
pub fn data_layout(
    at: At,
    json: &gltf::json::Root,
    glb: bool,
    bin: Option<&[u8]>,
    warnings: &mut Vec<String>,
) -> Result<(), GltfError> {
    for (i, buffer) in json.buffers.iter().enumerate() {
        if buffer.uri.is_some() || i != 0 || !glb {
            continue;
        }
        let length = buffer.byte_length.0;
        match bin {
            None => {
                return Err(at
                    .err(format!("buffers[{i}]"), "has no uri and the GLB has no BIN chunk to hold it")
                    .with_code("BUFFER_MISSING_GLB_DATA"))
            }
            Some(bin) if (bin.len() as u64) < length => {
                return Err(at
                    .err(
                        format!("buffers[{i}].byteLength"),
                        format!("is {length}, the GLB's BIN chunk {} bytes", bin.len()),
                    )
                    .with_code("BUFFER_GLB_CHUNK_TOO_SMALL"))
            }
            Some(bin) if bin.len() as u64 > length + 3 => warnings.push(at.warning(
                &format!("buffers[{i}].byteLength"),
                format_args!("is {length}, the GLB's BIN chunk {} bytes; the rest is not read", bin.len()),
                "BUFFER_GLB_CHUNK_TOO_BIG",
            )),
            Some(_) => {}
        }
    }
    for (i, view) in json.buffer_views.iter().enumerate() {
        let path = format!("bufferViews[{i}]");
        let Some(buffer) = json.buffers.get(view.buffer.value()) else { continue }; // validation reports it
        let (offset, length) = (view.byte_offset.map_or(0, |o| o.0), view.byte_length.0);
        if offset.checked_add(length).is_none_or(|end| end > buffer.byte_length.0) {
            return Err(at
                .err(
                    path,
                    format!(
                        "bytes {offset}..{} lie past the end of buffers[{}] ({} bytes)",
                        offset.saturating_add(length),
                        view.buffer.value(),
                        buffer.byte_length.0
                    ),
                )
                .with_code("BUFFER_VIEW_TOO_LONG"));
        }
        let Some(stride) = view.byte_stride.map(|s| s.0 as u64) else { continue };
        let stride_err = |message: String, code| Err(at.err(format!("{path}.byteStride"), message).with_code(code));
        if !(4..=252).contains(&stride) {
            return stride_err(format!("{stride} is outside 4..=252"), "VALUE_NOT_IN_RANGE");
        }
        if stride % 4 != 0 {
            return stride_err(format!("{stride} is not a multiple of 4"), "VALUE_MULTIPLE_OF");
        }
        if stride > length {
            return stride_err(
                format!("{stride} is more than the view's {length} bytes"),
                "BUFFER_VIEW_TOO_BIG_BYTE_STRIDE",
            );
        }
        if view.target == Some(Checked::Valid(gltf::json::buffer::Target::ElementArrayBuffer)) {
            return stride_err(
                "is set on a view of indices (target 34963), whose elements are packed".into(),
                "BUFFER_VIEW_INVALID_BYTE_STRIDE",
            );
        }
    }
    Ok(())
}

/// Size in bytes of one component, for an accessor whose componentType is known.
fn component_size(a: &gltf::json::Accessor) -> Option<u64> {
    use gltf::json::accessor::ComponentType as C;
    match &a.component_type {
        Checked::Valid(gltf::json::accessor::GenericComponentType(c)) => Some(match c {
            C::I8 | C::U8 => 1,
            C::I16 | C::U16 => 2,
            C::U32 | C::F32 => 4,
        }),
        Checked::Invalid => None,
    }
}

/// The JSON path an error about accessor `i` is named by: the first mesh attribute or index
/// reference to it (what a user is looking at), else the accessor alone.
fn accessor_user(json: &gltf::json::Root, i: usize) -> String {
    for (m, mesh) in json.meshes.iter().enumerate() {
        for (p, prim) in mesh.primitives.iter().enumerate() {
            for (semantic, a) in &prim.attributes {
                if let (Checked::Valid(s), true) = (semantic, a.value() == i) {
                    return format!("meshes[{m}].primitives[{p}].attributes.{} (accessors[{i}])", s.to_string());
                }
            }
            if prim.indices.is_some_and(|a| a.value() == i) {
                return format!("meshes[{m}].primitives[{p}].indices (accessors[{i}])");
            }
        }
    }
    format!("accessors[{i}]")
}

/// The validator's accessor layout rules, from the JSON alone (they hold whether or not the
/// buffer's bytes are at hand): elements inside their view, a stride no smaller than an element,
/// a sparse count within the count, and packed indices are refusals; offsets that are not a
/// multiple of the component size are read as written, with a warning.
pub fn accessor_layout(at: At, json: &gltf::json::Root, warnings: &mut Vec<String>) -> Result<(), GltfError> {
    let is_indices: Vec<bool> = (0..json.accessors.len())
        .map(|i| json.meshes.iter().flat_map(|m| &m.primitives).any(|p| p.indices.is_some_and(|a| a.value() == i)))
        .collect();
    for (i, a) in json.accessors.iter().enumerate() {
        let (Some(size), Checked::Valid(ty)) = (component_size(a), &a.type_) else { continue };
        let count = a.count.0;
        if let Some(sparse) = &a.sparse {
            if sparse.count.0 > count {
                return Err(at
                    .err(
                        format!("accessors[{i}].sparse.count"),
                        format!("is {}, above the accessor's count {count}", sparse.count.0),
                    )
                    .with_code("ACCESSOR_SPARSE_COUNT_OUT_OF_RANGE"));
            }
        }
        let Some(view) = a.buffer_view.and_then(|v| json.buffer_views.get(v.value()).map(|view| (v.value(), view)))
        else {
            continue;
        };
        let (v, view) = view;
        // Matrix columns start on 4-byte boundaries (spec 3.6.2.4), which pads 1- and 2-byte ones.
        let (columns, rows) = match ty {
            gltf::json::accessor::Type::Mat2 => (2, 2),
            gltf::json::accessor::Type::Mat3 => (3, 3),
            gltf::json::accessor::Type::Mat4 => (4, 4),
            other => (1, other.multiplicity() as u64),
        };
        let column = if columns > 1 { (rows * size).next_multiple_of(4) } else { rows * size };
        let elem = column * (columns - 1) + rows * size;
        let offset = a.byte_offset.map_or(0, |o| o.0);
        let here = || accessor_user(json, i);
        if is_indices[i] && view.byte_stride.is_some() {
            return Err(at
                .err(
                    here(),
                    format!("reads indices through bufferViews[{v}], which has a byteStride (indices are packed)"),
                )
                .with_code("MESH_PRIMITIVE_INDICES_ACCESSOR_WITH_BYTESTRIDE"));
        }
        let stride = view.byte_stride.map_or(column * columns, |s| s.0 as u64);
        if stride < elem {
            return Err(at
                .err(
                    here(),
                    format!("byteStride {stride} of bufferViews[{v}] is smaller than one element ({elem} bytes)"),
                )
                .with_code("ACCESSOR_SMALL_BYTESTRIDE"));
        }
        let end = (count > 0).then(|| stride.checked_mul(count - 1)?.checked_add(offset)?.checked_add(elem)).flatten();
        if count > 0 && end.is_none_or(|end| end > view.byte_length.0) {
            return Err(at
                .err(
                    here(),
                    format!(
                        "{count} elements of {elem} bytes from byte {offset} lie past the end of bufferViews[{v}] ({} bytes)",
                        view.byte_length.0
                    ),
                )
                .with_code("ACCESSOR_TOO_LONG"));
        }
        let view_offset = view.byte_offset.map_or(0, |o| o.0);
        if offset % size != 0 || (view_offset + offset) % size != 0 {
            warnings.push(at.warning(
                &format!("accessors[{i}].byteOffset"),
                format_args!("{offset} (+ the view's {view_offset}) is not a multiple of the component size {size}; read as written"),
                if offset % size != 0 { "ACCESSOR_OFFSET_ALIGNMENT" } else { "ACCESSOR_TOTAL_OFFSET_ALIGNMENT" },
            ));
        }
    }
    Ok(())
}
