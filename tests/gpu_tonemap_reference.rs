//! Every tonemap operator against its published formula, ported to Rust here (f64) from the
//! papers and reference code, not from piazza's shader: unlit quads of known radiance go through
//! the whole frame (G-buffer, lighting, composite, tonemap, sRGB target), and each display byte
//! read back must equal the reference's within 1 (of 255).

use glam::{Mat4, Quat, Vec3};
use piazza::assets::builtin_mesh;
use piazza::render::scene_input::Shader;
use piazza::render::{CameraView, DrawObject, Material, RenderScene};
use piazza::scene::TonemapOperator;
use piazza::testing::GpuTest;

/// The inputs: 0.18 (middle grey), 1 and 4, each grey and in an orange whose channels differ a
/// lot (so matrices, the min/max channel logic and hue handling all matter).
const LEVELS: [f64; 3] = [0.18, 1.0, 4.0];
const ORANGE: [f64; 3] = [1.0, 0.45, 0.12];

fn inputs() -> Vec<[f64; 3]> {
    let grey = LEVELS.iter().map(|&l| [l; 3]);
    let orange = LEVELS.iter().map(|&l| ORANGE.map(|c| c * l));
    grey.chain(orange).map(|c| c.map(through_f16)).collect()
}

/// The value the G-buffer's half-float emissive target holds for `x` (round to nearest even).
fn through_f16(x: f64) -> f64 {
    let bits = (x as f32).to_bits();
    let rounded = (bits + 0xfff + ((bits >> 13) & 1)) & !0x1fff;
    f64::from(f32::from_bits(rounded))
}

