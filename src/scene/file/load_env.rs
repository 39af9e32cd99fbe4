//! Checks and converts the scene-wide sections: environment, tonemap, post chain, settings.

use super::error::{SceneError, Seg};
use super::parse::Source;
use super::raw_env::{RawEnvironment, RawFog, RawPalette, RawPost, RawPostColor, RawSettings, RawTonemap};
use crate::scene::environment::*;
use crate::scene::palette::PALETTE_MAX;

fn key(k: &str) -> Seg {
    Seg::Key(k.to_string())
}

/// `base` followed by `more`.
fn at(base: &[Seg], more: &[&str]) -> Vec<Seg> {
    base.iter().cloned().chain(more.iter().map(|k| key(k))).collect()
}

pub fn environment(src: &Source, raw: Option<&RawEnvironment>) -> Result<Environment, SceneError> {
    let mut env = Environment::default();
    let Some(raw) = raw else { return Ok(env) };
    let dir = src.file.parent().unwrap_or(std::path::Path::new(""));
    env.skybox = raw.skybox.as_ref().map(|s| crate::assets::paths::resolve(dir, s));
    env.map = raw.map.as_ref().map(|s| crate::assets::paths::resolve(dir, s));
    env.intensity = raw.intensity.map_or(env.intensity, |i| i.0);
    env.rotation = raw.rotation.map_or(env.rotation, |r| r.0);
    env.background = raw.background.unwrap_or(env.background);
    env.background_blur = raw.background_blur.map_or(env.background_blur, |b| b.0);
    if let Some(c) = raw.sky_color {
        env.sky_color = c.0;
    }
    if let Some(a) = &raw.ambient {
        env.ambient_color = a.color.map_or(env.ambient_color, |c| c.0);
        env.ambient_intensity = a.intensity.map_or(env.ambient_intensity, |i| i.0);
    }
    env.fog = raw.fog.as_ref().map(|f| fog(src, f)).transpose()?;
    Ok(env)
}

fn fog(src: &Source, f: &RawFog) -> Result<Fog, SceneError> {
    let base = [key("environment"), key("fog")];
    let refuse = |field: &str, mode: &str| src.error_at_key(&at(&base, &[field]), format!("{mode} fog has no {field}"));
    let color = f.color.map_or(glam::Vec3::splat(0.5), |c| c.0);
    let mode = match f.mode {
        FogModeName::Linear => {
            if f.density.is_some() {
                return Err(refuse("density", "linear"));
            }
            let start = f.start.map_or(0.0, |v| v.0);
            let end = f.end.map_or(100.0, |v| v.0);
            if end <= start {
                return Err(
                    src.error_at(&at(&base, &["end"]), format!("expected a number > start ({start}), found {end}"))
                );
            }
            FogMode::Linear { start, end }
        }
        FogModeName::Exponential | FogModeName::ExponentialSquared => {
            let name = if f.mode == FogModeName::Exponential { "exponential" } else { "exponential_squared" };
            for (field, set) in [("start", f.start.is_some()), ("end", f.end.is_some())] {
                if set {
                    return Err(refuse(field, name));
                }
            }
            let density = f.density.map_or(0.02, |v| v.0);
            if f.mode == FogModeName::Exponential {
                FogMode::Exponential { density }
            } else {
                FogMode::ExponentialSquared { density }
            }
        }
    };
    let height = f.height.as_ref().map(|h| HeightFog {
        base: h.base.map_or(0.0, |v| v.0),
        falloff: h.falloff.map_or(0.2, |v| v.0),
        density: h.density.map_or(0.05, |v| v.0),
    });
    Ok(Fog { mode, color, height })
}

pub fn tonemap(raw: Option<&RawTonemap>) -> Tonemap {
    let mut t = Tonemap::default();
    if let Some(r) = raw {
        t.operator = r.operator.unwrap_or(t.operator);
        t.exposure = r.exposure.map_or(t.exposure, |e| e.0);
    }
    t
}

