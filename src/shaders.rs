//! SPIR-V of every shader under `glsl/`, compiled by build.rs: `glsl/post/tonemap.frag` is
//! `POST_TONEMAP_FRAG`.

pub use crate::vk::shader::Spirv;

include!(concat!(env!("OUT_DIR"), "/shaders.rs"));
