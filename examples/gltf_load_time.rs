//! Times loading a glTF into the asset manager, split into parse+geometry and texture
//! decode+mips: `cargo run --release --example gltf_load_time -- MODEL.glb`.

use std::time::Instant;

fn main() {
    let Some(path) = std::env::args().nth(1) else {
        eprintln!("usage: gltf_load_time MODEL.gltf|glb");
        std::process::exit(2);
    };
    let path = std::path::PathBuf::from(path);
    let t = Instant::now();
    let model = match piazza::assets::gltf::load_gltf(&path) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    let parse = t.elapsed().as_secs_f64() * 1e3;
    let t = Instant::now();
    let mut decode = 0.0;
    let mut mips = 0.0;
    for tex in &model.textures {
        let bytes = match &tex.image {
            piazza::assets::gltf::ImageSource::Bytes(b) => b.to_vec(),
            piazza::assets::gltf::ImageSource::File(f) => std::fs::read(f).unwrap_or_default(),
            piazza::assets::gltf::ImageSource::Unreadable { .. } => continue,
        };
        let d = Instant::now();
        let Ok((w, h, px, _)) = piazza::assets::texture::decode_rgba8(&bytes, std::path::Path::new(&tex.name)) else {
            continue;
        };
        decode += d.elapsed().as_secs_f64() * 1e3;
        let m = Instant::now();
        let chain = piazza::assets::mips::mip_chain(w, h, 1, px, piazza::assets::TextureUsage::Color);
        mips += m.elapsed().as_secs_f64() * 1e3;
        println!("{}: {w}x{h}, {} levels", tex.name, chain.len());
    }
    let textures = t.elapsed().as_secs_f64() * 1e3;
    let t = Instant::now();
    let mut assets = piazza::assets::Assets::new();
    let _ = assets.load_gltf(&path);
    let manager = t.elapsed().as_secs_f64() * 1e3;
    println!("parse+geometry {parse:.1} ms; textures {textures:.1} ms (decode {decode:.1}, mips {mips:.1}); through the manager {manager:.1} ms");
}
