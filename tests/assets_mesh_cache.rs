//! The mesh cache: a second load gives the same mesh and materials without parsing; any change
//! to the OBJ or its MTL, and any corrupt entry, is a miss; a cache that cannot be written only
//! means no caching.

use piazza::assets::mesh_cache::MeshCache;
use piazza::assets::{load_obj, Assets};
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("piazza-mesh-cache-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A copy of the generated temple (OBJ + MTL) in `dir`, so the test controls its files.
fn temple(dir: &Path) -> PathBuf {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/meshes");
    for f in ["tempietto.obj", "tempietto.mtl"] {
        std::fs::copy(src.join(f), dir.join(f)).unwrap();
    }
    dir.join("tempietto.obj")
}

/// Waits until the file system would give a rewritten file a different modification time.
fn rewrite(path: &Path, text: &str) {
    std::thread::sleep(std::time::Duration::from_millis(20));
    std::fs::write(path, text).unwrap();
}

#[test]
fn a_stored_mesh_loads_back_identical_with_its_mtl_materials() {
    let dir = scratch("roundtrip");
    let obj = temple(&dir);
    let cache = MeshCache::new(dir.join("cache"));
    assert!(cache.load(&obj).is_none(), "an empty cache misses");
    let parsed = load_obj(&obj).unwrap();
    cache.store(&obj, &parsed);
    let cached = cache.load(&obj).expect("a fresh entry hits");
    assert_eq!(cached.mesh.vertices, parsed.mesh.vertices);
    assert_eq!(cached.mesh.indices, parsed.mesh.indices);
    assert_eq!(cached.mesh.submeshes, parsed.mesh.submeshes);
    assert_eq!(cached.mesh.aabb, parsed.mesh.aabb);
    assert_eq!(cached.materials, parsed.materials);
    assert!(!cached.materials.is_empty(), "the temple's materials come from its MTL");
    assert_eq!(cached.warnings, parsed.warnings);
}

#[test]
fn changing_the_obj_or_its_mtl_is_a_miss() {
    let dir = scratch("stale");
    let obj = temple(&dir);
    let cache = MeshCache::new(dir.join("cache"));
    cache.store(&obj, &load_obj(&obj).unwrap());
    let mtl = dir.join("tempietto.mtl");
    let text = std::fs::read_to_string(&mtl).unwrap();
    rewrite(&mtl, &format!("{text}\n# edited\n"));
    assert!(cache.load(&obj).is_none(), "an edited MTL must not give the old materials");
    cache.store(&obj, &load_obj(&obj).unwrap());
    assert!(cache.load(&obj).is_some());
    let text = std::fs::read_to_string(&obj).unwrap();
    rewrite(&obj, &format!("{text}\n# edited\n"));
    assert!(cache.load(&obj).is_none(), "an edited OBJ must not give the old mesh");
}

#[test]
fn a_corrupt_entry_is_a_miss_and_is_rebuilt() {
    let dir = scratch("corrupt");
    let obj = temple(&dir);
    let cache_dir = dir.join("cache");
    let cache = MeshCache::new(&cache_dir);
    cache.store(&obj, &load_obj(&obj).unwrap());
    let entry = std::fs::read_dir(&cache_dir).unwrap().next().unwrap().unwrap().path();
    let mut bytes = std::fs::read(&entry).unwrap();
    let middle = bytes.len() / 2;
    bytes[middle] ^= 0x55;
    std::fs::write(&entry, &bytes).unwrap();
    assert!(cache.load(&obj).is_none(), "a flipped byte fails the checksum");
    std::fs::write(&entry, &bytes[..100]).unwrap();
    assert!(cache.load(&obj).is_none(), "a truncated entry is a miss");
    // Loading through the asset manager rebuilds it.
    let mut assets = Assets::new().with_mesh_cache(Some(MeshCache::new(&cache_dir)));
    assets.load_obj(&obj).unwrap();
    assert!(cache.load(&obj).is_some(), "the manager rewrote the entry");
}

#[test]
fn an_unwritable_cache_only_means_no_caching() {
    let dir = scratch("unwritable");
    let obj = temple(&dir);
    // A file where the cache folder should be: nothing can be created under it.
    std::fs::write(dir.join("not-a-folder"), b"x").unwrap();
    let cache = MeshCache::new(dir.join("not-a-folder").join("meshes"));
    let mut assets = Assets::new().with_mesh_cache(Some(cache));
    let mesh = assets.load_obj(&obj).expect("the mesh still loads");
    assert!(!assets.mesh(mesh).vertices.is_empty());
}
