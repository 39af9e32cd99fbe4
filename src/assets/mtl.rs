//! MTL materials to [`MaterialDesc`]: texture options before file names, `\` separators, PBR
//! extension keys (`Pr`, `Pm`, `Ke`, `norm`, `map_Pr`, `map_Pm`, `map_Ke`) that tobj leaves in
//! `unknown_param`, and Blinn-Phong `Ns` mapped to roughness when there is no `Pr`.

use super::material::MaterialDesc;
use glam::{Vec2, Vec3, Vec4};
use std::path::{Path, PathBuf};

/// A texture statement's file and the options that came before it (`-o`, `-s`, `-bm`).
#[derive(Clone, Debug, PartialEq)]
pub struct TextureSpec {
    pub file: String,
    pub offset: Vec2,
    pub scale: Vec2,
    /// `-bm`: set on bump maps, so the texture is a height map.
    pub bump_multiplier: Option<f32>,
}

/// How many arguments each MTL texture option takes (`-o`, `-s`, `-t` take one to three numbers;
/// `-colorspace` is not in the 1995 spec but written by current exporters, with one word).
fn option_arity(name: &str) -> Option<(usize, usize)> {
    Some(match name {
        "o" | "s" | "t" => (1, 3),
        "mm" => (2, 2),
        "blendu" | "blendv" | "boost" | "texres" | "clamp" | "bm" | "imfchan" | "type" | "cc" | "colorspace" => (1, 1),
        _ => return None,
    })
}

/// Splits `-o 0.1 0.2 -s 2 2 dir\a b.png` into its options and the file name (which may hold
/// spaces; `\` separators become `/`). `None` when no file name is left.
pub fn parse_texture_spec(statement: &str) -> Option<TextureSpec> {
    let mut spec = TextureSpec { file: String::new(), offset: Vec2::ZERO, scale: Vec2::ONE, bump_multiplier: None };
    let mut rest = statement.trim();
    while let Some(after_dash) = rest.strip_prefix('-') {
        let (name, tail) = after_dash.split_once(char::is_whitespace).unwrap_or((after_dash, ""));
        let Some((min, max)) = option_arity(name) else { break };
        let mut args = Vec::new();
        let mut tail = tail.trim_start();
        while args.len() < max {
            let (word, next) = tail.split_once(char::is_whitespace).unwrap_or((tail, ""));
            let numeric = word.parse::<f32>().is_ok();
            // Past the minimum, only numbers are arguments: the next word may be the file name.
            if word.is_empty()
                || (args.len() >= min && !numeric)
                || (matches!(name, "o" | "s" | "t" | "mm" | "bm") && !numeric)
            {
                break;
            }
            args.push(word);
            tail = next.trim_start();
        }
        let num = |i: usize| args.get(i).and_then(|a| a.parse::<f32>().ok());
        match name {
            "o" => spec.offset = Vec2::new(num(0).unwrap_or(0.0), num(1).unwrap_or(0.0)),
            "s" => spec.scale = Vec2::new(num(0).unwrap_or(1.0), num(1).unwrap_or(1.0)),
            "bm" => spec.bump_multiplier = num(0),
            _ => {}
        }
        rest = tail;
    }
    let mut file = rest.trim().to_string();
    // Some exporters put options after the name (`bump.jpg -bm 1.5`): cut them off and read them.
    if let Some(cut) = trailing_options_start(&file) {
        let tail = format!("{} x", &file[cut..]);
        file.truncate(cut);
        if let Some(trailing) = parse_texture_spec(&tail) {
            spec.bump_multiplier = trailing.bump_multiplier.or(spec.bump_multiplier);
        }
    }
    let file = file.trim().replace('\\', "/");
    (!file.is_empty()).then_some(TextureSpec { file, ..spec })
}

/// Where options trailing a file name start (the space before a known `-option`), if any.
fn trailing_options_start(file: &str) -> Option<usize> {
    file.match_indices(" -").map(|(i, _)| i).find(|&i| {
        let name = file[i + 2..].split_whitespace().next().unwrap_or("");
        option_arity(name).is_some()
    })
}

/// `Ns` (Blinn-Phong exponent, 0..1000) to perceptual roughness, by matching the lobe widths.
pub fn roughness_from_shininess(ns: f32) -> f32 {
    (2.0 / (ns.max(0.0) + 2.0)).sqrt().clamp(0.0, 1.0)
}

/// What turned into a warning while converting (an option that made no sense, say).
pub type MtlWarnings = Vec<String>;

