//! Textures in CPU memory: decoded (PNG, JPEG, TGA) and expanded to RGBA8, with a full mip chain,
//! tagged sRGB or linear by what they are for. No Vulkan: `upload` turns these into images.

use super::mips::mip_chain;
use std::path::Path;

/// What a texture is sampled for, which decides its colour space and how mips are filtered.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TextureUsage {
    /// Albedo, emissive, skybox: sRGB-encoded, filtered in linear light.
    Color,
    /// Tangent-space normals (+Y green up): linear, mips renormalised.
    Normal,
    /// Roughness, metallic, occlusion: linear (separate maps read the red channel).
    Data,
}

impl TextureUsage {
    /// Whether the GPU should sample it through an sRGB format.
    pub fn is_srgb(self) -> bool {
        self == TextureUsage::Color
    }
}

/// How a texture coordinate outside [0, 1] wraps.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Wrap {
    #[default]
    Repeat,
    MirroredRepeat,
    ClampToEdge,
}

/// How a texture is sampled (glTF's sampler; OBJ and scene textures keep the default: repeat,
/// trilinear).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct SamplerDesc {
    pub wrap_u: Wrap,
    pub wrap_v: Wrap,
    /// Magnification picks the nearest texel instead of filtering.
    pub mag_nearest: bool,
    /// Minification within a level picks the nearest texel.
    pub min_nearest: bool,
    /// Between mip levels: nearest level instead of blending two.
    pub mip_nearest: bool,
    /// Only level 0 is read (glTF's NEAREST and LINEAR minification filters).
    pub no_mipmaps: bool,
}

/// One level of a mip chain: `layers` RGBA8 images of `width` x `height`, one after another.
#[derive(Clone, Debug, PartialEq)]
pub struct MipLevel {
    pub width: u32,
    pub height: u32,
    pub data: Vec<u8>,
}

/// A 2D texture (one layer) or a cube map (six layers: +X, -X, +Y, -Y, +Z, -Z) in RGBA8.
#[derive(Clone, Debug, PartialEq)]
pub struct TextureData {
    /// The file (or `fallback:...` name) it came from, for messages and debug names.
    pub name: String,
    pub width: u32,
    pub height: u32,
    /// 1 for a 2D texture, 6 for a cube map.
    pub layers: u32,
    pub srgb: bool,
    /// Level 0 first, down to 1x1.
    pub mips: Vec<MipLevel>,
    pub sampler: SamplerDesc,
    /// `mips` holds level 0 only and the renderer builds the rest on the GPU (blits), where the
    /// device can; glTF colour and data maps load this way ([`texture_level0_from_bytes`]).
    pub gpu_mips: bool,
}

impl TextureData {
    /// A texture from `layers` RGBA8 images of `width` x `height` in `pixels`, mips built.
    pub fn from_rgba8(
        name: impl Into<String>,
        width: u32,
        height: u32,
        layers: u32,
        pixels: Vec<u8>,
        usage: TextureUsage,
    ) -> TextureData {
        let mips = mip_chain(width, height, layers, pixels, usage);
        TextureData {
            name: name.into(),
            width,
            height,
            layers,
            srgb: usage.is_srgb(),
            mips,
            sampler: SamplerDesc::default(),
            gpu_mips: false,
        }
    }

    pub fn is_cube(&self) -> bool {
        self.layers == 6
    }

    /// Bytes of every level, as the upload will need.
    pub fn byte_size(&self) -> usize {
        self.mips.iter().map(|m| m.data.len()).sum()
    }
}

/// Why a texture could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum TextureError {
    #[error("cannot read: {0}")]
    Io(#[from] std::io::Error),
    #[error("cannot decode: {0}")]
    Decode(#[from] image::ImageError),
    #[error("is empty (0 x 0)")]
    Empty,
    #[error(
        "is {width} x {height}: {} MiB as RGBA8, above the {} MiB a texture may take",
        (*width as u64 * *height as u64 * 4) >> 20,
        MAX_RGBA8_BYTES >> 20
    )]
    TooLarge { width: u32, height: u32 },
}

/// Largest side a texture keeps: bigger images are downscaled to it with a warning. 16384 is
/// lavapipe's and most desktop GPUs' `maxImageDimension2D`; it is checked on the CPU, so a
/// file that loads here loads on every device piazza targets.
pub const MAX_TEXTURE_SIZE: u32 = 16384;

/// Largest side decoded at all (the decoder's 512 MiB allocation limit applies too): bigger files
/// are refused rather than risking a huge allocation.
pub const MAX_DECODED_SIZE: u32 = 4 * MAX_TEXTURE_SIZE;

/// Largest RGBA8 image a texture decodes to: 16384 x 16384, the biggest texture a device piazza
/// targets can hold. Checked from the file's header before decoding, because the decoder's own
/// 512 MiB limit is on the file's pixel format: a greyscale image within it would grow 4x here.
pub const MAX_RGBA8_BYTES: u64 = MAX_TEXTURE_SIZE as u64 * MAX_TEXTURE_SIZE as u64 * 4;