pub fn post(src: &Source, raw: &[RawPost]) -> Result<Vec<PostEffect>, SceneError> {
    let effects: Vec<PostEffect> =
        raw.iter().enumerate().map(|(i, p)| post_effect(src, i, p)).collect::<Result<_, _>>()?;
    // Bloom is one HDR step before tonemapping, not a place in the LDR order: a second one is a mistake.
    let blooms: Vec<usize> =
        raw.iter().enumerate().filter(|(_, p)| p.effect == PostEffectName::Bloom).map(|(i, _)| i).collect();
    if let [first, second, ..] = blooms[..] {
        return Err(src.error_at(
            &[key("post"), Seg::Index(second), key("effect")],
            format!("expected at most one bloom effect (post[{first}] is one already), found a second"),
        ));
    }
    Ok(effects)
}

fn post_effect(src: &Source, i: usize, p: &RawPost) -> Result<PostEffect, SceneError> {
    let base = [key("post"), Seg::Index(i)];
    let (name, allowed): (&str, &[&str]) = match p.effect {
        PostEffectName::Sharpen => ("sharpen", &["strength"]),
        PostEffectName::Edges => ("edges", &["threshold", "color"]),
        PostEffectName::Ascii => ("ascii", &ASCII_FIELDS),
        PostEffectName::Fxaa => ("fxaa", &[]),
        PostEffectName::Bloom => ("bloom", &["intensity", "radius"]),
    };
    let present = [
        ("strength", p.strength.is_some()),
        ("threshold", p.threshold.is_some()),
        ("color", p.color.is_some()),
        ("cell", p.cell.is_some()),
        ("levels", p.levels.is_some()),
        ("exposure", p.exposure.is_some()),
        ("gamma", p.gamma.is_some()),
        ("edge_threshold", p.edge_threshold.is_some()),
        ("mode", p.mode.is_some()),
        ("foreground", p.foreground.is_some()),
        ("background", p.background.is_some()),
        ("depth_fade", p.depth_fade.is_some()),
        ("intensity", p.intensity.is_some()),
        ("radius", p.radius.is_some()),
        ("palette", p.palette.is_some()),
    ];
    if let Some((field, _)) = present.iter().find(|(f, set)| *set && !allowed.contains(f)) {
        let expected = if allowed.is_empty() { "no fields but effect".to_string() } else { allowed.join(", ") };
        return Err(
            src.error_at_key(&at(&base, &[field]), format!("the {name} effect takes {expected}, found {field}"))
        );
    }
    Ok(match p.effect {
        PostEffectName::Sharpen => PostEffect::Sharpen { strength: p.strength.map_or(DEFAULT_SHARPEN, |s| s.0) },
        PostEffectName::Edges => {
            let color = match &p.color {
                None => glam::Vec3::ZERO,
                Some(RawPostColor::Rgb(c)) => c.0,
                Some(RawPostColor::Switch(b)) => {
                    return Err(src.error_at(&at(&base, &["color"]), format!("expected an RGB colour, found {b}")))
                }
            };
            PostEffect::Edges { threshold: p.threshold.map_or(DEFAULT_EDGE_THRESHOLD, |t| t.0), color }
        }
        PostEffectName::Ascii => PostEffect::Ascii(ascii(src, &base, p)?),
        PostEffectName::Fxaa => PostEffect::Fxaa,
        PostEffectName::Bloom => {
            let radius = p.radius.map_or(DEFAULT_BLOOM_RADIUS, |r| r.0);
            if radius > MAX_BLOOM_RADIUS {
                return Err(src.error_at(
                    &at(&base, &["radius"]),
                    format!("expected a radius above 0 and at most {MAX_BLOOM_RADIUS} texels, found {radius}"),
                ));
            }
            PostEffect::Bloom { intensity: p.intensity.map_or(DEFAULT_BLOOM_INTENSITY, |i| i.0), radius }
        }
    })
}

/// The fields the ascii effect takes.
const ASCII_FIELDS: [&str; 10] = [
    "cell",
    "levels",
    "palette",
    "exposure",
    "gamma",
    "edge_threshold",
    "mode",
    "foreground",
    "background",
    "depth_fade",
];

