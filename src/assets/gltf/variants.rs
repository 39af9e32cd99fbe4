//! KHR_materials_variants: the file's named variants (`extensions.KHR_materials_variants
//! .variants`) and, per primitive, which material it takes under which of them
//! (`meshes[m].primitives[p].extensions.KHR_materials_variants.mappings`). Under variant `v` a
//! primitive whose mappings list `v` uses that mapping's material, else its own `material`.
//!
//! A fault in the extension never stops the load: the file is still a valid glTF drawn with its
//! own materials, so (as for a light of unknown type) the faulty part is left out with a warning
//! naming the JSON path and the Khronos validator's code: a variant without a name keeps its
//! index under a made-up name, a mapping whose material or variant index is out of range is
//! ignored, a variant a primitive maps twice keeps its first mapping.

use super::error::At;
use serde_json::Value;

/// The extension's name, in `extensionsUsed` and under each `extensions` object.
pub const EXTENSION: &str = "KHR_materials_variants";

/// One primitive's materials under the variants that map it, by variant index.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct PrimitiveVariants {
    /// `(variant, material)`, each variant at most once, in file order.
    pub mappings: Vec<(usize, usize)>,
}

impl PrimitiveVariants {
    /// The glTF material under `variant`, if this primitive's mappings list it (`None`: its own).
    pub fn material(&self, variant: usize) -> Option<usize> {
        self.mappings.iter().find(|(v, _)| *v == variant).map(|&(_, m)| m)
    }

    /// Every material a mapping names (for what must be prepared for them, such as tangents).
    pub fn materials(&self) -> impl Iterator<Item = usize> + '_ {
        self.mappings.iter().map(|&(_, m)| m)
    }
}

/// A file's variants and every primitive's mappings to them.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct GltfVariants {
    /// By variant index.
    pub names: Vec<String>,
    /// Per mesh, per primitive (the file's indices).
    pub mappings: Vec<Vec<PrimitiveVariants>>,
}

impl GltfVariants {
    /// Reads and checks the extension (a file without it has no variants).
    pub fn read(at: At, doc: &gltf::Document, warnings: &mut Vec<String>) -> GltfVariants {
        let root = doc.extension_value(EXTENSION);
        let names = root.map_or_else(Vec::new, |ext| variant_names(at, ext, warnings));
        let mappings = mappings(at, doc, root.is_some(), names.len(), doc.materials().len(), warnings);
        GltfVariants { names, mappings }
    }

    /// Primitive `primitive` of mesh `mesh`'s mappings (none for one the file lacks).
    pub fn primitive(&self, mesh: usize, primitive: usize) -> &PrimitiveVariants {
        static NONE: PrimitiveVariants = PrimitiveVariants { mappings: Vec::new() };
        self.mappings.get(mesh).and_then(|m| m.get(primitive)).unwrap_or(&NONE)
    }

    /// The variant called `name` (the first, if two share it).
    pub fn find(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }
}

/// The variants' names, by index, from the root's extension object `ext`. A variant without a
/// string `name` is called `variants[i]` (its index still counts: mappings refer to it); two
/// variants of the same name are a warning (choosing by name takes the first).
fn variant_names(at: At, ext: &Value, warnings: &mut Vec<String>) -> Vec<String> {
    let here = format!("extensions.{EXTENSION}");
    let Some(list) = ext.get("variants") else {
        warnings.push(at.warning(&here, "has no variants; none are offered", "UNDEFINED_PROPERTY"));
        return Vec::new();
    };
    let Value::Array(list) = list else {
        warnings.push(at.warning(&format!("{here}.variants"), "is not an array; no variants", "TYPE_MISMATCH"));
        return Vec::new();
    };
    if list.is_empty() {
        warnings.push(at.warning(&format!("{here}.variants"), "is empty; no variants", "EMPTY_ENTITY"));
    }
    let mut names: Vec<String> = Vec::with_capacity(list.len());
    for (i, v) in list.iter().enumerate() {
        let name = match v.get("name") {
            Some(Value::String(s)) => s.clone(),
            other => {
                let (what, code) = if other.is_some() {
                    ("is not a string", "TYPE_MISMATCH")
                } else {
                    ("is missing", "UNDEFINED_PROPERTY")
                };
                let made_up = format!("variants[{i}]");
                let message = format!("{what}; the variant is called \"{made_up}\"");
                warnings.push(at.warning(&format!("{here}.variants[{i}].name"), message, code));
                made_up
            }
        };
        if let Some(first) = names.iter().position(|n| *n == name) {
            warnings.push(format!(
                "{}: {here}.variants[{i}].name: \"{name}\" is also variants[{first}]'s; choosing it by name takes variants[{first}]",
                at.0.display()
            ));
        }
        names.push(name);
    }
    names
}

