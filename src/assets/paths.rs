//! Resolving the paths files write: relative to the file that names them, `\` accepted as a
//! separator, and `a/../b` folded lexically so messages show the path a user would write.

use std::path::{Component, Path, PathBuf};

/// `rel` (as written in a scene, material or MTL file) resolved against `base_dir`.
pub fn resolve(base_dir: &Path, rel: &str) -> PathBuf {
    normalize(&base_dir.join(rel.replace('\\', "/")))
}

/// Removes `.` and folds `name/..` without touching the file system (symlinks are the price:
/// loading uses the canonical path as the cache key, so this only shapes messages).
pub fn normalize(path: &Path) -> PathBuf {
    let mut out: Vec<Component> = Vec::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir if matches!(out.last(), Some(Component::Normal(_))) => {
                out.pop();
            }
            // `..` at the root is the root.
            Component::ParentDir if matches!(out.last(), Some(Component::RootDir)) => {}
            other => out.push(other),
        }
    }
    out.iter().collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn folds_parent_components_and_backslashes() {
        assert_eq!(resolve(Path::new("scenes/sub"), "..\\meshes\\a.obj"), PathBuf::from("scenes/meshes/a.obj"));
        assert_eq!(resolve(Path::new("scenes"), "./x/../../../up.png"), PathBuf::from("../up.png"));
        assert_eq!(resolve(Path::new("/a"), "../../b"), PathBuf::from("/b"));
    }
}