/// Converts one tobj material; texture paths resolve against `dir` (the MTL file's folder).
pub fn material_from_mtl(m: &tobj::Material, mtl_file: &Path, dir: &Path, warnings: &mut MtlWarnings) -> MaterialDesc {
    let mut d = MaterialDesc::new(m.name.clone(), mtl_file);
    let param = |key: &str| m.unknown_param.get(key).map(String::as_str);
    let float = |key: &str| param(key).and_then(|v| v.trim().parse::<f32>().ok()).filter(|v| v.is_finite());
    let mut tex = |statement: Option<&str>, key: &str| -> Option<(PathBuf, TextureSpec)> {
        let s = statement?;
        match parse_texture_spec(s) {
            Some(spec) => Some((super::paths::resolve(dir, &spec.file), spec)),
            None => {
                warnings.push(format!("{}: material \"{}\": {key} has no file name", mtl_file.display(), m.name));
                None
            }
        }
    };
    if let Some(kd) = m.diffuse {
        d.albedo = Vec4::new(kd[0].max(0.0), kd[1].max(0.0), kd[2].max(0.0), 1.0);
    }
    if let Some((path, spec)) = tex(m.diffuse_texture.as_deref(), "map_Kd") {
        d.albedo_map = Some(path);
        d.uv_scale = spec.scale;
        d.uv_offset = spec.offset;
    }
    // `norm` is unambiguously a normal map; `bump`/`map_Bump` often holds a height map.
    if let Some((path, _)) = tex(param("norm"), "norm") {
        d.normal_map = Some(path);
    } else if let Some((path, spec)) = tex(m.normal_texture.as_deref(), "map_Bump") {
        d.normal_map = Some(path);
        d.normal_map_may_be_height = true;
        if let Some(bm) = spec.bump_multiplier {
            d.normal_scale = bm;
        }
    }
    d.roughness = match (float("Pr"), m.shininess) {
        (Some(pr), _) => pr.clamp(0.0, 1.0),
        (None, Some(ns)) if ns.is_finite() => roughness_from_shininess(ns),
        _ => d.roughness,
    };
    if let Some(pm) = float("Pm") {
        d.metallic = pm.clamp(0.0, 1.0);
    }
    d.roughness_map = tex(param("map_Pr"), "map_Pr").map(|(p, _)| p);
    d.metallic_map = tex(param("map_Pm"), "map_Pm").map(|(p, _)| p);
    if let Some(ke) = m.emissive.filter(|k| k.iter().all(|c| c.is_finite())) {
        d.emissive = Vec3::from(ke).max(Vec3::ZERO);
    }
    if let Some((path, _)) = tex(param("map_Ke"), "map_Ke") {
        d.emissive_map = Some(path);
        if d.emissive == Vec3::ZERO {
            d.emissive = Vec3::ONE; // a map with no factor means "as the map says"
        }
    }
    // Dissolve: a cut-out, the alpha taken from the albedo factor (d) and albedo map's alpha.
    if let Some(dissolve) = m.dissolve.filter(|v| v.is_finite()) {
        d.albedo.w = dissolve.clamp(0.0, 1.0);
        if dissolve < 1.0 {
            d.alpha_cutoff = Some(0.5);
        }
    }
    if tex(m.dissolve_texture.as_deref(), "map_d").is_some() {
        d.alpha_cutoff = Some(0.5);
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn options_before_the_file_name_are_consumed() {
        let s = parse_texture_spec("-o 0.1 -s 2 2 a.png").unwrap();
        assert_eq!(s.file, "a.png");
        assert_eq!(s.offset, Vec2::new(0.1, 0.0));
        assert_eq!(s.scale, Vec2::new(2.0, 2.0));
        let s = parse_texture_spec("-bm 0.5 -clamp on -texres 512 textures\\bump map.tga").unwrap();
        assert_eq!(s.file, "textures/bump map.tga");
        assert_eq!(s.bump_multiplier, Some(0.5));
        assert_eq!(parse_texture_spec("plain.jpg").unwrap().file, "plain.jpg");
        let s = parse_texture_spec("-imfchan r bumpmap2.jpg -bm 1.5").unwrap();
        assert_eq!((s.file.as_str(), s.bump_multiplier), ("bumpmap2.jpg", Some(1.5)));
    }

    #[test]
    fn a_numeric_file_name_after_full_options_is_kept() {
        let s = parse_texture_spec("-s 1 1 1 2.png").unwrap();
        assert_eq!((s.file.as_str(), s.scale), ("2.png", Vec2::ONE));
    }

    #[test]
    fn options_without_a_file_are_none() {
        assert_eq!(parse_texture_spec("-o 1 2"), None);
        assert_eq!(parse_texture_spec("   "), None);
    }

    #[test]
    fn shininess_maps_to_roughness_monotonically() {
        assert!((roughness_from_shininess(0.0) - 1.0).abs() < 1e-6);
        assert!(roughness_from_shininess(1000.0) < 0.05);
        assert!(roughness_from_shininess(10.0) > roughness_from_shininess(100.0));
    }
}
