//! A binary cache of loaded OBJ meshes in `$XDG_CACHE_HOME/piazza/meshes` (else
//! `~/.cache/piazza/meshes`), so a second load skips parsing, normals and tangents.
//!
//! An entry is keyed by the OBJ's canonical path and remembers the size and modification time of
//! the OBJ and of every MTL file its materials came from: any change to them is a miss. An entry
//! that is truncated, corrupt (checksum), of another version or for another file is a miss too,
//! and is rewritten. Writing is best effort (temporary file + rename): a read-only or missing
//! cache folder only means no caching.

use super::material::MaterialDesc;
use super::mesh::{Aabb, MeshData, Submesh, Vertex};
use super::obj::ObjMesh;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::UNIX_EPOCH;

const MAGIC: &[u8; 4] = b"PZMC";
/// Bumped whenever the entry layout or what the loader produces changes.
const VERSION: u32 = 3;

/// A file an entry depends on, with what it looked like when the entry was written.
#[derive(Clone, Debug, PartialEq, Eq, Deserialize, Serialize)]
struct Stamp {
    path: PathBuf,
    size: u64,
    mtime_ns: u128,
}

impl Stamp {
    fn of(path: &Path) -> Option<Stamp> {
        let meta = std::fs::metadata(path).ok()?;
        let mtime_ns = meta.modified().ok()?.duration_since(UNIX_EPOCH).ok()?.as_nanos();
        Some(Stamp { path: path.to_path_buf(), size: meta.len(), mtime_ns })
    }

    fn still_valid(&self) -> bool {
        Stamp::of(&self.path).as_ref() == Some(self)
    }
}

/// Everything but the vertex and index arrays, as JSON.
#[derive(Deserialize, Serialize)]
struct Meta {
    files: Vec<Stamp>,
    name: String,
    submeshes: Vec<(u32, u32, Option<usize>)>,
    aabb: [f32; 6],
    materials: Vec<MaterialDesc>,
    warnings: Vec<String>,
}

/// FNV-1a, 64 bits: enough to name entries (not an adversary).
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
}