fn ascii(src: &Source, base: &[Seg], p: &RawPost) -> Result<AsciiSettings, SceneError> {
    let mut a = AsciiSettings::default();
    if let Some(cell) = p.cell {
        if !(4..=64).contains(&cell) {
            return Err(src.error_at(&at(base, &["cell"]), format!("expected a cell size from 4 to 64, found {cell}")));
        }
        a.cell = cell;
    }
    if let Some(levels) = p.levels {
        if !(2..=16).contains(&levels) {
            return Err(src.error_at(&at(base, &["levels"]), format!("expected 2 to 16 levels, found {levels}")));
        }
        if p.palette.is_some() {
            return Err(src.error_at_key(&at(base, &["palette"]), "give levels or a palette, not both"));
        }
        a.palette = Palette::Levels(levels);
    }
    if let Some(palette) = &p.palette {
        a.palette = ascii_palette(src, base, palette)?;
    }
    a.exposure = p.exposure.map_or(a.exposure, |e| e.0);
    a.gamma = p.gamma.map_or(a.gamma, |g| g.0);
    a.edge_threshold = p.edge_threshold.map_or(a.edge_threshold, |t| t.0);
    a.mode = p.mode.unwrap_or(a.mode);
    a.foreground = p.foreground.map_or(a.foreground, |c| c.0);
    a.background = p.background.map_or(a.background, |c| c.0);
    if let Some(fade) = p.depth_fade {
        let (start, end) = (fade.0.x, fade.0.y);
        if start < 0.0 || end <= start {
            return Err(src.error_at(
                &at(base, &["depth_fade"]),
                format!("expected [start, end] with 0 <= start < end, found [{start}, {end}]"),
            ));
        }
        a.depth_fade = Some((start, end));
    }
    Ok(a)
}

fn ascii_palette(src: &Source, base: &[Seg], raw: &RawPalette) -> Result<Palette, SceneError> {
    let colors = match raw {
        RawPalette::Named(name) => return Ok(Palette::Named(*name)),
        RawPalette::List(colors) => colors,
    };
    let path = at(base, &["palette"]);
    for (i, c) in colors.iter().enumerate() {
        if c.0.max_element() > 1.0 {
            let mut entry = path.clone();
            entry.push(Seg::Index(i));
            let [r, g, b] = c.0.to_array();
            let message = format!("expected a displayable colour (each channel 0 to 1), found [{r}, {g}, {b}]");
            return Err(src.error_at(&entry, message));
        }
    }
    let list = PaletteList::new(&colors.iter().map(|c| c.0).collect::<Vec<_>>())
        .filter(|_| colors.len() >= 2)
        .ok_or_else(|| src.error_at(&path, format!("expected 2 to {PALETTE_MAX} colours, found {}", colors.len())))?;
    Ok(Palette::List(list))
}

pub fn settings(src: &Source, raw: Option<&RawSettings>) -> Result<Settings, SceneError> {
    let mut s = Settings::default();
    let Some(r) = raw else { return Ok(s) };
    let base = [key("settings")];
    let check = |field: &[&str], v: u32, ok: bool, expected: &str| {
        if ok {
            Ok(v)
        } else {
            Err(src.error_at(&at(&base, field), format!("expected {expected}, found {v}")))
        }
    };
    if let Some(v) = r.shadow_map_size {
        let ok = v.is_power_of_two() && (256..=8192).contains(&v);
        s.shadow_map_size = check(&["shadow_map_size"], v, ok, "a power of two from 256 to 8192")?;
    }
    if let Some(v) = r.cascades {
        s.cascades = check(&["cascades"], v, (1..=4).contains(&v), "1 to 4 cascades")?;
    }
    if let Some(v) = r.shadow_filter {
        s.shadow_filter = check(&["shadow_filter"], v, v <= 4, "a PCF radius from 0 (hard) to 4 texels")?;
    }
    s.shadow_distance = r.shadow_distance.map_or(s.shadow_distance, |d| d.0);
    s.anti_aliasing = r.anti_aliasing.or(s.anti_aliasing);
    if let Some(v) = r.max_anisotropy {
        s.max_anisotropy = check(&["max_anisotropy"], v, (1..=16).contains(&v), "1 to 16")?;
    }
    if let Some(ssao) = &r.ssao {
        s.ssao.enabled = ssao.enabled.unwrap_or(s.ssao.enabled);
        if let Some(v) = ssao.samples {
            s.ssao.samples = check(&["ssao", "samples"], v, (1..=64).contains(&v), "1 to 64 samples")?;
        }
        s.ssao.radius = ssao.radius.map_or(s.ssao.radius, |r| r.0);
        s.ssao.half_res = ssao.half_res.unwrap_or(s.ssao.half_res);
    }
    Ok(s)
}
