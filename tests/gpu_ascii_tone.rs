//! The ASCII effect keeps the frame's tone (#35), measured on pixels against the same frame
//! rendered without the effect: the mean luminance of 32x32-pixel blocks in linear light, on
//! the demo and the shipped scenes at the effect's defaults; two colours per cell, edge glyphs
//! included; and a slow gradient drawn as a shifting mix of glyphs, not as bands of one glyph.

use glam::{Mat4, Vec3};
use piazza::app::headless::{render_headless, HeadlessDesc};
use piazza::assets::builtin_mesh;
use piazza::assets::font::{self, Cell, GLYPH_COUNT};
use piazza::render::scene_input::Shader;
use piazza::render::{CameraView, DrawObject, Light, Material, Pixels, RenderScene, Renderer};
use piazza::scene::camera::Projection;
use piazza::scene::environment::AsciiSettings;
use piazza::scene::{PostEffect, TonemapOperator};
use piazza::testing::pixels::{luminance, LinearImage};
use piazza::testing::GpuTest;
use piazza::vk::VkResult;
use std::path::Path;

const BLOCK: u32 = 32;
const CELL: u32 = 8;

/// How the block means of `ascii` compare with those of `reference`: the share within 10%
/// (0.01 absolute where a block is darker than 0.1), and the worst relative error.
#[derive(Debug)]
struct Tone {
    within: f32,
    worst: f32,
}

fn tone(reference: &LinearImage, ascii: &LinearImage) -> Tone {
    let (mut within, mut worst, mut blocks) = (0, 0.0f32, 0usize);
    for by in 0..reference.height / BLOCK {
        for bx in 0..reference.width / BLOCK {
            let mean = |img: &LinearImage| luminance(img.patch_mean(bx * BLOCK, by * BLOCK, BLOCK, BLOCK));
            let (r, a) = (mean(reference), mean(ascii));
            let error = (a - r).abs();
            within += (error <= (0.1 * r).max(0.01)) as usize;
            // Relative, with the same floor: a block of 0.004 drawn as 0.008 is not off by 100%.
            worst = worst.max(error / r.max(0.1));
            blocks += 1;
        }
    }
    Tone { within: within as f32 / blocks as f32, worst }
}

fn rgb(p: &Pixels, x: u32, y: u32) -> [u8; 3] {
    let i = ((y * p.width + x) * 4) as usize;
    [p.bytes[i], p.bytes[i + 1], p.bytes[i + 2]]
}

/// The distinct colours of the cell at (`cx`, `cy`), in order of first appearance.
fn cell_colours(p: &Pixels, cx: u32, cy: u32) -> Vec<[u8; 3]> {
    let mut colours = Vec::new();
    for y in cy * CELL..(cy + 1) * CELL {
        for x in cx * CELL..(cx + 1) * CELL {
            let c = rgb(p, x, y);
            if !colours.contains(&c) {
                colours.push(c);
            }
        }
    }
    colours
}

/// The glyph a two-colour cell shows, read either way round (`ink` the pixels of one colour
/// or of the other), if one matches.
fn cell_glyph(p: &Pixels, cx: u32, cy: u32, one: [u8; 3]) -> Option<usize> {
    let is = |x: u32, y: u32| rgb(p, cx * CELL + x, cy * CELL + y) == one;
    (0..GLYPH_COUNT).find(|&g| {
        let same = (0..CELL).all(|y| (0..CELL).all(|x| font::ink(g, Cell::Px8, x, y) == is(x, y)));
        let inverse = (0..CELL).all(|y| (0..CELL).all(|x| font::ink(g, Cell::Px8, x, y) != is(x, y)));
        same || inverse
    })
}

