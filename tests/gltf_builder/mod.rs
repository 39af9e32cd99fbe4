//! A small glTF writer for tests: accessors into one binary buffer, written out as a `.gltf`
//! with a data-URI buffer or as a `.glb`.
#![allow(dead_code)]

use base64::Engine;
use serde_json::{json, Value};

/// Builds a glTF's binary buffer, views and accessors.
#[derive(Default)]
pub struct Builder {
    pub bin: Vec<u8>,
    pub views: Vec<Value>,
    pub accessors: Vec<Value>,
}

pub const BYTE: u32 = 5120;
pub const UNSIGNED_BYTE: u32 = 5121;
pub const SHORT: u32 = 5122;
pub const UNSIGNED_SHORT: u32 = 5123;
pub const UNSIGNED_INT: u32 = 5125;
pub const FLOAT: u32 = 5126;

pub fn f32s(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}
pub fn u16s(v: &[u16]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}
pub fn i16s(v: &[i16]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

impl Builder {
    pub fn view(&mut self, bytes: &[u8]) -> usize {
        while self.bin.len() % 4 != 0 {
            self.bin.push(0);
        }
        self.views.push(json!({ "buffer": 0, "byteOffset": self.bin.len(), "byteLength": bytes.len() }));
        self.bin.extend_from_slice(bytes);
        self.views.len() - 1
    }

    pub fn accessor(&mut self, bytes: &[u8], component: u32, count: usize, ty: &str, normalized: bool) -> usize {
        let view = self.view(bytes);
        let mut a = json!({ "bufferView": view, "componentType": component, "count": count, "type": ty });
        if normalized {
            a["normalized"] = json!(true);
        }
        self.accessors.push(a);
        self.accessors.len() - 1
    }

    pub fn positions(&mut self, p: &[[f32; 3]]) -> usize {
        let flat: Vec<f32> = p.iter().flatten().copied().collect();
        let i = self.accessor(&f32s(&flat), FLOAT, p.len(), "VEC3", false);
        let min = (0..3).map(|c| p.iter().map(|v| v[c]).fold(f32::MAX, f32::min)).collect::<Vec<_>>();
        let max = (0..3).map(|c| p.iter().map(|v| v[c]).fold(f32::MIN, f32::max)).collect::<Vec<_>>();
        self.accessors[i]["min"] = json!(min);
        self.accessors[i]["max"] = json!(max);
        i
    }

    /// The whole file with `rest` merged in, the buffer as a base64 data URI.
    pub fn gltf(&self, rest: Value) -> Value {
        let uri = format!(
            "data:application/octet-stream;base64,{}",
            base64::engine::general_purpose::STANDARD.encode(&self.bin)
        );
        let mut root = json!({
            "asset": { "version": "2.0" },
            "buffers": [{ "byteLength": self.bin.len(), "uri": uri }],
            "bufferViews": self.views,
            "accessors": self.accessors,
        });
        if let (Some(r), Value::Object(more)) = (root.as_object_mut(), rest) {
            r.extend(more);
        }
        root
    }

    /// The same content as a GLB (the buffer in the BIN chunk).
    pub fn glb(&self, rest: Value) -> Vec<u8> {
        let mut root = self.gltf(rest);
        root["buffers"] = json!([{ "byteLength": self.bin.len() }]);
        let mut json_bytes = serde_json::to_vec(&root).unwrap();
        while json_bytes.len() % 4 != 0 {
            json_bytes.push(b' ');
        }
        let mut bin = self.bin.clone();
        while bin.len() % 4 != 0 {
            bin.push(0);
        }
        let total = 12 + 8 + json_bytes.len() + 8 + bin.len();
        let mut out = Vec::new();
        out.extend(b"glTF");
        out.extend(2u32.to_le_bytes());
        out.extend((total as u32).to_le_bytes());
        out.extend((json_bytes.len() as u32).to_le_bytes());
        out.extend(b"JSON");
        out.extend(json_bytes);
        out.extend((bin.len() as u32).to_le_bytes());
        out.extend(b"BIN\0");
        out.extend(bin);
        out
    }
}
