//! OBJ text to faces, line by line, with every refusal naming its line: `file:line: keyword:
//! expected ..., found ...`. What it reads is what tobj 4 reads (and what the mesh was built from
//! before this parser replaced it), except where other tools read the file otherwise:
//!
//! - `l` (polylines) and `p` (points) are skipped and counted, never drawn as faces (tobj reads an
//!   `l` of three or more vertices as a face);
//! - an index of 0, one counting back before the first element, or one past the last, is an
//!   error with its line (tobj: `face vertex index out of bounds`, or an overflow);
//! - a position that is not a finite number is an error with its line;
//! - `mtllib` takes several files, and `\ ` escapes a space inside one.
//!
//! Faces are grouped into models as tobj groups them (a new one at `o`/`g` and at a material
//! change), since each model's corners are de-duplicated on their own.

/// A face corner: 0-based position, texcoord and normal indices (`NONE` where absent), as
/// written; positive indices are checked against the file's counts once it is all read
/// (tobj accepts a face before the vertices it names), negative ones when they are met.
pub type Corner = [u32; 3];
pub const NONE: u32 = u32::MAX;

/// One run of faces sharing an object/group and a material.
#[derive(Debug, Default)]
pub struct ModelFaces {
    pub name: String,
    /// Index into the materials loaded so far when `usemtl` was met; `None` for an unknown name.
    pub material: Option<usize>,
    /// Per face: its first corner in `corners`, its corner count and its line (for errors).
    pub faces: Vec<(u32, u32, u32)>,
}

/// Everything the OBJ file says that the mesh is built from.
#[derive(Debug, Default)]
pub struct ObjFaces {
    pub positions: Vec<[f32; 3]>,
    pub texcoords: Vec<[f32; 2]>,
    pub normals: Vec<[f32; 3]>,
    pub corners: Vec<Corner>,
    pub models: Vec<ModelFaces>,
    /// `l` elements, `p` elements and `f` faces of one or two corners, skipped.
    pub skipped_lines: usize,
    pub skipped_points: usize,
    /// The line of the first `vn`/`vt` that is not finite (its faces get generated normals /
    /// no UVs, as before), for one warning each.
    pub non_finite_normal: Option<usize>,
    pub non_finite_texcoord: Option<usize>,
    /// The line of the first texcoord / normal index in a file with no `vt` / `vn` at all: such
    /// indices are ignored, as tobj and tinyobjloader ignore them (exporters write `f 1/1/1`
    /// for files without normals), so the file loads as before, with a warning.
    pub texcoord_indices_without_vt: Option<usize>,
    pub normal_indices_without_vn: Option<usize>,
}

/// A refusal: the 1-based line and what was found against what was expected.
pub type LineError = (usize, String);

/// The caller's side of `mtllib` and `usemtl`: loading libraries (each file named on the line)
/// and looking up material names among what was loaded so far.
pub trait MaterialLibraries {
    fn load(&mut self, files: Vec<String>, line: usize);
    fn find(&self, name: &str) -> Option<usize>;
}

