//! Hot reload without a file-watching dependency: every few hundred milliseconds, the
//! modification time and size of each watched file under a folder is compared with the last
//! look. The folder is watched rather than the files, because editors save by writing a new file
//! and renaming it over the old one (a new inode a per-file watch loses). A change is reported
//! once the files have stopped changing for one poll (debounced), so a save that writes several
//! files reloads once. The viewer watches the scene's folder and the GLSL folder.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant, SystemTime};

/// How often the folder is looked at: stat-ing a few dozen files costs microseconds.
pub const POLL_INTERVAL: Duration = Duration::from_millis(250);
/// File kinds a scene is made of: scene and material JSON, meshes and their MTL files.
/// Images are left out so screenshots saved next to a scene do not trigger reloads.
pub const SCENE_FILES: &[&str] = &["json", "jsonc", "obj", "mtl"];
/// Shader stages and the headers they include.
pub const SHADER_FILES: &[&str] = &["vert", "frag", "comp", "glsl"];
/// Bounds the walk when a scene sits in a huge folder (a home directory, say).
const MAX_FILES: usize = 4096;
const MAX_DEPTH: usize = 4;

type Snapshot = BTreeMap<PathBuf, (Option<SystemTime>, u64)>;

pub struct Watcher {
    root: PathBuf,
    extensions: &'static [&'static str],
    /// The files as of the last reported change (or the start).
    reported: Snapshot,
    /// The files as of the last poll.
    snapshot: Snapshot,
    next_poll: Instant,
}

impl Watcher {
    /// Watches the files with one of `extensions` in `root` and the folders below it.
    pub fn new(root: &Path, extensions: &'static [&'static str], now: Instant) -> Watcher {
        let root = root.to_path_buf();
        let snapshot = scan(&root, extensions);
        Watcher { root, extensions, reported: snapshot.clone(), snapshot, next_poll: now + POLL_INTERVAL }
    }

    /// Watches the folder holding `scene_file` and the folders below it, for scene files.
    pub fn for_scene(scene_file: &Path, now: Instant) -> Watcher {
        let root = scene_file.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        Watcher::new(root, SCENE_FILES, now)
    }

    /// Takes the files as they are now as seen: what the viewer itself just wrote (the
    /// workbench's saved copy of the scene) is no reason to reload.
    pub fn accept_current(&mut self) {
        self.snapshot = scan(&self.root, self.extensions);
        self.reported = self.snapshot.clone();
    }

    /// How many files are watched.
    pub fn len(&self) -> usize {
        self.snapshot.len()
    }

    pub fn is_empty(&self) -> bool {
        self.snapshot.is_empty()
    }

    pub fn root(&self) -> &Path {
        &self.root
    }

    /// Looks at the files if a poll is due; once a change has settled, the files that were
    /// added, removed or modified since the last report, sorted.
    pub fn poll(&mut self, now: Instant) -> Option<Vec<PathBuf>> {
        if now < self.next_poll {
            return None;
        }
        self.next_poll = now + POLL_INTERVAL;
        let snapshot = scan(&self.root, self.extensions);
        if snapshot != self.snapshot {
            self.snapshot = snapshot;
            return None;
        }
        if self.snapshot == self.reported {
            return None;
        }
        let (old, new) = (&self.reported, &self.snapshot);
        let mut changed: Vec<PathBuf> =
            new.iter().filter(|(p, v)| old.get(*p) != Some(v)).map(|(p, _)| p.clone()).collect();
        changed.extend(old.keys().filter(|p| !new.contains_key(*p)).cloned());
        changed.sort();
        self.reported = self.snapshot.clone();
        Some(changed)
    }
}

fn scan(root: &Path, extensions: &[&str]) -> Snapshot {
    let mut out = Snapshot::new();
    let mut stack = vec![(root.to_path_buf(), 0usize)];
    while let Some((dir, depth)) = stack.pop() {
        // An unreadable folder (removed mid-save, no permission) just watches nothing there.
        let Ok(entries) = std::fs::read_dir(&dir) else { continue };
        for entry in entries.flatten() {
            if out.len() >= MAX_FILES {
                return out;
            }
            let path = entry.path();
            let hidden = entry.file_name().to_string_lossy().starts_with('.');
            let Ok(meta) = entry.metadata() else { continue };
            if hidden {
                continue; // editors' swap and temporary files
            }
            if meta.is_dir() {
                if depth < MAX_DEPTH {
                    stack.push((path, depth + 1));
                }
            } else if path.extension().is_some_and(|e| extensions.iter().any(|w| e.eq_ignore_ascii_case(w))) {
                out.insert(path, (meta.modified().ok(), meta.len()));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_replaced_file_is_reported_once_after_it_settles_and_images_are_ignored() {
        let dir = std::env::temp_dir().join(format!("piazza-watch-test-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("materials")).unwrap();
        let scene = dir.join("s.jsonc");
        std::fs::write(&scene, "{}").unwrap();
        std::fs::write(dir.join("materials/m.json"), "{}").unwrap();
        let t0 = Instant::now();
        let mut watcher = Watcher::for_scene(&scene, t0);
        assert_eq!(watcher.len(), 2);
        let mut t = t0;
        let mut tick = |w: &mut Watcher| {
            t += POLL_INTERVAL;
            w.poll(t)
        };
        assert_eq!(tick(&mut watcher), None, "nothing changed");
        std::fs::write(dir.join("shot.png"), "not watched").unwrap();
        assert_eq!(tick(&mut watcher), None, "images are not watched");
        // An editor's save: write a temporary file, rename it over the material.
        std::fs::write(dir.join("materials/.m.json.tmp"), "{ \"albedo\": [1, 0, 0] }").unwrap();
        std::fs::rename(dir.join("materials/.m.json.tmp"), dir.join("materials/m.json")).unwrap();
        assert_eq!(tick(&mut watcher), None, "the first poll sees the change and waits for it to settle");
        let changed = tick(&mut watcher);
        assert_eq!(changed, Some(vec![dir.join("materials/m.json")]), "reported once it has not changed for a poll");
        assert_eq!(tick(&mut watcher), None, "and only once");
        // A new file and a removed one are changes too.
        std::fs::write(dir.join("extra.json"), "{}").unwrap();
        std::fs::remove_file(dir.join("materials/m.json")).unwrap();
        tick(&mut watcher);
        let changed = tick(&mut watcher);
        assert_eq!(changed, Some(vec![dir.join("extra.json"), dir.join("materials/m.json")]));
        assert_eq!(watcher.poll(t), None, "polls come no faster than the interval");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
