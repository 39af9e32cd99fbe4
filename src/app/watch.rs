//! Hot reload: file events under a folder (inotify through `notify`), debounced by
//! `notify-debouncer-full`. The folder is watched rather than the files, because editors save
//! by writing a new file and renaming it over the old one (a new inode that a per-file watch
//! loses); the full debouncer stitches such a rename into one change of the target path. A
//! change is reported once the folder has been quiet for [`SETTLE`], so a save that writes
//! several files reloads once. Where native events are unavailable (inotify's watch limit
//! reached, a file system without events), notify's poll watcher takes over, with a warning.
//! The viewer watches the scene's folder and the GLSL folder.

use notify_debouncer_full::notify::{self, EventKind, PollWatcher, RecommendedWatcher, RecursiveMode};
use notify_debouncer_full::{new_debouncer_opt, DebounceEventResult, Debouncer, RecommendedCache};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{channel, Receiver};
use std::time::Duration;
#[cfg(test)]
use std::time::Instant;

/// How long the folder must be quiet before a change is reported.
pub const SETTLE: Duration = Duration::from_millis(250);
/// File kinds a scene is made of: scene and material JSON, meshes and their MTL files.
/// Images are left out so screenshots saved next to a scene do not trigger reloads.
pub const SCENE_FILES: &[&str] = &["json", "jsonc", "obj", "mtl"];
/// Shader stages and the headers they include.
pub const SHADER_FILES: &[&str] = &["vert", "frag", "comp", "glsl"];
/// Folders deeper than this below the root are not reported (a scene in a huge tree).
const MAX_DEPTH: usize = 4;

/// The debouncer in use: native events, or polling where those could not be had. Held only to
/// be dropped: dropping a debouncer stops its thread and the watch.
#[allow(dead_code)]
enum Backend {
    Native(Debouncer<RecommendedWatcher, RecommendedCache>),
    Poll(Debouncer<PollWatcher, RecommendedCache>),
    /// Neither could watch the folder (it does not exist, say): nothing is ever reported.
    None,
}

pub struct Watcher {
    root: PathBuf,
    extensions: &'static [&'static str],
    events: Receiver<DebounceEventResult>,
    /// Files watched when the watcher started (for the viewer's start-up line).
    files_at_start: usize,
    /// Files whose changes are not reported ([`Watcher::ignore`]).
    ignored: Vec<PathBuf>,
    _backend: Backend,
}

impl Watcher {
    /// Watches the files with one of `extensions` in `root` and the folders below it.
    pub fn new(root: &Path, extensions: &'static [&'static str]) -> Watcher {
        let root = root.to_path_buf();
        let (sender, events) = channel();
        let native = new_debouncer_opt::<_, RecommendedWatcher, _>(
            SETTLE,
            None,
            sender.clone(),
            RecommendedCache::new(),
            notify::Config::default(),
        )
        .and_then(|mut d| d.watch(&root, RecursiveMode::Recursive).map(|()| d));
        let backend = match native {
            Ok(d) => Backend::Native(d),
            Err(e) => {
                log::warn!("{}: no file events ({e}); polling for changes instead", root.display());
                let config = notify::Config::default().with_poll_interval(SETTLE);
                match new_debouncer_opt::<_, PollWatcher, _>(SETTLE, None, sender, RecommendedCache::new(), config)
                    .and_then(|mut d| d.watch(&root, RecursiveMode::Recursive).map(|()| d))
                {
                    Ok(d) => Backend::Poll(d),
                    Err(e) => {
                        log::warn!("{}: cannot watch for changes: {e}", root.display());
                        Backend::None
                    }
                }
            }
        };
        let files_at_start = count_files(&root, extensions);
        Watcher { root, extensions, events, files_at_start, ignored: Vec::new(), _backend: backend }
    }

    /// Watches the folder holding `scene_file` and the folders below it, for scene files.
    pub fn for_scene(scene_file: &Path) -> Watcher {
        let root = scene_file.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        Watcher::new(root, SCENE_FILES)
    }

    /// Reports no change of `path` from now on: a file the viewer itself wrote (the
    /// workbench's saved copy of the scene) is no reason to reload.
    pub fn ignore(&mut self, path: PathBuf) {
        self.ignored.push(path);
    }

    /// How many watched files the folder held when watching began.
    pub fn len(&self) -> usize {
        self.files_at_start
    }

    pub fn is_empty(&self) -> bool {
        self.files_at_start == 0
    }

    pub fn root(&self) -> &Path {
        &self.root
    }

    /// The watched files that were created, modified or removed since the last call, once the
    /// change has settled, sorted; `None` when there are none.
    pub fn poll(&mut self) -> Option<Vec<PathBuf>> {
        let mut changed = Vec::new();
        for result in self.events.try_iter() {
            match result {
                Ok(events) => {
                    for event in events.iter().filter(|e| !matches!(e.event.kind, EventKind::Access(_))) {
                        changed.extend(event.event.paths.iter().filter(|p| self.watches(p)).cloned());
                    }
                }
                Err(errors) => {
                    for e in errors {
                        log::warn!("{}: watching for changes: {e}", self.root.display());
                    }
                }
            }
        }
        changed.retain(|p| !self.ignored.contains(p));
        changed.sort();
        changed.dedup();
        (!changed.is_empty()).then_some(changed)
    }

    /// Whether `path` is a file this watcher reports: a watched kind, not hidden (editors' swap
    /// and temporary files start with a dot), at most [`MAX_DEPTH`] folders below the root.
    fn watches(&self, path: &Path) -> bool {
        let Ok(relative) = path.strip_prefix(&self.root) else { return false };
        let parts: Vec<_> = relative.components().collect();
        let hidden = parts.iter().any(|c| c.as_os_str().to_string_lossy().starts_with('.'));
        let kind = path.extension().is_some_and(|e| self.extensions.iter().any(|w| e.eq_ignore_ascii_case(w)));
        kind && !hidden && parts.len() <= MAX_DEPTH + 1
    }
}

