//! Each glTF PBR-extension lobe of the layered shader measured on pixels against a CPU
//! evaluation. A quad faces the camera (the view straight down its normal at the centre) inside
//! a uniformly white environment map (an HDR of 1.0 everywhere, baked like any other: its
//! prefiltered cube, irradiance and DFG table): a white furnace, so each radiance is the
//! lobe's directional albedo.
//! - sheen: the Charlie lobe's albedo against its integral on the CPU (`render::sheen_lut`);
//! - clearcoat: energy conserved, the coat's Fresnel taken from the base (`L0 (1 - Fc) + Fc`);
//! - specular: the F0 colour's ratios and size;
//! - iridescence: Belcour and Barla's thin-film Fresnel, evaluated here independently, at three
//!   film thicknesses;
//! - transmission and volume: an emissive wall seen through a slab, dimmed by Beer-Lambert
//!   (`c^(d / D)`) and the two surface Fresnels;
//! - anisotropy: a head-on light's highlight stretched along the direction, turning with it.

mod gltf_builder;

use glam::{Vec3, Vec4};
use gltf_builder::*;
use piazza::assets::Assets;
use piazza::render::scene_upload::SceneGpu;
use piazza::render::sheen_lut::sheen_albedo;
use piazza::scene::Scene;
use piazza::testing::{GpuTest, LinearImage};
use serde_json::{json, Value};

const SIZE: u32 = 96;

