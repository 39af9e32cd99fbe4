//! Checks on the raw JSON that gltf 1.4.1's validation leaves to `unwrap`s in its accessors
//! (found by fuzzing: each would panic on a file that parses), done before the document is
//! built so each is an error naming its JSON path instead.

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
