//! Texture decoding: PNG, JPEG and TGA expanded to RGBA8, mip chains, fallbacks for bad files.

use piazza::assets::texture::{decode_rgba8, fallback_texture, load_texture};
use piazza::assets::{Assets, MaterialDesc, TextureUsage};
use std::path::Path;

fn encode(format: image::ImageFormat) -> Vec<u8> {
    let img = image::RgbImage::from_fn(8, 4, |x, y| image::Rgb([(x * 30) as u8, (y * 60) as u8, 200]));
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, format).unwrap();
    out.into_inner()
}

#[test]
fn png_jpeg_and_tga_decode_to_rgba8() {
    for format in [image::ImageFormat::Png, image::ImageFormat::Jpeg, image::ImageFormat::Tga] {
        let name = format!("t.{}", format.extensions_str()[0]);
        let (w, h, pixels, grey) = decode_rgba8(&encode(format), Path::new(&name)).unwrap();
        assert_eq!((w, h, pixels.len()), (8, 4, 8 * 4 * 4), "{format:?}");
        assert!(pixels.chunks(4).all(|p| p[3] == 255), "{format:?}: RGB expands with opaque alpha");
        assert!(!grey);
        if format != image::ImageFormat::Jpeg {
            assert_eq!(&pixels[4 * 9..4 * 9 + 3], &[30, 60, 200], "{format:?}: lossless pixel (1, 1)");
        }
    }
}

#[test]
fn loaded_textures_carry_a_full_mip_chain_and_their_colour_space() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/meshes/textures");
    let (colour, _) = load_texture(&dir.join("checker.png"), TextureUsage::Color).unwrap();
    assert!(colour.srgb);
    assert_eq!(colour.mips.iter().map(|m| m.width).collect::<Vec<_>>(), [4, 2, 1]);
    let (data, grey) = load_texture(&dir.join("height.png"), TextureUsage::Data).unwrap();
    assert!(!data.srgb && grey);
}

#[test]
fn a_corrupt_file_is_an_error_and_a_manager_falls_back_with_a_warning() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/meshes/textures");
    let broken = dir.join("broken.png");
    let e = load_texture(&broken, TextureUsage::Color).unwrap_err().to_string();
    assert!(e.starts_with("cannot decode: "), "{e}");
    let mut assets = Assets::new();
    let desc = MaterialDesc::new("m", "x.json");
    let h = assets.load_texture(&broken, TextureUsage::Data, &desc);
    assert_eq!(assets.texture(h).name, "fallback:white");
    assert_eq!(assets.load_texture(&broken, TextureUsage::Data, &desc), h, "a failed file is tried once");
    assert_eq!(assets.warnings().len(), 1);
    assert!(assets.warnings()[0]
        .starts_with(&format!("x.json: material \"m\": cannot load texture {}: cannot decode: ", broken.display())));
}

#[test]
fn fallbacks_are_visible_for_colour_and_neutral_for_data() {
    let c = fallback_texture(TextureUsage::Color);
    assert_eq!(
        (&c.mips[0].data[..4], &c.mips[0].data[8 * 4..8 * 4 + 4]),
        (&[255, 0, 255, 255][..], &[0, 0, 0, 255][..])
    );
    assert_eq!(&fallback_texture(TextureUsage::Normal).mips[0].data[..4], &[128, 128, 255, 255]);
    assert_eq!(&fallback_texture(TextureUsage::Data).mips[0].data[..4], &[255, 255, 255, 255]);
}