/// `m * v` with `m` written as rows.
fn mul(m: [[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    m.map(|row| row[0] * v[0] + row[1] * v[1] + row[2] * v[2])
}

fn srgb_oetf(c: f64) -> f64 {
    let c = c.clamp(0.0, 1.0);
    if c <= 0.0031308 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// Narkowicz 2015, "ACES Filmic Tone Mapping Curve".
fn aces_narkowicz(x: f64) -> f64 {
    ((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14)).clamp(0.0, 1.0)
}

/// Stephen Hill's RRT + ODT fit (BakingLab ACES.hlsl; docs/references.md gives the rows).
fn aces_hill(c: [f64; 3]) -> [f64; 3] {
    const INPUT: [[f64; 3]; 3] =
        [[0.59719, 0.35458, 0.04823], [0.07600, 0.90834, 0.01566], [0.02840, 0.13383, 0.83777]];
    const OUTPUT: [[f64; 3]; 3] =
        [[1.60475, -0.53108, -0.07367], [-0.10208, 1.10813, -0.00605], [-0.00327, -0.07276, 1.07602]];
    let fit = |v: f64| (v * (v + 0.0245786) - 0.000090537) / (v * (0.983729 * v + 0.4329510) + 0.238081);
    mul(OUTPUT, mul(INPUT, c).map(fit)).map(|x| x.clamp(0.0, 1.0))
}

/// Sobotka's AgX in Wrensch's minimal form ("Minimal AgX Implementation", 2023): inset, log2
/// over [-12.47393, 4.026069] EV, the sixth-order sigmoid fit, outset, then the 2.2 power that
/// turns its display-encoded result back to linear.
fn agx(c: [f64; 3]) -> [f64; 3] {
    const INSET: [[f64; 3]; 3] = [
        [0.842479062253094, 0.0784335999999992, 0.0792237451477643],
        [0.0423282422610123, 0.878468636469772, 0.0791661274605434],
        [0.0423756549057051, 0.0784336, 0.879142973793104],
    ];
    const OUTSET: [[f64; 3]; 3] = [
        [1.19687900512017, -0.0980208811401368, -0.0990297440797205],
        [-0.0528968517574562, 1.15190312990417, -0.0989611768448433],
        [-0.0529716355144438, -0.0980434501171241, 1.15107367264116],
    ];
    let (min_ev, max_ev) = (-12.47393, 4.026069);
    let sigmoid = |x: f64| {
        15.5 * x.powi(6) - 40.14 * x.powi(5) + 31.96 * x.powi(4) - 6.868 * x.powi(3) + 0.4298 * x * x + 0.1191 * x
            - 0.00232
    };
    let encoded = mul(INSET, c.map(|x| x.max(1e-10)))
        .map(|x| (x.log2().clamp(min_ev, max_ev) - min_ev) / (max_ev - min_ev))
        .map(sigmoid);
    mul(OUTSET, encoded).map(|x| x.clamp(0.0, 1.0).powf(2.2))
}

/// Hable's filmic curve as shipped in Uncharted 2 (filmicworlds.com, 2010): exposure bias 2,
/// white point 11.2.
fn uncharted2(x: f64) -> f64 {
    let (a, b, c, d, e, f) = (0.15, 0.50, 0.10, 0.20, 0.02, 0.30);
    let curve = |x: f64| ((x * (a * x + c * b) + d * e) / (x * (a * x + b) + d * f)) - e / f;
    (curve(2.0 * x) / curve(11.2)).clamp(0.0, 1.0)
}

/// Khronos PBR Neutral, from the specification in KhronosGroup/ToneMapping (PBR_Neutral).
fn khronos_neutral(c: [f64; 3]) -> [f64; 3] {
    let (f90, ks, kd) = (0.04, 0.8 - 0.04, 0.15);
    let x = c[0].min(c[1]).min(c[2]);
    let f = if x <= 2.0 * f90 { x - x * x / (4.0 * f90) } else { f90 };
    let shifted = c.map(|v| v - f);
    let p = shifted[0].max(shifted[1]).max(shifted[2]);
    if p <= ks {
        return shifted;
    }
    let pn = 1.0 - (1.0 - ks) * (1.0 - ks) / (p + 1.0 - 2.0 * ks);
    let g = 1.0 / (kd * (p - pn) + 1.0);
    shifted.map(|v| v * pn / p * g + pn * (1.0 - g))
}

/// What the display byte / 255 of `op` applied to linear `c` must be.
fn reference(op: TonemapOperator, c: [f64; 3]) -> [f64; 3] {
    use TonemapOperator::*;
    let linear = match op {
        None => c.map(|x| x.clamp(0.0, 1.0)),
        Reinhard => c.map(|x| x / (1.0 + x)),
        Aces => c.map(aces_narkowicz),
        Agx => agx(c),
        Uncharted2 => c.map(uncharted2),
        KhronosNeutral => khronos_neutral(c),
        // The glTF Sample Viewer encodes these with `pow(x, 1 / 2.2)`, not the sRGB curve
        // (tonemapping.glsl, linearTosRGB): that is the display value to match.
        AcesHill => return aces_hill(c).map(|x| x.powf(1.0 / 2.2)),
        AcesHillExposureBoost => return aces_hill(c.map(|x| x / 0.6)).map(|x| x.powf(1.0 / 2.2)),
    };
    linear.map(srgb_oetf)
}

const OPERATORS: [TonemapOperator; 8] = [
    TonemapOperator::None,
    TonemapOperator::Reinhard,
    TonemapOperator::Aces,
    TonemapOperator::Agx,
    TonemapOperator::Uncharted2,
    TonemapOperator::KhronosNeutral,
    TonemapOperator::AcesHill,
    TonemapOperator::AcesHillExposureBoost,
];

/// One 10 x 10 pixel unlit quad per input in a row, tonemapped with `op`; the centre byte of each.
fn render(gpu: &GpuTest, op: TonemapOperator, inputs: &[[f64; 3]]) -> Vec<[u8; 3]> {
    let n = inputs.len();
    let mut frame = gpu.render(10 * n as u32, 10, |r| {
        let plane = r.add_mesh(&builtin_mesh("plane").unwrap())?;
        let mut objects = Vec::new();
        for (i, c) in inputs.iter().enumerate() {
            let mut m = Material::plain(Vec3::new(c[0] as f32, c[1] as f32, c[2] as f32), 1.0, 0.0);
            m.shader = Shader::Unlit;
            let material = r.add_material("input", &m)?;
            let world = Mat4::from_rotation_translation(
                Quat::from_rotation_x(90f32.to_radians()),
                Vec3::new(i as f32 - (n as f32 - 1.0) / 2.0, 0.0, 0.0),
            );
            objects.push(DrawObject { mesh: plane, world, material, index_range: None, cast_shadows: true });
        }
        let camera = CameraView {
            world: Mat4::from_translation(Vec3::new(0.0, 0.0, 10.0)),
            projection: piazza::scene::Projection::Orthographic { height: 1.0, near: 0.1, far: 100.0 },
        };
        Ok(RenderScene { camera, objects, tonemap: op, ..RenderScene::default() })
    });
    let out = frame.pixels("output");
    (0..n).map(|i| out.bytes[((5 * 10 * n) + i * 10 + 5) * 4..][..3].try_into().unwrap()).collect()
}

#[test]
fn every_tonemap_operator_matches_its_reference_formula_within_one_step() {
    let gpu = GpuTest::new();
    let inputs = inputs();
    let mut failures = Vec::new();
    let mut worst = 0.0f64;
    for op in OPERATORS {
        let got = render(&gpu, op, &inputs);
        for (c, bytes) in inputs.iter().zip(&got) {
            let want = reference(op, *c).map(|v| v * 255.0);
            let off = (0..3).map(|k| (f64::from(bytes[k]) - want[k]).abs()).fold(0.0, f64::max);
            worst = worst.max(off);
            // Within 1/255: the byte is one of the two nearest the exact value (0.5 of rounding).
            if off > 1.0 {
                failures.push(format!("{op:?} at {c:.4?}: GPU {bytes:?}, reference {want:.2?}"));
            }
        }
    }
    eprintln!("worst distance from the exact reference: {worst:.3} of 255");
    assert!(failures.is_empty(), "{} value(s) off by more than 1/255:\n{}", failures.len(), failures.join("\n"));
}

/// The test above can only catch a wrong operator if the references tell the operators apart:
/// every two of them differ by more than 2/255 somewhere on these inputs.
#[test]
fn the_reference_formulas_tell_every_operator_apart() {
    let inputs = inputs();
    for (i, a) in OPERATORS.iter().enumerate() {
        for b in &OPERATORS[i + 1..] {
            let gap = inputs
                .iter()
                .map(|c| {
                    let (ra, rb) = (reference(*a, *c), reference(*b, *c));
                    (0..3).map(|k| (ra[k] - rb[k]).abs()).fold(0.0, f64::max)
                })
                .fold(0.0, f64::max);
            assert!(gap * 255.0 > 2.0, "{a:?} and {b:?} agree within {:.2}/255 on every input", gap * 255.0);
        }
    }
}