/// A 2x2 quad in XY facing +Z, u along +X (so the tangent, from the UVs, is +X).
fn quad(b: &mut Builder) -> Value {
    let pos = b.positions(&[[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [1.0, 1.0, 0.0], [-1.0, 1.0, 0.0]]);
    let normal = b.accessor(&f32s(&[0.0, 0.0, 1.0].repeat(4)), FLOAT, 4, "VEC3", false);
    let uv = b.accessor(&f32s(&[0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0]), FLOAT, 4, "VEC2", false);
    let idx = b.accessor(&u16s(&[0, 1, 2, 0, 2, 3]), UNSIGNED_SHORT, 6, "SCALAR", false);
    json!({ "attributes": { "POSITION": pos, "NORMAL": normal, "TEXCOORD_0": uv }, "indices": idx })
}

/// A material: base colour, metallic, roughness and its extensions.
fn material(base: [f32; 3], metallic: f32, roughness: f32, extensions: Value) -> Value {
    json!({ "pbrMetallicRoughness": { "baseColorFactor": [base[0], base[1], base[2], 1.0],
            "metallicFactor": metallic, "roughnessFactor": roughness }, "extensions": extensions })
}

/// What lights the quads besides the scene's lights.
#[derive(Clone, Copy)]
enum Light {
    /// The white furnace: an environment map of radiance 1 in every direction.
    WhiteFurnace,
    /// No environment and no ambient light.
    Dark,
}

/// A Radiance HDR of `w` x `h` texels, each RGB 1.0 (RGBE 128 128 128 129), flat scanlines.
fn white_hdr(path: &std::path::Path, w: u32, h: u32) {
    let mut bytes = format!("#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y {h} +X {w}\n").into_bytes();
    for _ in 0..w * h {
        bytes.extend_from_slice(&[128, 128, 128, 129]);
    }
    std::fs::write(path, bytes).unwrap();
}

/// Renders the quads (`(material, z, scale)` each, a mesh per quad) with the camera at +3 Z
/// looking down -Z, lit by `light` and the scene objects `extra`; returns the HDR target.
fn render(name: &str, materials: &[Value], quads: &[(usize, f32, f32)], light: Light, extra: &str) -> LinearImage {
    let nodes: Vec<Value> = quads
        .iter()
        .enumerate()
        .map(|(i, (_, z, s))| json!({ "mesh": i, "translation": [0, 0, z], "scale": [s, s, 1] }))
        .collect();
    let mut frame = render_nodes(name, materials, quads, &nodes, light, extra);
    frame.linear("hdr")
}

/// As [`render`] with the quads placed by `nodes` (one per quad, `mesh` i for quad i); returns
/// the frame (its `project` maps world points to pixels).
fn render_nodes(
    name: &str,
    materials: &[Value],
    quads: &[(usize, f32, f32)],
    nodes: &[Value],
    light: Light,
    extra: &str,
) -> piazza::testing::Rendered {
    let mut b = Builder::default();
    let prim = quad(&mut b);
    let used: Vec<&str> = materials
        .iter()
        .filter_map(|m| m["extensions"].as_object())
        .flat_map(|e| e.keys().map(String::as_str))
        .collect();
    let meshes: Vec<Value> = quads
        .iter()
        .map(|(m, _, _)| json!({ "primitives": [{ "attributes": prim["attributes"], "indices": prim["indices"], "material": m }] }))
        .collect();
    let file = b.gltf(json!({
        "extensionsUsed": used,
        "materials": materials,
        "meshes": meshes,
        "nodes": nodes,
        "scenes": [{ "nodes": (0..quads.len()).collect::<Vec<_>>() }],
    }));
    let dir = std::env::temp_dir().join(format!("piazza-layers-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("model.gltf"), serde_json::to_vec(&file).unwrap()).unwrap();
    white_hdr(&dir.join("white.hdr"), 32, 16);
    let environment = match light {
        Light::WhiteFurnace => r#"{ "map": "white.hdr" }"#,
        Light::Dark => r#"{ "ambient": { "intensity": 0 } }"#,
    };
    let scene = format!(
        r#"{{ "environment": {environment},
             "objects": [ {{ "name": "camera", "position": [0, 0, 3], "camera": {{ "fov": 20 }} }},
                          {{ "name": "model", "gltf": "model.gltf" }} {extra} ] }}"#
    );
    std::fs::write(dir.join("scene.json"), scene).unwrap();
    let mut assets = Assets::new();
    let scene = Scene::load(&dir.join("scene.json"), &mut assets).unwrap_or_else(|e| panic!("{e}"));
    let gpu = GpuTest::new();
    let frame = gpu.render(SIZE, SIZE, |r| {
        let uploaded = SceneGpu::upload(r, &assets, &scene)?;
        Ok(uploaded.frame(&scene, &assets))
    });
    std::fs::remove_dir_all(&dir).ok();
    frame
}

/// The radiance at the image centre (where the view is along the quad's normal).
fn centre(hdr: &LinearImage) -> Vec3 {
    hdr.patch_mean_around(SIZE / 2, SIZE / 2, 2).truncate()
}

fn one_quad(name: &str, m: Value) -> Vec3 {
    centre(&render(name, &[m], &[(0, 0.0, 1.0)], Light::WhiteFurnace, ""))
}

#[test]
fn sheen_in_a_white_furnace_reflects_its_directional_albedo() {
    // No base (black, and specular 0: no dielectric reflection), so all that returns is sheen.
    // Its environment term reads the Charlie-prefiltered cube at the sheen roughness (of a
    // uniform map: 1) times E.
    for roughness in [0.3f32, 0.6, 1.0] {
        let ext = json!({ "KHR_materials_sheen": { "sheenColorFactor": [1, 1, 1], "sheenRoughnessFactor": roughness },
                          "KHR_materials_specular": { "specularFactor": 0.0 } });
        let measured = one_quad(&format!("sheen{roughness}"), material([0.0; 3], 0.0, 0.5, ext));
        let expected = sheen_albedo(1.0, roughness);
        assert!(
            (measured - Vec3::splat(expected)).abs().max_element() < 0.01,
            "sheen roughness {roughness}: {measured} reflected, the CPU integral says {expected}"
        );
    }
}

#[test]
fn clearcoat_takes_its_fresnel_from_the_base_and_conserves_energy() {
    let base = material([1.0; 3], 0.0, 1.0, json!({}));
    let coated = material([1.0; 3], 0.0, 1.0, json!({ "KHR_materials_clearcoat": { "clearcoatFactor": 1.0 } }));
    // A coat of factor 0 draws through the layered shader with nothing to add.
    let uncoated = material([1.0; 3], 0.0, 1.0, json!({ "KHR_materials_clearcoat": { "clearcoatFactor": 0.0 } }));
    let l_base = one_quad("coat-base", base);
    let l_zero = one_quad("coat-zero", uncoated);
    let l_coat = one_quad("coat-one", coated);
    // The coat's Fresnel at normal incidence: ((1.5 - 1) / (1.5 + 1))^2.
    let fc = 0.04;
    let expected = l_zero * (1.0 - fc) + Vec3::splat(fc);
    assert!((l_coat - expected).abs().max_element() < 0.005, "coated {l_coat}, expected {expected} from {l_zero}");
    assert!(l_coat.max_element() <= 1.0 + 1e-3, "a white furnace returns no more than it sends: {l_coat}");
    // The layered base matches the G-buffer path's to within the two IBL forms (multiple
    // scattering written two ways).
    assert!((l_zero - l_base).abs().max_element() < 0.03, "layered base {l_zero} vs plain {l_base}");
}

#[test]
fn specular_colour_sets_the_dielectric_f0() {
    let ext = json!({ "KHR_materials_specular": { "specularFactor": 1.0, "specularColorFactor": [1.0, 0.5, 0.25] } });
    let measured = one_quad("specular", material([0.0; 3], 0.0, 0.0, ext));
    // A mirror's split-sum Fresnel at normal incidence is F0 (the DFG table: A = 1, B = 0).
    let expected = Vec3::new(0.04, 0.02, 0.01);
    assert!(
        (measured - expected).abs().max_element() < 0.002,
        "F0 colour {measured}, expected {expected} (0.04 x the colour)"
    );
}

#[test]
fn the_index_of_refraction_sets_the_dielectric_f0() {
    for ior in [1.33f32, 2.0, 2.42] {
        let measured = one_quad(
            &format!("ior{ior}"),
            material([0.0; 3], 0.0, 0.0, json!({ "KHR_materials_ior": { "ior": ior } })),
        );
        let f0 = ((ior - 1.0) / (ior + 1.0)).powi(2);
        assert!(
            (measured - Vec3::splat(f0)).abs().max_element() < 0.003,
            "ior {ior}: a black mirror reflects {measured}, F0 = ((n - 1) / (n + 1))^2 = {f0}"
        );
    }
}

/// Belcour and Barla's thin-film Fresnel (KHR_materials_iridescence's reference form),
/// evaluated on the CPU independently of the shader.
fn thin_film(film_ior: f32, cos1: f32, thickness: f32, base_f0: Vec3) -> Vec3 {
    use std::f32::consts::PI;
    let sq = |x: f32| x * x;
    let outside = 1.0f32;
    let ior2 = outside
        + (film_ior - outside) * {
            let t = (thickness / 0.03).clamp(0.0, 1.0);
            t * t * (3.0 - 2.0 * t)
        };
    let cos2 = (1.0 - sq(outside / ior2) * (1.0 - cos1 * cos1)).sqrt();
    let r0 = sq((ior2 - outside) / (ior2 + outside));
    let r12 = r0 + (1.0 - r0) * (1.0 - cos1).powi(5);
    let t121 = 1.0 - r12;
    let phi21 = PI - if ior2 < outside { PI } else { 0.0 };
    let mut out = Vec3::ZERO;
    for c in 0..3 {
        let s = base_f0[c].clamp(0.0, 0.9999).sqrt();
        let base_ior = (1.0 + s) / (1.0 - s);
        let r1 = sq((base_ior - ior2) / (base_ior + ior2));
        let r23 = r1 + (1.0 - r1) * (1.0 - cos2).powi(5);
        let phi = phi21 + if base_ior < ior2 { PI } else { 0.0 };
        let opd = 2.0 * ior2 * thickness * cos2;
        let r123 = (r12 * r23).clamp(1e-5, 0.9999);
        let rs = sq(t121) * r23 / (1.0 - r123);
        let mut intensity = r12 + rs;
        let mut cm = rs - t121;
        for m in 1..=2 {
            cm *= r123.sqrt();
            // The XYZ sensitivity's Fourier transform (Gaussian fits), in Rec. 709.
            let phase = 2.0 * PI * m as f32 * opd * 1e-9;
            let shift = m as f32 * phi;
            let val = [5.4856e-13f64, 4.4201e-13, 5.2481e-13];
            let pos = [1.6810e6f64, 1.7953e6, 2.2084e6];
            let var = [4.3278e9f64, 9.3046e9, 6.6121e9];
            let (phase, shift) = (phase as f64, shift as f64);
            let mut xyz = [0.0f64; 3];
            for k in 0..3 {
                xyz[k] = val[k]
                    * (2.0 * std::f64::consts::PI * var[k]).sqrt()
                    * (pos[k] * phase + shift).cos()
                    * (-phase * phase * var[k]).exp();
            }
            xyz[0] += 9.7470e-14
                * (2.0 * std::f64::consts::PI * 4.5282e9f64).sqrt()
                * (2.2399e6 * phase + shift).cos()
                * (-4.5282e9 * phase * phase).exp();
            let xyz = xyz.map(|v| v / 1.0685e-7);
            let rgb = [
                3.2404542 * xyz[0] - 1.5371385 * xyz[1] - 0.4985314 * xyz[2],
                -0.9692660 * xyz[0] + 1.8760108 * xyz[1] + 0.0415560 * xyz[2],
                0.0556434 * xyz[0] - 0.2040259 * xyz[1] + 1.0572252 * xyz[2],
            ];
            intensity += cm * 2.0 * rgb[c] as f32;
        }
        out[c] = intensity.max(0.0);
    }
    out
}

#[test]
fn iridescence_follows_the_thin_film_formula_at_three_thicknesses() {
    let base = Vec3::new(0.9, 0.6, 0.3);
    let mut seen = Vec::new();
    for thickness in [250.0f32, 450.0, 700.0] {
        let ext = json!({ "KHR_materials_iridescence": { "iridescenceFactor": 1.0, "iridescenceIor": 1.3,
                          "iridescenceThicknessMaximum": thickness } });
        // A metal mirror: its whole reflection is the film's Fresnel over the base's F0.
        let measured = one_quad(&format!("irid{thickness}"), material(base.to_array(), 1.0, 0.0, ext));
        let expected = thin_film(1.3, 1.0, thickness, base);
        assert!(
            (measured - expected).abs().max_element() < 0.01,
            "film {thickness} nm: {measured} reflected, the thin-film formula says {expected}"
        );
        seen.push(measured);
    }
    assert!((seen[0] - seen[2]).abs().max_element() > 0.05, "the film's colour changes with its thickness: {seen:?}");
}

#[test]
fn a_slab_dims_what_is_behind_it_by_beer_lambert() {
    // An emissive wall (unlit white) behind a slab 1 thick, absorbing to (0.5, 0.8, 1) every 0.5.
    let wall = json!({ "pbrMetallicRoughness": { "baseColorFactor": [1, 1, 1, 1] }, "extensions": { "KHR_materials_unlit": {} } });
    let slab = material(
        [1.0; 3],
        0.0,
        0.0,
        json!({ "KHR_materials_transmission": { "transmissionFactor": 1.0 },
                "KHR_materials_volume": { "thicknessFactor": 1.0, "attenuationDistance": 0.5,
                                          "attenuationColor": [0.5, 0.8, 1.0] } }),
    );
    let hdr = render("slab", &[wall, slab], &[(0, -2.0, 4.0), (1, 0.0, 1.0)], Light::WhiteFurnace, "");
    let measured = centre(&hdr);
    let absorbed = Vec3::new(0.5f32, 0.8, 1.0).powf(1.0 / 0.5);
    // At normal incidence the refracted ray goes straight through to the wall (radiance 1);
    // the surface keeps 1 - F of it twice (the way in, and the dielectric's mix with its
    // reflection, F = F0 = 0.04) and reflects F of the white environment.
    let expected = absorbed * (1.0 - 0.04) * (1.0 - 0.04) + Vec3::splat(0.04);
    assert!(
        (measured - expected).abs().max_element() < 0.01,
        "through the slab {measured}, Beer-Lambert says {expected}"
    );
    let (r, b) = (measured.x - 0.04, measured.z - 0.04);
    assert!((r / b - 0.25).abs() < 0.01, "the absorption's ratio is exact: {measured}");
}

#[test]
fn a_clear_slab_passes_each_colour_of_what_is_behind_it() {
    // A coloured emissive wall behind a clear slab (no absorption): each channel comes through
    // by itself (a refraction sample once spread its red to all three: the wall turned grey).
    let colour = Vec3::new(1.0, 0.5, 0.25);
    let wall = json!({ "pbrMetallicRoughness": { "baseColorFactor": [colour.x, colour.y, colour.z, 1] },
                       "extensions": { "KHR_materials_unlit": {} } });
    let slab = material(
        [1.0; 3],
        0.0,
        0.0,
        json!({ "KHR_materials_transmission": { "transmissionFactor": 1.0 },
                "KHR_materials_volume": { "thicknessFactor": 1.0 } }),
    );
    let hdr = render("clear-slab", &[wall, slab], &[(0, -2.0, 4.0), (1, 0.0, 1.0)], Light::WhiteFurnace, "");
    let measured = centre(&hdr);
    // As through the absorbing slab: 1 - F kept twice, F of the white environment reflected.
    let expected = colour * (1.0 - 0.04) * (1.0 - 0.04) + Vec3::splat(0.04);
    assert!(
        (measured - expected).abs().max_element() < 0.01,
        "through the clear slab {measured}, the wall's colour says {expected}"
    );
}

/// The luminance-weighted spread of the highlight: (major / minor axis, major axis angle in
/// degrees from +x in the image, counter-clockwise with y up).
fn highlight_shape(hdr: &LinearImage) -> (f32, f32) {
    let lum = |v: Vec4| v.x * 0.2126 + v.y * 0.7152 + v.z * 0.0722;
    let peak = hdr.texels.iter().map(|&v| lum(v)).fold(0.0f32, f32::max);
    let (mut w, mut mx, mut my) = (0.0f64, 0.0f64, 0.0f64);
    let (mut sxx, mut syy, mut sxy) = (0.0f64, 0.0f64, 0.0f64);
    for y in 0..hdr.height {
        for x in 0..hdr.width {
            let l = lum(hdr.at(x, y));
            if l < peak * 0.5 {
                continue;
            }
            let (fx, fy) = (x as f64, -(y as f64));
            let l = l as f64;
            w += l;
            mx += l * fx;
            my += l * fy;
            sxx += l * fx * fx;
            syy += l * fy * fy;
            sxy += l * fx * fy;
        }
    }
    let (mx, my) = (mx / w, my / w);
    let (cxx, cyy, cxy) = (sxx / w - mx * mx, syy / w - my * my, sxy / w - mx * my);
    let half_trace = (cxx + cyy) / 2.0;
    let root = (((cxx - cyy) / 2.0).powi(2) + cxy * cxy).sqrt();
    let (major, minor) = (half_trace + root, (half_trace - root).max(1e-9));
    let angle = 0.5 * (2.0 * cxy).atan2(cxx - cyy);
    (((major / minor).sqrt()) as f32, angle.to_degrees() as f32)
}

#[test]
fn anisotropy_stretches_the_highlight_along_its_direction_and_turns_with_it() {
    // A point light at the camera: the isotropic highlight is a disc at the centre.
    let light =
        r#", { "name": "bulb", "position": [0, 0, 3], "light": { "type": "point", "intensity": 20, "range": 10 } }"#;
    let shape = |name: &str, ext: Value| {
        let hdr = render(name, &[material([1.0; 3], 1.0, 0.2, ext)], &[(0, 0.0, 1.0)], Light::Dark, light);
        highlight_shape(&hdr)
    };
    let (round, _) = shape("aniso-none", json!({ "KHR_materials_anisotropy": { "anisotropyStrength": 0.0 } }));
    let (along_x, angle_x) = shape("aniso-x", json!({ "KHR_materials_anisotropy": { "anisotropyStrength": 0.8 } }));
    let turned = json!({ "KHR_materials_anisotropy": { "anisotropyStrength": 0.8, "anisotropyRotation": std::f32::consts::FRAC_PI_2 } });
    let (along_y, angle_y) = shape("aniso-y", turned);
    piazza::testing::report(&format!(
        "anisotropy: highlight axes {round:.2} (strength 0), {along_x:.2} at {angle_x:.1} deg (0.8), {along_y:.2} at {angle_y:.1} deg (0.8, turned 90)"
    ));
    assert!(round < 1.15, "strength 0 keeps the highlight round: axes {round}");
    assert!(along_x > 1.6 && along_y > 1.6, "strength 0.8 stretches it: axes {along_x} and {along_y}");
    // The direction is the tangent (+x, from the UVs); rotated a quarter turn it is +y.
    let off = |a: f32, target: f32| ((a - target + 90.0).rem_euclid(180.0) - 90.0).abs();
    assert!(off(angle_x, 0.0) < 10.0, "stretched along the tangent (+x): major axis at {angle_x} degrees");
    assert!(off(angle_y, 90.0) < 10.0, "turned a quarter turn with the rotation: major axis at {angle_y} degrees");
}

/// GLSL's `refract`.
fn refract(i: Vec3, n: Vec3, eta: f32) -> Vec3 {
    let d = n.dot(i);
    let k = 1.0 - eta * eta * (1.0 - d * d);
    if k < 0.0 {
        Vec3::ZERO
    } else {
        eta * i - (eta * d + k.sqrt()) * n
    }
}

/// Where, along the image's middle row, `channel` of `hdr` falls from bright (left) to dark.
fn falling_edge(hdr: &LinearImage, channel: usize) -> Option<f32> {
    let row = SIZE / 2;
    let value = |x: u32| hdr.patch_mean(x, row - 1, 1, 3)[channel];
    (1..SIZE).find_map(|x| {
        let (a, b) = (value(x - 1), value(x));
        (a >= 0.5 && b < 0.5).then(|| (x - 1) as f32 + (a - 0.5) / (a - b) + 0.5)
    })
}

#[test]
fn dispersion_splits_a_refracted_edge_by_the_specs_per_channel_indices() {
    // A white-to-black wall edge at x = 0 seen through a tilted slab: each channel refracts
    // with its own index, ior -+ (ior - 1) 0.025 dispersion (KHR_materials_dispersion), so the
    // edge lands at a different place in red and in blue.
    let (ior, dispersion, thickness, tilt) = (1.5f32, 5.0f32, 3.0f32, 40f32.to_radians());
    let unlit = |c: f32| json!({ "pbrMetallicRoughness": { "baseColorFactor": [c, c, c, 1] }, "extensions": { "KHR_materials_unlit": {} } });
    let slab = material(
        [1.0; 3],
        0.0,
        0.0,
        json!({ "KHR_materials_transmission": { "transmissionFactor": 1.0 },
                "KHR_materials_volume": { "thicknessFactor": thickness },
                "KHR_materials_ior": { "ior": ior },
                "KHR_materials_dispersion": { "dispersion": dispersion } }),
    );
    let half = tilt / 2.0;
    let nodes = [
        json!({ "mesh": 0, "translation": [-2, 0, -2], "scale": [2, 2, 1] }),
        json!({ "mesh": 1, "translation": [2, 0, -2], "scale": [2, 2, 1] }),
        json!({ "mesh": 2, "rotation": [0, half.sin(), 0, half.cos()] }),
    ];
    let mut frame = render_nodes(
        "dispersion",
        &[unlit(1.0), unlit(0.0), slab],
        &[(0, 0.0, 1.0), (1, 0.0, 1.0), (2, 0.0, 1.0)],
        &nodes,
        Light::Dark,
        "",
    );
    let hdr = frame.linear("hdr");
    // The CPU's prediction: along the slab's middle line P(s), the exit point of the refracted
    // ray for an index, projected; the edge is where that lands on the wall's edge.
    let camera = Vec3::new(0.0, 0.0, 3.0);
    let normal = Vec3::new(tilt.sin(), 0.0, tilt.cos());
    let along = Vec3::new(tilt.cos(), 0.0, -tilt.sin());
    let wall_edge = frame.project(Vec3::new(0.0, 0.0, -2.0)).0;
    let predicted = |channel_ior: f32| {
        let exit_x = |s: f32| {
            let p = along * s;
            let v = (camera - p).normalize();
            frame.project(p + refract(-v, normal, 1.0 / channel_ior).normalize() * thickness).0
        };
        // Bisect s over the slab for the exit landing on the edge (exit_x grows with s).
        let (mut lo, mut hi) = (-1.0f32, 1.0f32);
        for _ in 0..40 {
            let mid = (lo + hi) / 2.0;
            if exit_x(mid) < wall_edge {
                lo = mid
            } else {
                hi = mid
            }
        }
        frame.project(along * lo).0
    };
    let spread = (ior - 1.0) * 0.025 * dispersion;
    let (expect_red, expect_blue) = (predicted(ior - spread), predicted(ior + spread));
    let red = falling_edge(&hdr, 0).expect("the red channel's edge");
    let blue = falling_edge(&hdr, 2).expect("the blue channel's edge");
    piazza::testing::report(&format!(
        "dispersion: edge at red {red:.1} px, blue {blue:.1} px; predicted {expect_red:.1}, {expect_blue:.1}"
    ));
    assert!((expect_red - expect_blue).abs() > 4.0, "the scene must split the edge visibly");
    assert!((red - expect_red).abs() < 1.0, "red edge at {red:.2} px, the spec's formula puts it at {expect_red:.2}");
    assert!(
        (blue - expect_blue).abs() < 1.0,
        "blue edge at {blue:.2} px, the spec's formula puts it at {expect_blue:.2}"
    );
}
