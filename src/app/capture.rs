//! RenderDoc frame captures through RenderDoc's in-application API (the `renderdoc` crate):
//! `render --capture`, `profile --capture N`, the viewer's F12. RenderDoc is used only where it
//! is already injected (`renderdoccmd capture -w -d . piazza ...`): the crate opens `librenderdoc.so`
//! with RTLD_NOLOAD, so nothing is loaded where RenderDoc is absent and piazza runs as before.

use renderdoc::{InputButton, RenderDoc, V100};
use std::path::PathBuf;

/// Why a capture could not be taken.
#[derive(Debug, thiserror::Error)]
pub enum CaptureError {
    #[error(
        "not running under RenderDoc ({detail}); to capture, launch piazza through it: \
         `renderdoccmd capture -w -d . {command}` (`-d .`: renderdoccmd otherwise starts it in its \
         executable's folder, where relative paths miss; Debian: `apt-get install renderdoccmd`)"
    )]
    NotUnderRenderDoc { command: String, detail: String },
    #[error("RenderDoc wrote no capture of {frame} (its log, under /tmp/RenderDoc, says why)")]
    NothingWritten { frame: String },
}

/// RenderDoc's in-application API, connected.
pub struct FrameCapture {
    api: RenderDoc<V100>,
    /// Captures taken before the one in progress (RenderDoc numbers them from 0).
    taken: u32,
}

impl std::fmt::Debug for FrameCapture {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FrameCapture").field("taken", &self.taken).finish()
    }
}

impl FrameCapture {
    /// The API where RenderDoc is injected into this process; otherwise an error that shows the
    /// command line to launch this very run under RenderDoc.
    pub fn connect() -> Result<FrameCapture, CaptureError> {
        match RenderDoc::<V100>::new() {
            Ok(mut api) => {
                // piazza's F12 begins and ends the capture itself; RenderDoc's own F12 hook
                // would take a second one of the same frame.
                api.set_capture_keys::<InputButton>(&[]);
                let taken = api.get_num_captures();
                Ok(FrameCapture { api, taken })
            }
            Err(e) => Err(CaptureError::NotUnderRenderDoc { command: this_command_line(), detail: e.to_string() }),
        }
    }

    /// Starts capturing: every Vulkan call until [`FrameCapture::end`] goes into the capture.
    /// The wildcard device and window (null, null): piazza has one device, and one window or none.
    pub fn begin(&mut self) {
        self.api.start_frame_capture(std::ptr::null(), std::ptr::null());
    }

    /// Ends the capture begun by [`FrameCapture::begin`] (RenderDoc waits for the GPU and writes
    /// the file) and returns the file's path; `frame` names the frame in the error.
    pub fn end(&mut self, frame: &str) -> Result<PathBuf, CaptureError> {
        self.api.end_frame_capture(std::ptr::null(), std::ptr::null());
        let count = self.api.get_num_captures();
        let written = (count > self.taken).then(|| self.api.get_capture(count - 1)).flatten();
        self.taken = count;
        written.map(|(path, _)| path).ok_or_else(|| CaptureError::NothingWritten { frame: frame.to_string() })
    }
}

/// The viewer's captures: F12 or an input script's `capture` asks, the next frame is captured.
pub struct NextFrameCapture {
    /// RenderDoc's API, or why it is not there (said on each request).
    api: Result<FrameCapture, String>,
    requested: bool,
    capturing: bool,
}

impl NextFrameCapture {
    pub fn new() -> NextFrameCapture {
        let api = FrameCapture::connect().map_err(|e| e.to_string());
        NextFrameCapture { api, requested: false, capturing: false }
    }

    /// Asks for the next frame; not under RenderDoc, says how to launch under it instead.
    pub fn request(&mut self) {
        match &self.api {
            Ok(_) => self.requested = true,
            Err(why) => eprintln!("capture: {why}"),
        }
    }

    /// Before the frame's first Vulkan call: begins the capture if one was asked for.
    pub fn begin_frame(&mut self) {
        if let (true, Ok(api)) = (std::mem::take(&mut self.requested), &mut self.api) {
            api.begin();
            self.capturing = true;
        }
    }

    /// After the frame's present: ends a capture begun for it and prints the file's path.
    pub fn end_frame(&mut self, frame: u64) {
        if let (true, Ok(api)) = (std::mem::take(&mut self.capturing), &mut self.api) {
            match api.end(&format!("frame {frame}")) {
                Ok(path) => println!("capture: wrote {} (frame {frame})", path.display()),
                Err(e) => eprintln!("capture failed: {e}"),
            }
        }
    }
}

impl Default for NextFrameCapture {
    fn default() -> Self {
        NextFrameCapture::new()
    }
}

/// `piazza render scene.jsonc --capture`, as this process was started (the program's file name
/// only, so the line reads as the README's).
fn this_command_line() -> String {
    let mut args = std::env::args();
    let program = args.next().map(PathBuf::from);
    let program =
        program.as_ref().and_then(|p| p.file_name()).map_or("piazza".into(), |n| n.to_string_lossy().into_owned());
    std::iter::once(program).chain(args).collect::<Vec<_>>().join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn without_renderdoc_the_error_says_how_to_launch_under_it() {
        // The test binary is not started by renderdoccmd, so RenderDoc is not injected.
        let err = FrameCapture::connect().unwrap_err().to_string();
        assert!(err.contains("not running under RenderDoc"), "{err}");
        assert!(err.contains("`renderdoccmd capture -w -d . "), "{err}");
    }
}
