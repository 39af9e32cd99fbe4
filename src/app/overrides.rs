//! Command-line overrides of what a scene file says: `--post`, `--tonemap`, `--no-ssao`,
//! `--debug-view`.

use crate::render::debug::DebugSettings;
use crate::render::RenderScene;
use crate::scene::environment::{
    AsciiSettings, DEFAULT_BLOOM_INTENSITY, DEFAULT_BLOOM_RADIUS, DEFAULT_EDGE_THRESHOLD, DEFAULT_SHARPEN,
};
use crate::scene::{AntiAliasing, PostEffect, TonemapOperator};
use glam::Vec3;

/// What the command line changes about every frame of a scene.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Overrides {
    /// Replaces the scene's post list (`--post none` is the empty list).
    pub post: Option<Vec<PostEffect>>,
    pub tonemap: Option<TonemapOperator>,
    /// `--no-ssao`.
    pub no_ssao: bool,
    /// `--debug-view` (repeatable): replaces the frame's debug settings when any is given.
    pub debug: Option<DebugSettings>,
    /// `--aa taa|fxaa|none`: after `post` (so `--post sharpen --aa fxaa` is sharpen, then FXAA).
    pub anti_aliasing: Option<AntiAliasing>,
}

impl Overrides {
    pub fn apply(&self, frame: &mut RenderScene) {
        if let Some(post) = &self.post {
            frame.post = post.clone();
        }
        if let Some(op) = self.tonemap {
            frame.tonemap = op;
        }
        if self.no_ssao {
            frame.ssao = None;
        }
        if let Some(debug) = &self.debug {
            frame.debug = debug.clone();
        }
        if let Some(aa) = self.anti_aliasing {
            frame.set_anti_aliasing(aa);
        }
    }
}

/// A post list as one command-line value (so clap does not read it as repeated values).
#[derive(Clone, Debug, PartialEq)]
pub struct PostList(pub Vec<PostEffect>);

/// `--post LIST` for clap.
pub fn parse_post_arg(s: &str) -> Result<PostList, String> {
    parse_post_list(s).map(PostList)
}

/// `sharpen,edges,fxaa,bloom` (each effect with its defaults), or `none`.
pub fn parse_post_list(s: &str) -> Result<Vec<PostEffect>, String> {
    if s.trim() == "none" {
        return Ok(Vec::new());
    }
    s.split(',')
        .map(|name| match name.trim() {
            "sharpen" => Ok(PostEffect::Sharpen { strength: DEFAULT_SHARPEN }),
            "edges" => Ok(PostEffect::Edges { threshold: DEFAULT_EDGE_THRESHOLD, color: Vec3::ZERO }),
            "fxaa" => Ok(PostEffect::Fxaa),
            "ascii" => Ok(PostEffect::Ascii(AsciiSettings::default())),
            "bloom" => Ok(PostEffect::Bloom { intensity: DEFAULT_BLOOM_INTENSITY, radius: DEFAULT_BLOOM_RADIUS }),
            other => Err(format!(
                "expected a comma-separated list of sharpen, edges, fxaa, ascii, bloom (or none), found {other:?}"
            )),
        })
        .collect()
}

pub fn parse_tonemap(s: &str) -> Result<TonemapOperator, String> {
    Ok(match s {
        "none" => TonemapOperator::None,
        "reinhard" => TonemapOperator::Reinhard,
        "aces" => TonemapOperator::Aces,
        "agx" => TonemapOperator::Agx,
        "uncharted2" => TonemapOperator::Uncharted2,
        "khronos_neutral" => TonemapOperator::KhronosNeutral,
        "aces_hill" => TonemapOperator::AcesHill,
        "aces_hill_exposure_boost" => TonemapOperator::AcesHillExposureBoost,
        other => {
            return Err(format!(
                "expected one of none, reinhard, aces, agx, uncharted2, khronos_neutral, aces_hill, \
                 aces_hill_exposure_boost, found {other:?}"
            ))
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn post_lists_parse_in_order_and_reject_unknown_effects() {
        assert_eq!(parse_post_list("none"), Ok(vec![]));
        let list = parse_post_list("fxaa, sharpen").unwrap();
        assert_eq!(list[0], PostEffect::Fxaa);
        assert!(matches!(list[1], PostEffect::Sharpen { .. }));
        assert!(parse_post_list("fxaa,glow").unwrap_err().contains("\"glow\""));
        assert!(matches!(parse_post_list("bloom").unwrap()[..], [PostEffect::Bloom { .. }]));
    }

    #[test]
    fn tonemap_names_parse() {
        assert_eq!(parse_tonemap("agx"), Ok(TonemapOperator::Agx));
        assert_eq!(parse_tonemap("aces_hill"), Ok(TonemapOperator::AcesHill));
        assert_eq!(parse_tonemap("aces_hill_exposure_boost"), Ok(TonemapOperator::AcesHillExposureBoost));
        assert!(parse_tonemap("filmic").is_err());
    }

    #[test]
    fn overrides_replace_only_what_they_name() {
        let mut frame = RenderScene { post: vec![PostEffect::Fxaa], ..RenderScene::default() };
        frame.ssao = Some(Default::default());
        Overrides { tonemap: Some(TonemapOperator::Agx), no_ssao: true, ..Overrides::default() }.apply(&mut frame);
        assert_eq!(frame.post, vec![PostEffect::Fxaa]);
        assert_eq!(frame.tonemap, TonemapOperator::Agx);
        assert!(frame.ssao.is_none());
    }
}
