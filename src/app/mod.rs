//! The program around the renderer: headless rendering to files and the viewer (window loop,
//! camera controllers, the key map, screenshots, scene and shader hot reload, input scripts for tests).

pub mod capture;
pub mod clock;
pub mod dynamic_resolution;
pub mod fly;
pub mod headless;
pub mod input;
pub mod keymap;
pub mod orbit;
pub mod output;
pub mod overrides;
pub mod rig;
pub mod scenario;
pub mod screenshot;
pub mod script;
pub mod session;
pub mod shader_watch;
pub mod toggles;
pub mod viewer;
pub mod watch;
pub mod workbench;
