//! What the viewer tests share: a private Xvfb display, launching the binary on it, reading its
//! output line by line while it runs, process CPU time from /proc, and image comparison.

use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::mpsc::{channel, Receiver, RecvTimeoutError};
use std::time::{Duration, Instant};

pub struct Xvfb {
    child: Child,
    pub display: String,
}

impl Xvfb {
    /// Starts Xvfb on the first free display from a per-process offset. Tests in one binary
    /// run in parallel, so each thread takes candidates from a shared counter (two threads
    /// trying one number would both see its socket appear); other processes may hold displays
    /// too, which the lock file and Xvfb's own exit tell.
    pub fn start() -> Xvfb {
        static NEXT: AtomicU32 = AtomicU32::new(0);
        let base = 300 + (std::process::id() % 200) * 8;
        for _ in 0..400 {
            let n = base + NEXT.fetch_add(1, Ordering::Relaxed) % 4000;
            if Path::new(&format!("/tmp/.X{n}-lock")).exists() {
                continue;
            }
            let display = format!(":{n}");
            let mut child = Command::new("Xvfb")
                .args([display.as_str(), "-screen", "0", "800x600x24", "-nolisten", "tcp"])
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .spawn()
                .unwrap_or_else(|e| {
                    panic!("the viewer tests need Xvfb (apt-get install xvfb, or scripts/setup.sh): {e}")
                });
            // Xvfb creates its socket when it is ready; it exits at once when the display is taken.
            let socket = format!("/tmp/.X11-unix/X{n}");
            let deadline = Instant::now() + Duration::from_secs(10);
            loop {
                if Path::new(&socket).exists() {
                    // Another process's server may own the socket: ours must still be running.
                    std::thread::sleep(Duration::from_millis(100));
                    if child.try_wait().ok().flatten().is_none() {
                        return Xvfb { child, display };
                    }
                }
                if child.try_wait().ok().flatten().is_some() || Instant::now() > deadline {
                    let _ = child.kill();
                    let _ = child.wait();
                    break;
                }
                std::thread::sleep(Duration::from_millis(20));
            }
        }
        panic!("no free X display for Xvfb");
    }