/// Every full cell of `p` is at most two colours; returns how many cells show an edge glyph
/// (in two colours).
fn assert_two_colours_per_cell(name: &str, p: &Pixels) -> usize {
    let mut edges = 0;
    for cy in 0..p.height / CELL {
        for cx in 0..p.width / CELL {
            let colours = cell_colours(p, cx, cy);
            assert!(colours.len() <= 2, "{name}: cell ({cx}, {cy}) holds {} colours: {colours:?}", colours.len());
            if colours.len() == 2 {
                let glyph = cell_glyph(p, cx, cy, colours[0]);
                assert!(glyph.is_some(), "{name}: cell ({cx}, {cy}) is two colours but no glyph");
                edges += glyph.is_some_and(|g| font::EDGE_GLYPHS.contains(&g)) as usize;
            }
        }
    }
    edges
}

fn headless(scene: &str, time: f64, post: Vec<PostEffect>) -> Pixels {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes").join(scene);
    let desc = HeadlessDesc {
        time,
        overrides: piazza::app::overrides::Overrides { post: Some(post), ..Default::default() },
        ..HeadlessDesc::new(path, (640, 360))
    };
    let render = render_headless(&desc).unwrap_or_else(|e| panic!("{scene}: {e:#}"));
    let counts = render.validation.expect("validation was on");
    assert_eq!(counts.errors(), 0, "{scene}: validation errors:\n{}", counts.error_report());
    render.image
}

#[test]
fn the_demo_and_the_shipped_scenes_keep_their_tone_in_two_colours_per_cell() {
    // `piazza render SCENE --post none` against `--post ascii` (the effect at its defaults); the
    // demo at its first frame and at the gallery's (--time 12).
    for (file, time) in [("piazza.jsonc", 0.0), ("piazza.jsonc", 12.0), ("post.jsonc", 0.0), ("ascii.jsonc", 0.0)] {
        let reference = headless(file, time, vec![]);
        let ascii = headless(file, time, vec![PostEffect::Ascii(AsciiSettings::default())]);
        let scene = format!("{file} at {time} s");
        let t = tone(&LinearImage::from(&reference), &LinearImage::from(&ascii));
        assert!(t.within >= 0.95, "{scene}: {:.1}% of blocks keep their tone to 10%: {t:?}", t.within * 100.0);
        assert!(t.worst <= 0.25, "{scene}: a block is off by {:.0}%: {t:?}", t.worst * 100.0);
        let edges = assert_two_colours_per_cell(&scene, &ascii);
        assert!(edges >= 20, "{scene}: only {edges} edge cells, too few to say edge glyphs keep two colours");
    }
}

fn object(r: &mut Renderer, mesh: &str, world: Mat4, m: &Material) -> VkResult<DrawObject> {
    let mesh = r.add_mesh(&builtin_mesh(mesh).unwrap())?;
    let material = r.add_material("test", m)?;
    Ok(DrawObject { mesh, world, material, index_range: None, cast_shadows: true })
}

fn unlit(color: Vec3) -> Material {
    let mut m = Material::plain(color, 1.0, 0.0);
    m.shader = Shader::Unlit;
    m
}

#[test]
fn a_lit_box_keeps_its_tone_and_every_cell_two_colours() {
    let gpu = GpuTest::new();
    let scene = |r: &mut Renderer, post: Vec<PostEffect>| -> VkResult<RenderScene> {
        let grey = Material::plain(Vec3::new(0.8, 0.6, 0.4), 0.9, 0.0);
        let floor = object(r, "plane", Mat4::from_scale(Vec3::splat(20.0)), &grey)?;
        let cube = object(r, "cube", Mat4::from_translation(Vec3::new(0.0, 0.5, 0.0)), &grey)?;
        Ok(RenderScene {
            camera: CameraView::look_at(Vec3::new(1.2, 1.6, 3.0), Vec3::new(0.0, 0.3, 0.0), 50.0),
            objects: vec![floor, cube],
            lights: vec![Light::directional(Vec3::new(-0.4, -1.0, -0.6), Vec3::ONE, 3.0)],
            ambient: Vec3::splat(0.2),
            sky_color: Vec3::new(0.3, 0.4, 0.7),
            post,
            tonemap: TonemapOperator::None,
            ..RenderScene::default()
        })
    };
    let reference = gpu.render(320, 256, |r| scene(r, vec![])).linear("output");
    let mut frame = gpu.render(320, 256, |r| scene(r, vec![PostEffect::Ascii(AsciiSettings::default())]));
    let ascii = frame.pixels("output");
    let t = tone(&reference, &LinearImage::from(&ascii));
    assert!(t.within >= 0.95 && t.worst <= 0.25, "{t:?}");
    let edges = assert_two_colours_per_cell("a lit box", &ascii);
    assert!(edges >= 10, "only {edges} edge cells on a box's silhouette");
}