/// The watched files under `root` now (bounded, for a start-up message only).
fn count_files(root: &Path, extensions: &[&str]) -> usize {
    let mut count = 0;
    let mut stack = vec![(root.to_path_buf(), 0usize)];
    while let Some((dir, depth)) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&dir) else { continue };
        for entry in entries.flatten() {
            let path = entry.path();
            if entry.file_name().to_string_lossy().starts_with('.') {
                continue;
            }
            match entry.file_type() {
                Ok(t) if t.is_dir() && depth < MAX_DEPTH => stack.push((path, depth + 1)),
                Ok(t) if t.is_file() => {
                    count += usize::from(
                        path.extension().is_some_and(|e| extensions.iter().any(|w| e.eq_ignore_ascii_case(w))),
                    )
                }
                _ => {}
            }
        }
    }
    count
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Polls until something is reported or `limit` passes.
    fn wait_for_change(watcher: &mut Watcher, limit: Duration) -> Option<Vec<PathBuf>> {
        let start = Instant::now();
        while start.elapsed() < limit {
            if let Some(changed) = watcher.poll() {
                return Some(changed);
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        None
    }

    #[test]
    fn a_replaced_file_is_reported_once_after_it_settles_and_images_are_ignored() {
        let dir = std::env::temp_dir().join(format!("piazza-watch-test-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("materials")).unwrap();
        let scene = dir.join("s.jsonc");
        std::fs::write(&scene, "{}").unwrap();
        std::fs::write(dir.join("materials/m.json"), "{}").unwrap();
        let mut watcher = Watcher::for_scene(&scene);
        assert_eq!(watcher.len(), 2);
        assert_eq!(wait_for_change(&mut watcher, 3 * SETTLE), None, "nothing changed");
        std::fs::write(dir.join("shot.png"), "not watched").unwrap();
        assert_eq!(wait_for_change(&mut watcher, 3 * SETTLE), None, "images are not watched");
        // An editor's save: write a temporary file, rename it over the material.
        std::fs::write(dir.join("materials/.m.json.tmp"), "{ \"albedo\": [1, 0, 0] }").unwrap();
        std::fs::rename(dir.join("materials/.m.json.tmp"), dir.join("materials/m.json")).unwrap();
        assert_eq!(watcher.poll(), None, "not reported before it settles");
        let changed = wait_for_change(&mut watcher, Duration::from_secs(5));
        assert_eq!(changed, Some(vec![dir.join("materials/m.json")]), "reported once it has settled");
        assert_eq!(wait_for_change(&mut watcher, 3 * SETTLE), None, "and only once");
        // A new file and a removed one are changes too, reported together.
        std::fs::write(dir.join("extra.json"), "{}").unwrap();
        std::fs::remove_file(dir.join("materials/m.json")).unwrap();
        let mut changed = wait_for_change(&mut watcher, Duration::from_secs(5)).unwrap_or_default();
        if changed.len() < 2 {
            changed.extend(wait_for_change(&mut watcher, 3 * SETTLE).unwrap_or_default());
            changed.sort();
        }
        assert_eq!(changed, vec![dir.join("extra.json"), dir.join("materials/m.json")]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