/// Parses `text`; `libraries` is called for every `mtllib` line as it is met.
pub fn parse_obj_text(text: &str, libraries: &mut dyn MaterialLibraries) -> Result<ObjFaces, LineError> {
    let mut obj = ObjFaces::default();
    let mut current = ModelFaces { name: "unnamed_object".into(), ..ModelFaces::default() };
    for (i, line) in text.lines().enumerate() {
        let number = i + 1;
        let mut words = line.split_whitespace();
        let Some(keyword) = words.next() else { continue };
        let rest = || line.trim_start()[keyword.len()..].trim();
        let error = |message: String| (number, format!("{keyword}: {message}"));
        match keyword {
            "v" => {
                let (buffer, count) = first_words(words);
                let values = &buffer[..count.min(buffer.len())];
                let xyz = numbers::<3>(values, "3 numbers (x y z)", true).map_err(error)?;
                let w = match count {
                    3 => 1.0,
                    // `v x y z w`: homogeneous; `v x y z r g b`: a colour (not used).
                    4 => number_at(values, 3, true).map_err(error)?,
                    6 => 1.0,
                    _ => {
                        let found = values.join(" ");
                        return Err(error(format!("expected x y z, x y z w or x y z r g b, found \"{found}\"")));
                    }
                };
                if w == 0.0 {
                    return Err(error("expected a w other than 0 (it divides x y z), found 0".into()));
                }
                obj.positions.push(xyz.map(|c| c / w));
            }
            "vt" => {
                let (buffer, count) = first_words(words.take(2));
                let values = &buffer[..count];
                // One value is a 1-D texture coordinate (v = 0), as tinyobjloader reads it.
                let u = number_at(values, 0, false).map_err(error)?;
                let v = if count > 1 { number_at(values, 1, false).map_err(error)? } else { 0.0 };
                if !(u.is_finite() && v.is_finite()) {
                    obj.non_finite_texcoord.get_or_insert(number);
                }
                obj.texcoords.push([u, v]);
            }
            "vn" => {
                let (buffer, count) = first_words(words.take(3));
                let n = numbers::<3>(&buffer[..count], "3 numbers (x y z)", false).map_err(error)?;
                if !n.iter().all(|c| c.is_finite()) {
                    obj.non_finite_normal.get_or_insert(number);
                }
                obj.normals.push(n);
            }
            "f" => {
                let first = obj.corners.len();
                for word in words {
                    let corner = parse_corner(word, &obj).map_err(error)?;
                    obj.corners.push(corner);
                }
                let count = obj.corners.len() - first;
                if count < 3 {
                    // Faces of one or two corners are points and lines: skipped, as tobj does.
                    obj.corners.truncate(first);
                    *if count == 2 { &mut obj.skipped_lines } else { &mut obj.skipped_points } += 1;
                } else {
                    current.faces.push((first as u32, count as u32, number as u32));
                }
            }
            "l" => obj.skipped_lines += 1,
            "p" => obj.skipped_points += 1,
            "o" | "g" => {
                let name = rest();
                let next = ModelFaces {
                    name: if name.is_empty() { "unnamed_object".into() } else { name.to_string() },
                    material: current.material,
                    faces: Vec::new(),
                };
                finish(&mut obj.models, std::mem::replace(&mut current, next));
            }
            "mtllib" => libraries.load(mtllib_files(rest()), number),
            "usemtl" => {
                let name = rest();
                if name.is_empty() {
                    return Err(error("expected a material name, found nothing".into()));
                }
                let material = libraries.find(name);
                if material != current.material {
                    let next = ModelFaces { name: current.name.clone(), material, faces: Vec::new() };
                    finish(&mut obj.models, std::mem::replace(&mut current, next));
                }
            }
            _ => {}
        }
    }
    finish(&mut obj.models, current);
    check_forward_indices(&mut obj)?;
    Ok(obj)
}

