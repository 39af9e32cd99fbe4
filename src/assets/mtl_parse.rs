//! MTL text to tobj's `Material` records (which [`super::mtl::material_from_mtl`] converts),
//! line by line, reading what tobj 4 reads but refusing with the line: `file:line: key: expected
//! ..., found ...`. A colour of one value is a grey (`Kd 0.5`), as the MTL spec allows; keys it
//! does not know (the PBR extension's `Pr`, `Pm`, `norm`, ...) go to `unknown_param` as in tobj.

use super::obj_parse::LineError;
use tobj::Material;

/// Every material of the MTL `text`, in file order, or the first line that is malformed.
pub fn parse_mtl_text(text: &str) -> Result<Vec<Material>, LineError> {
    let mut materials = Vec::new();
    // Statements before the first `newmtl` belong to no material and are dropped, as in tobj.
    let mut current = Material::default();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        let mut words = line.split_whitespace();
        let Some(key) = words.next() else { continue };
        let rest = line[key.len()..].trim();
        let error = |message: String| (i + 1, format!("{key}: {message}"));
        let texture = || {
            if rest.is_empty() {
                Err(error("expected a file name (after any options), found nothing".into()))
            } else {
                Ok(Some(rest.to_string()))
            }
        };
        match key {
            "newmtl" => {
                if rest.is_empty() {
                    return Err(error("expected a material name, found nothing".into()));
                }
                let done = std::mem::take(&mut current);
                if !done.name.is_empty() {
                    materials.push(done);
                }
                current.name = rest.to_string();
            }
            "Ka" => current.ambient = Some(colour(rest).map_err(error)?),
            "Kd" => current.diffuse = Some(colour(rest).map_err(error)?),
            "Ks" => current.specular = Some(colour(rest).map_err(error)?),
            "Ke" => current.emissive = Some(colour(rest).map_err(error)?),
            "Ns" => current.shininess = Some(scalar(rest).map_err(error)?),
            "Ni" => current.optical_density = Some(scalar(rest).map_err(error)?),
            "d" => current.dissolve = Some(scalar(rest).map_err(error)?),
            "illum" => {
                let word = rest.split_whitespace().next().unwrap_or("");
                let model = word.parse::<u8>().map_err(|_| {
                    error(format!("expected an illumination model number from 0 to 10, found \"{word}\""))
                })?;
                current.illumination_model = Some(model);
            }
            "map_Ka" => current.ambient_texture = texture()?,
            "map_Kd" => current.diffuse_texture = texture()?,
            "map_Ks" => current.specular_texture = texture()?,
            "map_Bump" | "map_bump" | "bump" => current.normal_texture = texture()?,
            "map_Ns" | "map_ns" | "map_NS" => current.shininess_texture = texture()?,
            "map_d" => current.dissolve_texture = texture()?,
            "#" => {}
            _ => {
                current.unknown_param.insert(key.to_string(), rest.to_string());
            }
        }
    }
    if !current.name.is_empty() {
        materials.push(current);
    }
    Ok(materials)
}

fn finite(word: &str) -> Option<f32> {
    word.parse::<f32>().ok().filter(|x| x.is_finite())
}

/// `r g b` (more values are ignored, as tobj does) or one value for a grey.
fn colour(rest: &str) -> Result<[f32; 3], String> {
    let values: Vec<&str> = rest.split_whitespace().collect();
    let parsed: Option<Vec<f32>> = values.iter().take(3).map(|w| finite(w)).collect();
    match (parsed.as_deref(), values.len()) {
        (Some(&[grey]), 1) => Ok([grey; 3]),
        (Some(&[r, g, b]), _) => Ok([r, g, b]),
        _ => Err(format!("expected 3 finite numbers (or 1 for a grey), found \"{rest}\"")),
    }
}

fn scalar(rest: &str) -> Result<f32, String> {
    let word = rest.split_whitespace().next().unwrap_or("");
    finite(word).ok_or_else(|| format!("expected a finite number, found \"{word}\""))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn materials_read_like_tobj_with_greys_and_extension_keys() {
        let m = parse_mtl_text("Kd 9 9 9\nnewmtl a\nKd 0.5\nNs 10\nPr 0.25\nmap_Kd -s 2 2 a b.png\nnewmtl b\nd 0.5\n")
            .unwrap();
        assert_eq!(m.len(), 2);
        assert_eq!((m[0].name.as_str(), m[0].diffuse, m[0].shininess), ("a", Some([0.5; 3]), Some(10.0)));
        assert_eq!(m[0].unknown_param.get("Pr").map(String::as_str), Some("0.25"));
        assert_eq!(m[0].diffuse_texture.as_deref(), Some("-s 2 2 a b.png"));
        assert_eq!((m[1].name.as_str(), m[1].dissolve, m[1].diffuse), ("b", Some(0.5), None));
    }

    #[test]
    fn malformed_lines_are_refused_with_their_line() {
        let err = |t: &str| parse_mtl_text(t).unwrap_err();
        assert_eq!(
            err("newmtl a\n\nKd 1 oops\n"),
            (3, "Kd: expected 3 finite numbers (or 1 for a grey), found \"1 oops\"".into())
        );
        assert_eq!(err("newmtl\n"), (1, "newmtl: expected a material name, found nothing".into()));
        assert_eq!(err("newmtl a\nNs nan\n"), (2, "Ns: expected a finite number, found \"nan\"".into()));
        assert_eq!(
            err("newmtl a\nKd 1 0\n"),
            (2, "Kd: expected 3 finite numbers (or 1 for a grey), found \"1 0\"".into())
        );
        assert_eq!(err("newmtl a\nmap_Kd   \n").1, "map_Kd: expected a file name (after any options), found nothing");
        assert_eq!(
            err("newmtl a\nillum x\n").1,
            "illum: expected an illumination model number from 0 to 10, found \"x\""
        );
    }
}