#[test]
fn a_slow_gradient_shifts_its_mix_of_glyphs_instead_of_drawing_bands() {
    let gpu = GpuTest::new();
    // 160 unlit strips, 4 px each, grey luminance rising 0.20 to 0.26 left to right: across
    // the 80 cell columns the cell's ink crosses about three glyphs of the fill ramp. With the
    // nearest glyph alone each would hold a band of identical cells ~20 columns wide.
    let (width, height, strips) = (640u32, 128u32, 160);
    let mut frame = gpu.render(width, height, |r| {
        let mut objects = Vec::new();
        let strip = 10.0 / strips as f32;
        for i in 0..strips {
            let y = 0.20 + 0.06 * i as f32 / (strips - 1) as f32;
            let x = -5.0 + (i as f32 + 0.5) * strip;
            let world = Mat4::from_translation(Vec3::new(x, 0.0, 0.0))
                * Mat4::from_rotation_x(90f32.to_radians())
                * Mat4::from_scale(Vec3::new(strip, 1.0, 4.0));
            objects.push(object(r, "plane", world, &unlit(Vec3::splat(y)))?);
        }
        let mut camera = CameraView::look_at(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, 50.0);
        camera.projection = Projection::Orthographic { height: 2.0, near: 0.1, far: 20.0 };
        Ok(RenderScene {
            camera,
            objects,
            post: vec![PostEffect::Ascii(AsciiSettings::default())],
            tonemap: TonemapOperator::None,
            ..RenderScene::default()
        })
    });
    let (p, stored) = (frame.pixels("output"), frame.pixels("ldr_a"));
    let source = LinearImage::from(&stored);
    let (columns, rows) = (width / CELL, height / CELL);
    let cell = |img: &Pixels, cx: u32, cy: u32| -> Vec<[u8; 3]> {
        (0..CELL * CELL).map(|i| rgb(img, cx * CELL + i % CELL, cy * CELL + i / CELL)).collect()
    };
    // A band: consecutive columns whose every cell is the same picture.
    let longest_band = |img: &Pixels| {
        let uniform = |cx: u32| (1..rows).all(|cy| cell(img, cx, cy) == cell(img, cx, 0));
        let (mut run, mut longest) = (0, 0);
        for cx in 0..columns {
            let same = run > 0 && cell(img, cx, 0) == cell(img, cx - 1, 0);
            run = if uniform(cx) && same { run + 1 } else { uniform(cx) as u32 };
            longest = longest.max(run);
        }
        longest
    };
    // The source is stored in 8 bits, so it is flat over a few columns itself; where such a
    // step sits on a ramp glyph's ink, the cells over it are rightly one glyph.
    let (bands, steps) = (longest_band(&p), longest_band(&stored));
    assert!(bands <= steps + 2, "{bands} consecutive columns of identical cells (the source's steps: {steps})");
    // And the mix follows the gradient: every 4 columns (one dither tile) keep the source's tone.
    let out = LinearImage::from(&p);
    let mut tones = Vec::new();
    for gx in 0..columns / 4 {
        let mean = |img: &LinearImage| luminance(img.patch_mean(gx * 4 * CELL, 0, 4 * CELL, height));
        let (r, a) = (mean(&source), mean(&out));
        assert!((a - r).abs() <= 0.05 * r, "columns {}..{}: {a} for a source of {r}", gx * 4, gx * 4 + 4);
        tones.push(a);
    }
    assert!(tones.windows(2).all(|w| w[1] >= w[0] - 0.002), "the tone falls along a rising gradient: {tones:?}");
    assert!(source.at(width - 1, 0).x > source.at(0, 0).x, "the source rises");
}
