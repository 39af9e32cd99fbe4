//! The program around the renderer: headless rendering to files (and, later, the viewer).

pub mod headless;
pub mod output;
pub mod overrides;
pub mod viewer;