/// Every primitive's mappings, checked against `variants` and `materials` (the counts in the
/// file); `declared`: the root has the extension, which the primitives' depend on. A primitive
/// without the extension has none; on a mesh (not its primitives) the extension is misplaced.
fn mappings(
    at: At,
    doc: &gltf::Document,
    declared: bool,
    variants: usize,
    materials: usize,
    warnings: &mut Vec<String>,
) -> Vec<Vec<PrimitiveVariants>> {
    let mut out = Vec::with_capacity(doc.meshes().len());
    for mesh in doc.meshes() {
        if mesh.extension_value(EXTENSION).is_some() {
            let here = format!("meshes[{}].extensions.{EXTENSION}", mesh.index());
            let message = "belongs on the mesh's primitives; ignored";
            warnings.push(at.warning(&here, message, "UNEXPECTED_EXTENSION_OBJECT"));
        }
        let mut primitives = Vec::with_capacity(mesh.primitives().len());
        for prim in mesh.primitives() {
            let here = format!("meshes[{}].primitives[{}].extensions.{EXTENSION}", mesh.index(), prim.index());
            primitives.push(match prim.extension_value(EXTENSION) {
                None => PrimitiveVariants::default(),
                Some(_) if !declared => {
                    let message = format!("needs extensions.{EXTENSION} (the variants), which the file lacks; ignored");
                    warnings.push(at.warning(&here, message, "UNSATISFIED_DEPENDENCY"));
                    PrimitiveVariants::default()
                }
                Some(ext) => primitive(at, &here, ext, variants, materials, warnings),
            });
        }
        out.push(primitives);
    }
    out
}

/// One primitive's extension object `ext` (at JSON path `here`).
fn primitive(
    at: At,
    here: &str,
    ext: &Value,
    variants: usize,
    materials: usize,
    warnings: &mut Vec<String>,
) -> PrimitiveVariants {
    let mut out = PrimitiveVariants::default();
    let list = match ext.get("mappings") {
        Some(Value::Array(list)) => list,
        Some(_) => {
            warnings.push(at.warning(&format!("{here}.mappings"), "is not an array; ignored", "TYPE_MISMATCH"));
            return out;
        }
        None => {
            warnings.push(at.warning(here, "has no mappings; ignored", "UNDEFINED_PROPERTY"));
            return out;
        }
    };
    if list.is_empty() {
        warnings.push(at.warning(&format!("{here}.mappings"), "is empty", "EMPTY_ENTITY"));
    }
    for (k, mapping) in list.iter().enumerate() {
        let path = format!("{here}.mappings[{k}]");
        let Some((material, listed)) = mapping_of(at, &path, mapping, variants, materials, warnings) else {
            continue;
        };
        for (j, v) in listed.into_iter().enumerate() {
            if let Some(&(_, first)) = out.mappings.iter().find(|(w, _)| *w == v) {
                let message =
                    format!("variant {v} is mapped already (to materials[{first}]); this mapping of it is ignored");
                warnings.push(at.warning(
                    &format!("{path}.variants[{j}]"),
                    message,
                    "KHR_MATERIALS_VARIANTS_NON_UNIQUE_VARIANT",
                ));
            } else {
                out.mappings.push((v, material));
            }
        }
    }
    out
}