/// Decodes an image file's bytes into RGBA8 pixels (and whether it is a greyscale format). The
/// format comes from the content, or from `path`'s extension for TGA, which has no signature.
pub fn decode_rgba8(bytes: &[u8], path: &Path) -> Result<(u32, u32, Vec<u8>, bool), TextureError> {
    let reader = || -> Result<_, TextureError> {
        let mut reader = image::ImageReader::new(std::io::Cursor::new(bytes)).with_guessed_format()?;
        if reader.format().is_none() {
            if let Ok(format) = image::ImageFormat::from_path(path) {
                reader.set_format(format);
            }
        }
        Ok(reader)
    };
    let (width, height) = reader()?.into_dimensions()?;
    if width as u64 * height as u64 * 4 > MAX_RGBA8_BYTES {
        return Err(TextureError::TooLarge { width, height });
    }
    let mut reader = reader()?;
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_DECODED_SIZE);
    limits.max_image_height = Some(MAX_DECODED_SIZE);
    reader.limits(limits);
    let img = reader.decode()?;
    let grey = !img.color().has_color();
    let rgba = img.into_rgba8();
    let (w, h) = rgba.dimensions();
    if w == 0 || h == 0 {
        return Err(TextureError::Empty);
    }
    Ok((w, h, rgba.into_raw(), grey))
}

/// Loads a 2D texture from a file. Also says whether the image is greyscale (one channel, or all
/// channels equal), which is how an MTL height map passed off as a normal map is spotted.
pub fn load_texture(path: &Path, usage: TextureUsage) -> Result<(TextureData, bool), TextureError> {
    load_texture_noting(path, usage).map(|(t, grey, _)| (t, grey))
}

/// [`load_texture`], also returning a note when the image was larger than
/// [`MAX_TEXTURE_SIZE`] and has been downscaled to fit (for the caller's warning).
pub fn load_texture_noting(
    path: &Path,
    usage: TextureUsage,
) -> Result<(TextureData, bool, Option<String>), TextureError> {
    texture_from_bytes(&std::fs::read(path)?, path, usage)
}

/// [`load_texture_noting`] on a file's bytes already read; `path` names the texture and gives
/// the format of a TGA, as in [`decode_rgba8`].
pub fn texture_from_bytes(
    bytes: &[u8],
    path: &Path,
    usage: TextureUsage,
) -> Result<(TextureData, bool, Option<String>), TextureError> {
    let (w, h, pixels, grey_format) = decode_rgba8(bytes, path)?;
    let (w, h, pixels, note) = match fit_to_max_size(w, h, pixels) {
        Ok(same) => (same.0, same.1, same.2, None),
        Err((nw, nh, smaller)) => {
            let note = format!("is {w} x {h}, above the {MAX_TEXTURE_SIZE} limit per side: downscaled to {nw} x {nh}");
            (nw, nh, smaller, Some(note))
        }
    };
    let grey = grey_format || pixels.chunks_exact(4).all(|p| p[0] == p[1] && p[1] == p[2]);
    Ok((TextureData::from_rgba8(path.display().to_string(), w, h, 1, pixels, usage), grey, note))
}

/// [`texture_from_bytes`] without the CPU mip chain: level 0 only, `gpu_mips` set, for the
/// renderer to build the chain with blits (a box filter; sRGB filtered in linear light by the
/// blit). Normal maps keep the CPU chain, which renormalises.
pub fn texture_level0_from_bytes(
    bytes: &[u8],
    path: &Path,
    usage: TextureUsage,
) -> Result<(TextureData, bool, Option<String>), TextureError> {
    if usage == TextureUsage::Normal {
        return texture_from_bytes(bytes, path, usage);
    }
    let (w, h, pixels, grey_format) = decode_rgba8(bytes, path)?;
    let (w, h, pixels, note) = match fit_to_max_size(w, h, pixels) {
        Ok(same) => (same.0, same.1, same.2, None),
        Err((nw, nh, smaller)) => {
            let note = format!("is {w} x {h}, above the {MAX_TEXTURE_SIZE} limit per side: downscaled to {nw} x {nh}");
            (nw, nh, smaller, Some(note))
        }
    };
    let grey = grey_format || pixels.chunks_exact(4).all(|p| p[0] == p[1] && p[1] == p[2]);
    let texture = TextureData {
        name: path.display().to_string(),
        width: w,
        height: h,
        layers: 1,
        srgb: usage.is_srgb(),
        mips: vec![MipLevel { width: w, height: h, data: pixels }],
        sampler: SamplerDesc::default(),
        gpu_mips: true,
    };
    Ok((texture, grey, note))
}