/// FNV-1a over 64-bit words (then the tail bytes): catches truncation and flipped bits at memory
/// speed, where the byte-wise form would cost as much as the load it guards.
fn checksum(bytes: &[u8]) -> u64 {
    let words = bytes.chunks_exact(8);
    let tail = words.remainder();
    let h = words.fold(0xcbf2_9ce4_8422_2325u64, |h, w| {
        (h ^ u64::from_le_bytes(w.try_into().unwrap_or([0; 8]))).wrapping_mul(0x0100_0000_01b3)
    });
    tail.iter().fold(h ^ bytes.len() as u64, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
}

pub struct MeshCache {
    dir: PathBuf,
}

impl MeshCache {
    pub fn new(dir: impl Into<PathBuf>) -> MeshCache {
        MeshCache { dir: dir.into() }
    }

    /// The default folder; `None` without `XDG_CACHE_HOME` or `HOME`.
    pub fn default_dir() -> Option<PathBuf> {
        let base = std::env::var_os("XDG_CACHE_HOME")
            .filter(|v| !v.is_empty())
            .map(PathBuf::from)
            .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache")))?;
        Some(base.join("piazza").join("meshes"))
    }

    fn entry_path(&self, obj: &Path) -> PathBuf {
        let canonical = std::fs::canonicalize(obj).unwrap_or_else(|_| obj.to_path_buf());
        self.dir.join(format!("{:016x}.mesh", fnv1a(canonical.to_string_lossy().as_bytes())))
    }

    /// The cached mesh of `obj`, if an entry exists and every file it came from is unchanged.
    pub fn load(&self, obj: &Path) -> Option<ObjMesh> {
        let bytes = std::fs::read(self.entry_path(obj)).ok()?;
        let (body, sum) = bytes.split_at(bytes.len().checked_sub(8)?);
        if checksum(body) != u64::from_le_bytes(sum.try_into().ok()?) || body.get(..4)? != MAGIC {
            return None;
        }
        let mut at: usize = 4;
        let mut take = |n: usize| -> Option<&[u8]> {
            let s = body.get(at..at.checked_add(n)?)?;
            at += n;
            Some(s)
        };
        if u32::from_le_bytes(take(4)?.try_into().ok()?) != VERSION {
            return None;
        }
        let meta_len = u64::from_le_bytes(take(8)?.try_into().ok()?) as usize;
        let meta: Meta = serde_json::from_slice(take(meta_len)?).ok()?;
        let canonical = std::fs::canonicalize(obj).ok()?;
        if meta.files.first().map(|f| &f.path) != Some(&canonical) || !meta.files.iter().all(Stamp::still_valid) {
            return None;
        }
        let vertex_len = u64::from_le_bytes(take(8)?.try_into().ok()?) as usize;
        if vertex_len % std::mem::size_of::<Vertex>() != 0 {
            return None;
        }
        // Copied, not cast: the vertices start at an arbitrary offset of the file's bytes.
        let vertices: Vec<Vertex> = bytemuck::pod_collect_to_vec(take(vertex_len)?);
        let index_len = u64::from_le_bytes(take(8)?.try_into().ok()?) as usize;
        let index_bytes = take(index_len)?;
        if index_len % 4 != 0 {
            return None;
        }
        let indices = index_bytes.chunks_exact(4).map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
        let [a, b, c, d, e, f] = meta.aabb;
        let mesh = MeshData {
            name: meta.name,
            vertices,
            indices,
            submeshes: meta
                .submeshes
                .iter()
                .map(|&(first_index, index_count, material)| Submesh { first_index, index_count, material })
                .collect(),
            aabb: Aabb { min: glam::Vec3::new(a, b, c), max: glam::Vec3::new(d, e, f) },
        };
        Some(ObjMesh { mesh, materials: meta.materials, warnings: meta.warnings })
    }

    /// Writes `loaded` as the entry of `obj`. Best effort: failures are logged, never fatal.
    pub fn store(&self, obj: &Path, loaded: &ObjMesh) {
        if let Err(e) = self.try_store(obj, loaded) {
            log::debug!("mesh cache: not writing {}: {e}", obj.display());
        }
    }

    fn try_store(&self, obj: &Path, loaded: &ObjMesh) -> Result<(), String> {
        let canonical = std::fs::canonicalize(obj).map_err(|e| e.to_string())?;
        let mut files = vec![Stamp::of(&canonical).ok_or("cannot stat the OBJ")?];
        for m in &loaded.materials {
            let source = std::fs::canonicalize(&m.source).unwrap_or_else(|_| m.source.clone());
            if let Some(stamp) = Stamp::of(&source) {
                if !files.contains(&stamp) {
                    files.push(stamp);
                }
            }
        }
        let m = &loaded.mesh;
        let meta = Meta {
            files,
            name: m.name.clone(),
            submeshes: m.submeshes.iter().map(|s| (s.first_index, s.index_count, s.material)).collect(),
            aabb: [m.aabb.min.x, m.aabb.min.y, m.aabb.min.z, m.aabb.max.x, m.aabb.max.y, m.aabb.max.z],
            materials: loaded.materials.clone(),
            warnings: loaded.warnings.clone(),
        };
        let json = serde_json::to_vec(&meta).map_err(|e| e.to_string())?;
        let vertex_bytes: &[u8] = bytemuck::cast_slice(&m.vertices);
        let mut out = Vec::with_capacity(32 + json.len() + vertex_bytes.len() + m.indices.len() * 4);
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&VERSION.to_le_bytes());
        out.extend_from_slice(&(json.len() as u64).to_le_bytes());
        out.extend_from_slice(&json);
        out.extend_from_slice(&(vertex_bytes.len() as u64).to_le_bytes());
        out.extend_from_slice(vertex_bytes);
        out.extend_from_slice(&((m.indices.len() * 4) as u64).to_le_bytes());
        out.extend(m.indices.iter().flat_map(|i| i.to_le_bytes()));
        let sum = checksum(&out);
        out.extend_from_slice(&sum.to_le_bytes());
        std::fs::create_dir_all(&self.dir).map_err(|e| format!("{}: {e}", self.dir.display()))?;
        let path = self.entry_path(obj);
        let tmp = path.with_extension(format!("partial{}", std::process::id()));
        std::fs::write(&tmp, &out).map_err(|e| format!("{}: {e}", tmp.display()))?;
        std::fs::rename(&tmp, &path).map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            format!("{}: {e}", path.display())
        })
    }
}