/// The first 7 words of `words` and how many there are in all, without allocating: `v`, `vt`
/// and `vn` lines are most of a file.
fn first_words<'a>(words: impl Iterator<Item = &'a str>) -> ([&'a str; 7], usize) {
    let mut buffer = [""; 7];
    let mut count = 0;
    for word in words {
        if let Some(slot) = buffer.get_mut(count) {
            *slot = word;
        }
        count += 1;
    }
    (buffer, count)
}

/// Keeps a model only when it has faces (an `o` right after another starts nothing new).
fn finish(models: &mut Vec<ModelFaces>, model: ModelFaces) {
    if !model.faces.is_empty() {
        models.push(model);
    }
}

fn number_at(values: &[&str], i: usize, finite: bool) -> Result<f32, String> {
    let Some(word) = values.get(i) else {
        return Err(format!("expected a number, found nothing after \"{}\"", values.join(" ")));
    };
    match word.parse::<f32>() {
        Ok(x) if finite && !x.is_finite() => Err(format!("expected a finite number, found \"{word}\"")),
        Ok(x) => Ok(x),
        Err(_) => Err(format!("expected a number, found \"{word}\"")),
    }
}

fn numbers<const N: usize>(values: &[&str], what: &str, finite: bool) -> Result<[f32; N], String> {
    if values.len() < N {
        return Err(format!("expected {what}, found \"{}\"", values.join(" ")));
    }
    let mut out = [0.0; N];
    for (i, x) in out.iter_mut().enumerate() {
        *x = number_at(values, i, finite)?;
    }
    Ok(out)
}

/// `v`, `v/vt`, `v//vn` or `v/vt/vn`, 1-based or negative (counting back from the last element
/// read so far).
fn parse_corner(word: &str, obj: &ObjFaces) -> Result<Corner, String> {
    let mut corner = [NONE; 3];
    let counts = [obj.positions.len(), obj.texcoords.len(), obj.normals.len()];
    let mut parts = word.split('/');
    for (k, slot) in corner.iter_mut().enumerate() {
        let Some(part) = parts.next() else { break };
        if part.is_empty() && k > 0 {
            continue;
        }
        let index: i64 = part
            .parse()
            .map_err(|_| format!("expected v, v/vt, v//vn or v/vt/vn with whole-number indices, found \"{word}\""))?;
        let (kind, kinds) = KINDS[k];
        *slot = match index {
            0 => {
                return Err(format!(
                    "expected a {kind} index from 1 (or negative, counting back), found 0 in \"{word}\""
                ))
            }
            i if i > 0 && i <= u32::MAX as i64 => (i - 1) as u32,
            i if i < 0 && i.unsigned_abs() <= counts[k] as u64 => (counts[k] as i64 + i) as u32,
            i if i < 0 && counts[k] == 0 => {
                return Err(format!(
                    "expected a {kind} before this line to count back to, found {i} in \"{word}\" with none so far"
                ))
            }
            i if i < 0 => {
                return Err(format!(
                    "expected a {kind} index from -{} (the {kinds} so far), found {i} in \"{word}\"",
                    counts[k]
                ))
            }
            i => return Err(format!("expected a {kind} index up to {}, found {i} in \"{word}\"", u32::MAX)),
        };
    }
    if parts.next().is_some() {
        return Err(format!("expected v, v/vt, v//vn or v/vt/vn, found \"{word}\""));
    }
    Ok(corner)
}

/// The three kinds of index in a face corner, singular and plural.
const KINDS: [(&str, &str); 3] = [("vertex", "vertices"), ("texcoord", "texcoords"), ("normal", "normals")];

/// Positive indices past the last element of their kind, found once the whole file is read.
/// Texcoord and normal indices in a file with none of that kind are noted, not refused.
fn check_forward_indices(obj: &mut ObjFaces) -> Result<(), LineError> {
    let counts = [obj.positions.len(), obj.texcoords.len(), obj.normals.len()];
    let mut without_data = [None; 3];
    for model in &obj.models {
        for &(first, count, line) in &model.faces {
            for corner in &obj.corners[first as usize..(first + count) as usize] {
                for (k, (&index, &available)) in corner.iter().zip(&counts).enumerate() {
                    if index == NONE || (index as usize) < available {
                        continue;
                    }
                    if k > 0 && available == 0 {
                        without_data[k].get_or_insert(line as usize);
                        continue;
                    }
                    let (kind, kinds) = KINDS[k];
                    let message = format!(
                        "f: expected a {kind} index up to {available} (the file's {kinds}), found {}",
                        index as u64 + 1
                    );
                    return Err((line as usize, message));
                }
            }
        }
    }
    obj.texcoord_indices_without_vt = without_data[1];
    obj.normal_indices_without_vn = without_data[2];
    Ok(())
}

/// The files of one `mtllib` line: several, separated by spaces, and `\ ` for a space inside a
/// name (`mtl\ file\ with\ spaces.mtl`). A name without escapes that holds spaces cannot be told
/// from several names: the caller tries the whole line as one file first (see
/// [`MaterialLibraries::load`]'s implementation), so the first entry is the whole line.
pub fn mtllib_files(rest: &str) -> Vec<String> {
    let mut files = Vec::new();
    let mut word = String::new();
    let mut chars = rest.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '\\' if chars.peek().is_some_and(|n| n.is_whitespace()) => word.push(chars.next().unwrap_or(' ')),
            c if c.is_whitespace() => {
                if !word.is_empty() {
                    files.push(std::mem::take(&mut word));
                }
            }
            c => word.push(c),
        }
    }
    if !word.is_empty() {
        files.push(word);
    }
    files
}