type Rgba8 = (u32, u32, Vec<u8>);

/// The image as it is when both sides fit [`MAX_TEXTURE_SIZE`] (`Ok`), else downscaled, aspect
/// kept, so the longer side is exactly the limit (`Err`).
fn fit_to_max_size(w: u32, h: u32, pixels: Vec<u8>) -> Result<Rgba8, Rgba8> {
    if w <= MAX_TEXTURE_SIZE && h <= MAX_TEXTURE_SIZE {
        return Ok((w, h, pixels));
    }
    let scale = MAX_TEXTURE_SIZE as f64 / w.max(h) as f64;
    let nw = ((w as f64 * scale).round() as u32).clamp(1, MAX_TEXTURE_SIZE);
    let nh = ((h as f64 * scale).round() as u32).clamp(1, MAX_TEXTURE_SIZE);
    match image::RgbaImage::from_raw(w, h, pixels) {
        Some(img) => {
            let small = image::imageops::resize(&img, nw, nh, image::imageops::FilterType::Triangle);
            Err((nw, nh, small.into_raw()))
        }
        // decode_rgba8 always hands over w * h * 4 bytes; a mismatch gets a flat mid-grey image
        // of the right size rather than a panic.
        None => Err((nw, nh, vec![128; nw as usize * nh as usize * 4])),
    }
}

/// The stand-in for a texture that could not be loaded: loud for colour (a magenta and black
/// checker nobody mistakes for content), neutral for data (a flat normal; roughness, metallic,
/// occlusion as 1.0 so the material's factors apply unchanged).
pub fn fallback_texture(usage: TextureUsage) -> TextureData {
    const SIZE: u32 = 64;
    const CELL: u32 = 8;
    let texel = |x: u32, y: u32| -> [u8; 4] {
        match usage {
            TextureUsage::Color if ((x / CELL) + (y / CELL)) % 2 == 0 => [255, 0, 255, 255],
            TextureUsage::Color => [0, 0, 0, 255],
            TextureUsage::Normal => [128, 128, 255, 255],
            TextureUsage::Data => [255, 255, 255, 255],
        }
    };
    let pixels = (0..SIZE * SIZE).flat_map(|i| texel(i % SIZE, i / SIZE)).collect();
    let name = match usage {
        TextureUsage::Color => "fallback:checker",
        TextureUsage::Normal => "fallback:flat-normal",
        TextureUsage::Data => "fallback:white",
    };
    TextureData::from_rgba8(name, SIZE, SIZE, 1, pixels, usage)
}

/// Cube-map face file stems in layer order (+X, -X, +Y, -Y, +Z, -Z, Vulkan's order).
pub const CUBE_FACES: [&str; 6] = ["px", "nx", "py", "ny", "pz", "nz"];

/// Extensions tried for each cube face, in order.
const FACE_EXTENSIONS: [&str; 5] = ["png", "jpg", "jpeg", "tga", "PNG"];

/// Loads a cube map from a folder holding `px`, `nx`, `py`, `ny`, `pz`, `nz` images (PNG, JPEG
/// or TGA), all square and the same size. Faces are stored as their files are, unflipped.
pub fn load_cube_map(folder: &Path) -> Result<TextureData, String> {
    let mut size = None;
    let mut pixels = Vec::new();
    for face in CUBE_FACES {
        let path = FACE_EXTENSIONS
            .iter()
            .map(|ext| folder.join(format!("{face}.{ext}")))
            .find(|p| p.is_file())
            .ok_or_else(|| format!("no {face}.png, {face}.jpg or {face}.tga in {}", folder.display()))?;
        let bytes = std::fs::read(&path).map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
        let (w, h, face_pixels, _) = decode_rgba8(&bytes, &path).map_err(|e| format!("{}: {e}", path.display()))?;
        if w != h || size.is_some_and(|s| s != w) {
            return Err(format!("{}: faces must be square and the same size, found {w} x {h}", path.display()));
        }
        size = Some(w);
        pixels.extend(face_pixels);
    }
    let s = size.unwrap_or(1);
    Ok(TextureData::from_rgba8(folder.display().to_string(), s, s, 6, pixels, TextureUsage::Color))
}

/// A one-colour cube map (the sky when a skybox is missing), linear RGB converted to sRGB.
pub fn solid_cube_map(name: &str, linear_rgb: [f32; 3]) -> TextureData {
    let px = [srgb_byte(linear_rgb[0]), srgb_byte(linear_rgb[1]), srgb_byte(linear_rgb[2]), 255];
    let pixels = px.iter().copied().cycle().take(4 * 6).collect();
    TextureData::from_rgba8(name, 1, 1, 6, pixels, TextureUsage::Color)
}

fn srgb_byte(linear: f32) -> u8 {
    (super::mips::linear_to_srgb(linear.clamp(0.0, 1.0)) * 255.0 + 0.5) as u8
}