/// A mapping's material and its variants (in order, each once), or `None` (with a warning)
/// when it is to be ignored: a missing or out-of-range material, no variants, or a variant
/// index that is not one of the file's.
fn mapping_of(
    at: At,
    path: &str,
    mapping: &Value,
    variants: usize,
    materials: usize,
    warnings: &mut Vec<String>,
) -> Option<(usize, Vec<usize>)> {
    let mut ignore = |field: &str, message: String, code: &str| {
        let here = if field.is_empty() { path.to_string() } else { format!("{path}.{field}") };
        warnings.push(at.warning(&here, format_args!("{message}; the mapping is ignored"), code));
        None
    };
    // An index into a list of `len`, else why not, with the validator's code.
    let index = |v: &Value, len: usize, list: &str| match v.as_u64() {
        None => Err((format!("{v} is not an index"), "TYPE_MISMATCH")),
        Some(i) => match usize::try_from(i).ok().filter(|&i| i < len) {
            Some(i) => Ok(i),
            None => Err((format!("names {list}[{i}], but there are {len}"), "UNRESOLVED_REFERENCE")),
        },
    };
    let material = match mapping.get("material").map(|m| index(m, materials, "materials")) {
        None => return ignore("", "has no material".into(), "UNDEFINED_PROPERTY"),
        Some(Err((message, code))) => return ignore("material", message, code),
        Some(Ok(m)) => m,
    };
    let list = match mapping.get("variants") {
        None => return ignore("", "has no variants".into(), "UNDEFINED_PROPERTY"),
        Some(Value::Array(list)) if list.is_empty() => return ignore("variants", "is empty".into(), "EMPTY_ENTITY"),
        Some(Value::Array(list)) => list,
        Some(_) => return ignore("variants", "is not an array".into(), "TYPE_MISMATCH"),
    };
    let mut listed = Vec::with_capacity(list.len());
    let mut repeated = Vec::new();
    for (j, v) in list.iter().enumerate() {
        match index(v, variants, "variants") {
            Err((message, code)) => return ignore(&format!("variants[{j}]"), message, code),
            Ok(v) if listed.contains(&v) => repeated.push((j, v)),
            Ok(v) => listed.push(v),
        }
    }
    for (j, v) in repeated {
        // The same variant twice in one list changes nothing: kept once.
        let message = format!("variant {v} is listed twice in this mapping; once is kept");
        warnings.push(at.warning(&format!("{path}.variants[{j}]"), message, "ARRAY_DUPLICATE_ELEMENTS"));
    }
    Some((material, listed))
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;
    use std::path::Path;

    /// A document of `materials` materials, one mesh whose primitives carry `mappings` (one
    /// extension object per primitive; `null`: none) and a root extension object `root`.
    fn read(root: Value, mappings: &[Value], materials: usize) -> (GltfVariants, Vec<String>) {
        let primitives: Vec<Value> = mappings
            .iter()
            .map(|m| {
                let mut p = json!({ "attributes": { "POSITION": 0 } });
                if !m.is_null() {
                    p["extensions"] = json!({ EXTENSION: m });
                }
                p
            })
            .collect();
        let mut file = json!({
            "asset": { "version": "2.0" },
            "accessors": [{ "componentType": 5126, "count": 3, "type": "VEC3" }],
            "materials": vec![json!({}); materials],
            "meshes": [{ "primitives": primitives }],
        });
        if !root.is_null() {
            file["extensions"] = json!({ EXTENSION: root });
        }
        let root: gltf::json::Root = serde_json::from_value(file).unwrap();
        let doc = gltf::Document::from_json_without_validation(root);
        let mut warnings = Vec::new();
        let variants = GltfVariants::read(At(Path::new("v.gltf")), &doc, &mut warnings);
        (variants, warnings)
    }

    fn three_variants() -> Value {
        json!({ "variants": [{ "name": "midnight" }, { "name": "beach" }, { "name": "street" }] })
    }

    #[test]
    fn names_and_mappings_are_read_in_file_order() {
        let mapping = json!({ "mappings": [
            { "material": 1, "variants": [0, 2], "name": "dark" },
            { "material": 2, "variants": [1] },
        ] });
        let (v, warnings) = read(three_variants(), &[mapping, Value::Null], 3);
        assert!(warnings.is_empty(), "{warnings:?}");
        assert_eq!(v.names, ["midnight", "beach", "street"]);
        assert_eq!(v.primitive(0, 0).mappings, [(0, 1), (2, 1), (1, 2)]);
        assert_eq!((v.primitive(0, 0).material(1), v.primitive(0, 0).material(2)), (Some(2), Some(1)));
        assert_eq!(v.primitive(0, 1), &PrimitiveVariants::default(), "a primitive without the extension");
        assert_eq!(v.primitive(5, 0), &PrimitiveVariants::default(), "a mesh the file lacks");
        assert_eq!(v.find("street"), Some(2));
        assert_eq!(v.find("Street"), None);
    }

    #[test]
    fn a_file_without_the_extension_has_no_variants_and_no_warnings() {
        let (v, warnings) = read(Value::Null, &[Value::Null], 1);
        assert_eq!(v.names, Vec::<String>::new());
        assert!(warnings.is_empty(), "{warnings:?}");
    }

    #[test]
    fn out_of_range_indices_drop_their_mapping_with_the_validators_code() {
        let mapping = json!({ "mappings": [
            { "material": 7, "variants": [0] },
            { "material": 0, "variants": [1, 3] },
            { "material": 1, "variants": [2] },
        ] });
        let (v, warnings) = read(three_variants(), &[mapping], 2);
        assert_eq!(v.primitive(0, 0).mappings, [(2, 1)], "only the good mapping is kept");
        let path = "meshes[0].primitives[0].extensions.KHR_materials_variants";
        assert_eq!(warnings.len(), 2, "{warnings:?}");
        assert_eq!(
            warnings[0],
            format!("v.gltf: {path}.mappings[0].material: names materials[7], but there are 2; the mapping is ignored (UNRESOLVED_REFERENCE)")
        );
        assert_eq!(
            warnings[1],
            format!("v.gltf: {path}.mappings[1].variants[1]: names variants[3], but there are 3; the mapping is ignored (UNRESOLVED_REFERENCE)")
        );
    }

    #[test]
    fn a_variant_mapped_twice_keeps_its_first_material() {
        let mapping = json!({ "mappings": [
            { "material": 1, "variants": [0, 0] },
            { "material": 2, "variants": [0, 1] },
        ] });
        let (v, warnings) = read(three_variants(), &[mapping], 3);
        assert_eq!(v.primitive(0, 0).mappings, [(0, 1), (1, 2)]);
        assert_eq!(warnings.len(), 2, "{warnings:?}");
        assert!(warnings[0].contains("mappings[0].variants[1]") && warnings[0].ends_with("(ARRAY_DUPLICATE_ELEMENTS)"));
        assert!(
            warnings[1].contains("mappings[1].variants[0]")
                && warnings[1].ends_with("(KHR_MATERIALS_VARIANTS_NON_UNIQUE_VARIANT)"),
            "{}",
            warnings[1]
        );
    }

    #[test]
    fn malformed_objects_are_warnings_never_errors() {
        let cases: Vec<(Value, Value, &str)> = vec![
            (json!({}), Value::Null, "extensions.KHR_materials_variants: has no variants"),
            (json!({ "variants": 3 }), Value::Null, "variants: is not an array"),
            (json!({ "variants": [] }), Value::Null, "variants: is empty; no variants (EMPTY_ENTITY)"),
            (Value::Null, json!({ "mappings": [] }), "needs extensions.KHR_materials_variants (the variants)"),
            (three_variants(), json!({ "mappings": [] }), "mappings: is empty (EMPTY_ENTITY)"),
            (three_variants(), json!({}), "KHR_materials_variants: has no mappings"),
            (three_variants(), json!({ "mappings": {} }), "mappings: is not an array"),
            (three_variants(), json!({ "mappings": [{ "variants": [0] }] }), "mappings[0]: has no material"),
            (three_variants(), json!({ "mappings": [{ "material": 0 }] }), "mappings[0]: has no variants"),
            (three_variants(), json!({ "mappings": [{ "material": 0, "variants": [] }] }), "variants: is empty"),
            (three_variants(), json!({ "mappings": [{ "material": "a", "variants": [0] }] }), "\"a\" is not an index"),
            (three_variants(), json!({ "mappings": [{ "material": 0, "variants": [-1] }] }), "-1 is not an index"),
        ];
        for (root, mapping, expected) in cases {
            let (v, warnings) = read(root.clone(), std::slice::from_ref(&mapping), 1);
            assert!(v.mappings.iter().flatten().all(|p| p.mappings.is_empty()), "{root} {mapping}");
            assert!(
                warnings.len() == 1 && warnings[0].contains(expected),
                "{root} {mapping}: expected one warning with {expected:?}, got {warnings:?}"
            );
        }
    }

    #[test]
    fn a_variant_without_a_name_keeps_its_index() {
        let root = json!({ "variants": [{ "name": "a" }, {}, { "name": "a" }] });
        let (v, warnings) = read(root, &[json!({ "mappings": [{ "material": 0, "variants": [2] }] })], 1);
        assert_eq!(v.names, ["a", "variants[1]", "a"]);
        assert_eq!(v.find("a"), Some(0), "the first of two of a name");
        assert_eq!(v.primitive(0, 0).material(2), Some(0));
        assert_eq!(warnings.len(), 2, "{warnings:?}");
        assert!(warnings[0].contains("variants[1].name: is missing") && warnings[0].ends_with("(UNDEFINED_PROPERTY)"));
        assert!(warnings[1].contains("variants[2].name: \"a\" is also variants[0]'s"));
    }
}