    /// The whole screen as RGB bytes (through ImageMagick's `import`, which reads X's BGRX).
    pub fn capture(&self, out: &Path) -> image::RgbImage {
        let status = Command::new("import")
            .env("DISPLAY", &self.display)
            .args(["-window", "root"])
            .arg(out)
            .status()
            .unwrap_or_else(|e| panic!("capturing the screen needs ImageMagick's import: {e}"));
        assert!(status.success(), "import failed");
        image::open(out).unwrap().to_rgb8()
    }
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// A fresh folder for one test's files.
pub fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("piazza-viewer-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

pub fn piazza() -> Command {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_piazza"));
    // Pinned so viewer and headless renders rasterise alike (LP_NATIVE_VECTOR_WIDTH: llvmpipe's vector width changes its rounding).
    cmd.env("LP_NATIVE_VECTOR_WIDTH", "256").current_dir(env!("CARGO_MANIFEST_DIR"));
    cmd
}

/// The viewer running on `x` with `args`, its output collected as it arrives.
pub struct Viewer {
    child: Child,
    stdin: Option<ChildStdin>,
    lines: Receiver<String>,
    /// Everything printed so far (stdout and stderr interleaved), for failure messages.
    pub log: Vec<String>,
}

impl Viewer {
    pub fn start(x: &Xvfb, args: &[&str]) -> Viewer {
        Viewer::start_with_env(x, args, &[])
    }

    /// [`Viewer::start`] with extra environment variables (a validation-layer setting, say).
    ///
    /// The viewer's own defaults (TAA, and on lavapipe dynamic resolution) make a frame depend
    /// on the frames before it and on the machine's speed; these tests compare frames with
    /// headless renders, so they ask for the frame as `render` draws it (the scene's own
    /// anti-aliasing, full resolution) unless they name `--aa` themselves.
    pub fn start_with_env(x: &Xvfb, args: &[&str], env: &[(&str, &str)]) -> Viewer {
        let as_rendered: &[&str] = if args.contains(&"--aa") { &[] } else { &["--aa", "scene", "--target-fps", "0"] };
        let mut child = piazza()
            .envs(env.iter().copied())
            .env("DISPLAY", &x.display)
            .env_remove("WAYLAND_DISPLAY")
            .arg("view")
            .args(as_rendered)
            .args(args)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let (tx, lines) = channel();
        let out = child.stdout.take().unwrap();
        let err = child.stderr.take().unwrap();
        let tx2 = tx.clone();
        std::thread::spawn(move || BufReader::new(out).lines().map_while(Result::ok).try_for_each(|l| tx.send(l)));
        std::thread::spawn(move || BufReader::new(err).lines().map_while(Result::ok).try_for_each(|l| tx2.send(l)));
        Viewer { stdin: child.stdin.take(), child, lines, log: Vec::new() }
    }

    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// Sends one input-script line (for `--input-script -`).
    pub fn send(&mut self, line: &str) {
        let stdin = self.stdin.as_mut().expect("stdin already closed");
        writeln!(stdin, "{line}").and_then(|_| stdin.flush()).unwrap();
    }

    /// Waits for a printed line containing `needle`; panics with the log on timeout or exit.
    pub fn wait_for(&mut self, needle: &str, timeout: Duration) -> String {
        let deadline = Instant::now() + timeout;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            match self.lines.recv_timeout(left) {
                Ok(line) => {
                    self.log.push(line.clone());
                    if line.contains(needle) {
                        return line;
                    }
                }
                Err(RecvTimeoutError::Timeout) => {
                    panic!("no line with {needle:?} within {timeout:?}; log:\n{}", self.log())
                }
                Err(RecvTimeoutError::Disconnected) => {
                    panic!("the viewer exited before printing {needle:?}; log:\n{}", self.log())
                }
            }
        }
    }

    pub fn log(&self) -> String {
        self.log.join("\n")
    }

    /// Waits for the process to end; returns the whole log and whether it succeeded.
    pub fn finish(mut self, timeout: Duration) -> (bool, String) {
        drop(self.stdin.take());
        let deadline = Instant::now() + timeout;
        let status = loop {
            if let Some(status) = self.child.try_wait().unwrap() {
                break status;
            }
            if Instant::now() > deadline {
                let _ = self.child.kill();
                panic!("the viewer did not exit within {timeout:?}; log:\n{}", self.log());
            }
            std::thread::sleep(Duration::from_millis(20));
        };
        while let Ok(line) = self.lines.recv_timeout(Duration::from_millis(500)) {
            self.log.push(line);
        }
        (status.success(), self.log())
    }
}

impl Drop for Viewer {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// User plus system CPU seconds a process has used, from /proc/PID/stat.
pub fn cpu_seconds(pid: u32) -> f64 {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).unwrap();
    // The command name (field 2) may hold spaces; the fields after its closing parenthesis
    // start at field 3, so utime and stime (fields 14 and 15) are the 12th and 13th.
    let after = &stat[stat.rfind(')').unwrap() + 2..];
    let fields: Vec<&str> = after.split_whitespace().collect();
    let ticks: f64 = fields[11].parse::<f64>().unwrap() + fields[12].parse::<f64>().unwrap();
    // USER_HZ is 100 on every Linux ABI Rust targets.
    ticks / 100.0
}

/// Renders `scene` headless at `size` (time 0 unless `extra` gives `--time`) through `piazza
/// render` with `extra` arguments, returning the image.
pub fn headless_render(scene: &str, size: (u32, u32), extra: &[&str], out: &Path) -> image::RgbImage {
    let time: &[&str] = if extra.contains(&"--time") { &[] } else { &["--time", "0"] };
    let run = piazza()
        .args(["render", scene, "--validation", "--size", &format!("{}x{}", size.0, size.1)])
        .args(time)
        .args(extra)
        .arg("-o")
        .arg(out)
        .output()
        .unwrap();
    assert!(run.status.success(), "headless render failed:\n{}", String::from_utf8_lossy(&run.stderr));
    image::open(out).unwrap().to_rgb8()
}

/// Per-channel differences of two images of the same size: mean absolute and the share of
/// pixels where any channel differs by more than `threshold`.
pub fn difference(a: &image::RgbImage, b: &image::RgbImage, threshold: u8) -> (f64, f64) {
    assert_eq!(a.dimensions(), b.dimensions(), "sizes differ");
    let (mut sum, mut over) = (0u64, 0usize);
    for (p, q) in a.pixels().zip(b.pixels()) {
        let d: Vec<u8> = (0..3).map(|i| p[i].abs_diff(q[i])).collect();
        sum += d.iter().map(|&v| u64::from(v)).sum::<u64>();
        over += usize::from(d.iter().any(|&v| v > threshold));
    }
    let n = (a.width() * a.height()) as f64;
    (sum as f64 / (n * 3.0), over as f64 / n)
}

pub fn open_rgb(path: &Path) -> image::RgbImage {
    image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).to_rgb8()
}

/// Mean colour of a rectangle.
pub fn mean_rgb(img: &image::RgbImage, x0: u32, y0: u32, w: u32, h: u32) -> [f64; 3] {
    let mut sum = [0f64; 3];
    for y in y0..y0 + h {
        for x in x0..x0 + w {
            let p = img.get_pixel(x, y);
            (0..3).for_each(|i| sum[i] += f64::from(p[i]));
        }
    }
    sum.map(|s| s / f64::from(w * h))
}

/// Replaces `path` the way editors save: a temporary file renamed over it.
pub fn save(path: &std::path::Path, text: &str) {
    let tmp = path.with_extension("saving");
    std::fs::write(&tmp, text).unwrap();
    std::fs::rename(&tmp, path).unwrap();
}
