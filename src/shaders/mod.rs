//! SPIR-V of every shader under `glsl/`, compiled by build.rs: `glsl/post/tonemap.frag` is
//! `POST_TONEMAP_FRAG`, and `ALL` lists them. `compile` is the compiler build.rs uses, `reload`
//! the run-time side of shader hot reload, `interface` what a module asks of its pipeline.

pub mod compile;
pub mod constants;
pub mod interface;
pub mod reload;

pub use crate::vk::shader::Spirv;

include!(concat!(env!("OUT_DIR"), "/shaders.rs"));
