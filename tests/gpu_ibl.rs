//! Image-based lighting and the BRDF against independent references: the DFG table against an
//! f64 Monte-Carlo integral, the prefiltered and irradiance cubes against a brute-force CPU
//! integral of the same lobes over a small map, the white furnace, a mirror sphere reflecting
//! the map in the CPU-computed direction, and direct light against a CPU evaluation of GGX D,
//! height-correlated Smith V and Schlick F.

use glam::{DVec3, Mat4, Vec3, Vec4};
use piazza::assets::builtin_mesh;
use piazza::assets::environment::{cube_face_direction, EnvironmentImage};
use piazza::render::ibl::{EnvironmentId, IblDesc, IblImage, SceneEnvironment, DFG_SIZE, PREFILTERED_MIPS};
use piazza::render::materials::TextureUpload;
use piazza::render::{CameraView, DrawObject, Light, Material, Pixels, RenderScene, Renderer};
use piazza::scene::{Background, TonemapOperator};
use piazza::testing::GpuTest;
use piazza::vk::VkResult;
use std::f64::consts::PI;

const W: u32 = 160;
const H: u32 = 96;

fn sphere(renderer: &mut Renderer, centre: Vec3, radius: f32, material: &Material) -> VkResult<DrawObject> {
    let mesh = renderer.add_mesh(&builtin_mesh("sphere").unwrap())?;
    let material = renderer.add_material("test", material)?;
    let world = Mat4::from_translation(centre) * Mat4::from_scale(Vec3::splat(2.0 * radius));
    Ok(DrawObject { mesh, world, material, index_range: None, cast_shadows: true })
}

fn lit_by(id: EnvironmentId) -> Option<SceneEnvironment> {
    Some(SceneEnvironment::new(id, Background::Map))
}

/// A smooth map whose every direction has its own colour (so a wrong orientation shows).
fn smooth_radiance(d: Vec3) -> Vec3 {
    Vec3::new(0.7 + 0.5 * d.x, 0.7 + 0.5 * d.y, 0.7 + 0.5 * d.z) + Vec3::splat(0.2 * d.x * d.y)
}

fn texels(p: &piazza::render::Pixels) -> Vec<Vec4> {
    p.to_linear().into_iter().map(Vec4::from_array).collect()
}

// ---- DFG ---------------------------------------------------------------------------------

/// SplitMix64: the reference must not share the GPU's Hammersley points.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e3779b97f4a7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58476d1ce4e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d049bb133111eb);
        z ^= z >> 31;
        ((z >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
}

fn v_smith(nov: f64, nol: f64, a: f64) -> f64 {
    let a2 = a * a;
    0.5 / (nol * (nov * nov * (1.0 - a2) + a2).sqrt() + nov * (nol * nol * (1.0 - a2) + a2).sqrt())
}

fn d_ggx(noh: f64, a: f64) -> f64 {
    let k = a / (1.0 - noh * noh + (noh * a) * (noh * a));
    k * k / PI
}

fn g1_smith(nov: f64, a: f64) -> f64 {
    2.0 * nov / (nov + (a * a + (1.0 - a * a) * nov * nov).sqrt())
}

/// (A, B) by Monte Carlo in f64 with random numbers: L from GGX's visible normals (Heitz
/// 2018), weighted by D V NoL / pdf(L). (Sampling D(h) alone has heavy tails at grazing NoV:
/// 16k samples still miss by 0.05 there.)
fn dfg_reference(nov: f64, roughness: f64, samples: u32, rng: &mut Rng) -> (f64, f64) {
    let a = roughness * roughness;
    let v = DVec3::new((1.0 - nov * nov).sqrt(), 0.0, nov);
    let vh = DVec3::new(a * v.x, a * v.y, v.z).normalize();
    let t1 = DVec3::new(-vh.y, vh.x, 0.0).try_normalize().unwrap_or(DVec3::X);
    let t2 = vh.cross(t1);
    let (mut sa, mut sb) = (0.0, 0.0);
    for _ in 0..samples {
        let (u1, u2) = (rng.next(), rng.next());
        let (r, phi) = (u1.sqrt(), 2.0 * PI * u2);
        let (p1, mut p2) = (r * phi.cos(), r * phi.sin());
        let s = 0.5 * (1.0 + vh.z);
        p2 = (1.0 - s) * (1.0 - p1 * p1).sqrt() + s * p2;
        let nh = p1 * t1 + p2 * t2 + (1.0 - p1 * p1 - p2 * p2).max(0.0).sqrt() * vh;
        let h = DVec3::new(a * nh.x, a * nh.y, nh.z.max(0.0)).normalize();
        let voh = v.dot(h);
        let l = 2.0 * voh * h - v;
        if l.z <= 0.0 || voh <= 0.0 {
            continue;
        }
        let pdf = g1_smith(nov, a) * d_ggx(h.z, a) / (4.0 * nov);
        let w = d_ggx(h.z, a) * v_smith(nov, l.z, a) * l.z / pdf;
        let fc = (1.0 - voh).powi(5);
        sa += (1.0 - fc) * w;
        sb += fc * w;
    }
    (sa / f64::from(samples), sb / f64::from(samples))
}

fn environment(
    gpu: &GpuTest,
    image: EnvironmentImage,
    desc: IblDesc,
) -> (piazza::testing::gpu::Rendered, EnvironmentId) {
    let mut id = None;
    let frame = gpu.render(16, 16, |r| {
        let e = r.add_environment(&image, &desc)?;
        id = Some(e);
        Ok(RenderScene { environment: lit_by(e), ..RenderScene::default() })
    });
    (frame, id.unwrap())
}

#[test]
fn dfg_table_matches_an_f64_monte_carlo_integral() {
    let gpu = GpuTest::new();
    let (frame, id) = environment(&gpu, EnvironmentImage::from_fn("grey", 32, 16, |_| Vec3::ONE), IblDesc::default());
    let table = texels(&frame.renderer.ibl().read(id, IblImage::Dfg).unwrap());
    let mut rng = Rng(0x853c49e6748fea9b);
    let mut worst = (0.0f64, 0, 0, String::new());
    for j in (3..DFG_SIZE).step_by(8) {
        for i in (3..DFG_SIZE).step_by(8) {
            let (nov, r) = ((f64::from(i) + 0.5) / 128.0, (f64::from(j) + 0.5) / 128.0);
            let (a, b) = dfg_reference(nov, r, 65536, &mut rng);
            let t = table[(j * DFG_SIZE + i) as usize];
            let err = (f64::from(t.x) - a).abs().max((f64::from(t.y) - b).abs());
            if err > worst.0 {
                worst = (err, i, j, format!("GPU ({}, {}) vs CPU ({a:.4}, {b:.4})", t.x, t.y));
            }
        }
    }
    let (err, i, j, values) = worst;
    eprintln!("DFG: worst difference {err:.4} at texel ({i}, {j}): {values}");
    assert!(err <= 0.01, "DFG table differs from the CPU integral by {err:.4} at texel ({i}, {j}): {values}");
}

#[test]
fn without_multiple_scattering_rough_metals_would_lose_energy() {
    let gpu = GpuTest::new();
    let (frame, id) = environment(&gpu, EnvironmentImage::from_fn("grey", 32, 16, |_| Vec3::ONE), IblDesc::default());
    let table = texels(&frame.renderer.ibl().read(id, IblImage::Dfg).unwrap());
    // A white metal at roughness 1, NoV 0.5: single scattering alone (F0 A + B, F0 = 1)...
    let t = table[((DFG_SIZE - 1) * DFG_SIZE + DFG_SIZE / 2) as usize];
    let ess = t.x + t.y;
    assert!(ess < 0.9, "single-scattering albedo {ess} should fall short of 1 by far more than the furnace's 3%");
    // ...while the compensated sum the shader uses (Fdez-Aguera 2019) returns all of it.
    let f_avg = 1.0f32;
    let fms = ess * f_avg / (1.0 - (1.0 - ess) * f_avg);
    let total = ess + fms * (1.0 - ess);
    assert!((total - 1.0).abs() < 1e-3, "compensated albedo {total}");
}

// ---- Prefiltered and irradiance cubes ---------------------------------------------------

/// Sum over every texel of `map` of `weight(L) L dω`, divided by the sum of `weight(L) dω`.
fn weighted_mean(map: &EnvironmentImage, weight: impl Fn(DVec3) -> f64) -> DVec3 {
    let (mut sum, mut total) = (DVec3::ZERO, 0.0);
    for y in 0..map.height {
        let theta0 = PI * f64::from(y) / f64::from(map.height);
        let theta1 = PI * f64::from(y + 1) / f64::from(map.height);
        let d_omega = (theta0.cos() - theta1.cos()) * 2.0 * PI / f64::from(map.width);
        for x in 0..map.width {
            let (u, v) = ((x as f32 + 0.5) / map.width as f32, (y as f32 + 0.5) / map.height as f32);
            let l = piazza::assets::environment::equirect_direction(u, v).as_dvec3();
            let w = weight(l) * d_omega;
            if w > 0.0 {
                let t = map.texels[(y * map.width + x) as usize];
                sum += DVec3::new(f64::from(t[0]), f64::from(t[1]), f64::from(t[2])) * w;
                total += w;
            }
        }
    }
    sum / total
}

/// The direction through the centre of texel (x, y) of `face` of the cube face image `p`.
fn texel_direction(face: u32, p: &Pixels, x: u32, y: u32) -> DVec3 {
    let s = (x as f32 + 0.5) / p.width as f32;
    let t = (y as f32 + 0.5) / p.height as f32;
    cube_face_direction(face as usize, s, t).normalize().as_dvec3()
}

#[test]
fn prefiltered_and_irradiance_cubes_match_cpu_integrals_of_the_same_lobes() {
    let gpu = GpuTest::new();
    let map = EnvironmentImage::from_fn("smooth", 256, 128, smooth_radiance);
    let (frame, id) = environment(&gpu, map.clone(), IblDesc::default());
    let ibl = frame.renderer.ibl();
    // Errors are measured against the map's mean radiance: the source-mip selection (its +1
    // bias) blurs each sample a little beyond the lobe, which shows most where the map is
    // darkest, so a relative error there would overstate it.
    let scale = weighted_mean(&map, |_| 1.0).element_sum() / 3.0;
    let mut report = Vec::new();
    let (mut worst, mut worst_exact) = (0.0f64, 0.0f64);
    for face in 0..6u32 {
        for mip in [0, 2, 3, 5] {
            let p = ibl.read(id, IblImage::Prefiltered { face, mip }).unwrap();
            let cube = texels(&p);
            let roughness = f64::from(mip) / f64::from(PREFILTERED_MIPS - 1);
            let a = roughness * roughness;
            for (x, y) in [(p.width / 4, p.height / 3), (p.width / 2, p.height / 2), (p.width - 1, 0)] {
                let n = texel_direction(face, &p, x, y);
                let expected = if mip == 0 {
                    smooth_radiance(n.as_vec3()).as_dvec3()
                } else {
                    // N = V = R: weight NoL D(h), the density the GPU's estimator converges to.
                    weighted_mean(&map, |l| {
                        let nol = n.dot(l);
                        if nol <= 0.0 {
                            return 0.0;
                        }
                        nol * d_ggx(n.dot((n + l).normalize()), a)
                    })
                };
                let got = cube[(y * p.width + x) as usize].truncate().as_dvec3();
                let err = (got - expected).abs().max_element() / scale;
                if mip == 0 {
                    worst_exact = worst_exact.max(err);
                } else {
                    worst = worst.max(err);
                }
                report.push(format!("face {face} mip {mip} ({x},{y}): {got:.3} vs {expected:.3}"));
            }
        }
        let p = ibl.read(id, IblImage::Irradiance { face }).unwrap();
        let cube = texels(&p);
        for (x, y) in [(3, 5), (p.width / 2, p.height / 2), (p.width - 2, p.height - 1)] {
            let n = texel_direction(face, &p, x, y);
            let expected = weighted_mean(&map, |l| n.dot(l).max(0.0));
            let got = cube[(y * p.width + x) as usize].truncate().as_dvec3();
            worst_exact = worst_exact.max((got - expected).abs().max_element() / scale);
            report.push(format!("irradiance face {face} ({x},{y}): {got:.3} vs {expected:.3}"));
        }
    }
    let report = report.join("\n");
    eprintln!("prefiltered GGX mips: worst error {worst:.4} of the mean; mirror mip and irradiance {worst_exact:.4}");
    assert!(worst_exact <= 0.01, "mirror mip and irradiance: worst error {worst_exact:.4} of the mean:\n{report}");
    assert!(worst <= 0.04, "GGX mips: worst error {worst:.4} of the mean radiance:\n{report}");
}

/// The Charlie sheen distribution (Estevez & Kulla 2017) at `a` = perceptual roughness squared.
fn d_charlie(noh: f64, a: f64) -> f64 {
    let inv = 1.0 / a.max(1e-6);
    (2.0 + inv) * (1.0 - noh * noh).max(0.0).powf(0.5 * inv) / (2.0 * PI)
}

#[test]
fn the_sheen_cube_matches_a_cpu_integral_of_the_charlie_lobe() {
    // The Sample Renderer's sheen environment: the map convolved with Charlie around N = V = R,
    // mip m at sheen roughness m / (mips - 1), sampled with density D(h) cos(h) as its filter
    // draws half vectors (so the estimator converges to NoL D weights, as for GGX above).
    // Charlie puts most half vectors near the horizon, whose reflections fall below it, so of
    // the 128 samples only a few count at low roughness: the estimate is noisy (up to ~0.1 of
    // the mean radiance), but far nearer the Charlie integral than the GGX cube of the same
    // roughness, which the sheen lobe read before.
    let gpu = GpuTest::new();
    let map = EnvironmentImage::from_fn("smooth", 256, 128, smooth_radiance);
    let (frame, id) = environment(&gpu, map.clone(), IblDesc::default());
    let ibl = frame.renderer.ibl();
    let scale = weighted_mean(&map, |_| 1.0).element_sum() / 3.0;
    let (mut worst, mut ggx_mean, mut charlie_mean, mut n) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let mut report = Vec::new();
    for face in 0..6u32 {
        // Roughness 0: every half vector the distribution draws is at the horizon, none reflects
        // above it, and the filter writes black, as the Sample Renderer's does.
        let p = ibl.read(id, IblImage::Sheen { face, mip: 0 }).unwrap();
        let mirror = texels(&p).iter().map(|t| t.truncate().abs().max_element()).fold(0.0f32, f32::max);
        assert_eq!(mirror, 0.0, "face {face}: the sheen cube's roughness-0 mip is not black");
        for mip in [2, 3, 5] {
            let p = ibl.read(id, IblImage::Sheen { face, mip }).unwrap();
            let ggx = texels(&ibl.read(id, IblImage::Prefiltered { face, mip }).unwrap());
            let cube = texels(&p);
            let roughness = f64::from(mip) / f64::from(PREFILTERED_MIPS - 1);
            for (x, y) in [(p.width / 4, p.height / 3), (p.width / 2, p.height / 2), (p.width - 1, 0)] {
                let dir = texel_direction(face, &p, x, y);
                let expected = weighted_mean(&map, |l| {
                    let nol = dir.dot(l);
                    if nol <= 0.0 {
                        return 0.0;
                    }
                    nol * d_charlie(dir.dot((dir + l).normalize()), roughness * roughness)
                });
                let i = (y * p.width + x) as usize;
                let got = cube[i].truncate().as_dvec3();
                let err = (got - expected).abs().max_element() / scale;
                worst = worst.max(err);
                charlie_mean += err;
                ggx_mean += (ggx[i].truncate().as_dvec3() - expected).abs().max_element() / scale;
                n += 1.0;
                report.push(format!("face {face} mip {mip} ({x},{y}): {got:.3} vs {expected:.3}"));
            }
        }
    }
    let (charlie_mean, ggx_mean) = (charlie_mean / n, ggx_mean / n);
    eprintln!(
        "sheen (Charlie) mips: worst error {worst:.4} of the mean, mean {charlie_mean:.4}; the GGX cube's mean {ggx_mean:.4}"
    );
    let report = report.join("\n");
    assert!(worst <= 0.15, "Charlie mips: worst error {worst:.4} of the mean radiance:\n{report}");
    assert!(
        charlie_mean * 2.0 <= ggx_mean,
        "the sheen cube ({charlie_mean:.4}) is not nearer Charlie than GGX is ({ggx_mean:.4})"
    );
}

// ---- Shading ----------------------------------------------------------------------------

/// Per-pixel inputs the lighting pass read, and where the pixel is.
struct Surface {
    n: DVec3,
    v: DVec3,
    albedo: DVec3,
    roughness: f64,
}

/// The G-buffer at (x, y): normal, roughness and albedo as stored, position from depth.
fn surface_at(frame: &mut piazza::testing::gpu::Rendered, images: &GBuffer, x: u32, y: u32) -> Option<Surface> {
    let i = (y * W + x) as usize;
    let depth = images.depth[i].x;
    if depth <= 0.0 {
        return None;
    }
    let e = frame.renderer.extent();
    let inverse = frame.scene.camera.view_projection(e.width as f32 / e.height as f32).inverse();
    let ndc = Vec4::new((x as f32 + 0.5) / W as f32 * 2.0 - 1.0, 1.0 - (y as f32 + 0.5) / H as f32 * 2.0, depth, 1.0);
    let world = inverse * ndc;
    let p = (world.truncate() / world.w).as_dvec3();
    let nr = images.normal_roughness[i];
    Some(Surface {
        n: nr.truncate().as_dvec3().normalize(),
        v: (frame.scene.camera.position().as_dvec3() - p).normalize(),
        albedo: images.albedo[i].truncate().as_dvec3(),
        roughness: f64::from(nr.w),
    })
}

struct GBuffer {
    depth: Vec<Vec4>,
    normal_roughness: Vec<Vec4>,
    albedo: Vec<Vec4>,
    hdr: Vec<Vec4>,
}

fn gbuffer(frame: &mut piazza::testing::gpu::Rendered) -> GBuffer {
    GBuffer {
        depth: frame.linear("depth").texels,
        normal_roughness: frame.linear("normal_roughness").texels,
        albedo: frame.linear("albedo_metallic").texels,
        hdr: frame.linear("hdr").texels,
    }
}

#[test]
fn white_furnace_spheres_vanish_into_a_uniform_environment() {
    let gpu = GpuTest::new();
    let uniform = EnvironmentImage::from_fn("white", 64, 32, |_| Vec3::ONE);
    let intensity = 0.5;
    let roughness = [0.0, 0.25, 0.5, 0.75, 1.0];
    let mut frame = gpu.render(W, H, |r| {
        let id = r.add_environment(&uniform, &IblDesc { intensity, ..IblDesc::default() })?;
        let mut objects = Vec::new();
        for (row, metallic) in [(0, 1.0), (1, 0.0)] {
            for (col, &rough) in roughness.iter().enumerate() {
                let centre = Vec3::new(-2.2 + 1.1 * col as f32, 0.6 - 1.2 * row as f32, 0.0);
                objects.push(sphere(r, centre, 0.45, &Material::plain(Vec3::ONE, rough, metallic))?);
            }
        }
        Ok(RenderScene {
            camera: CameraView::look_at(Vec3::new(0.0, 0.0, 6.5), Vec3::ZERO, 30.0),
            objects,
            environment: lit_by(id),
            tonemap: TonemapOperator::None,
            ..RenderScene::default()
        })
    });
    let images = gbuffer(&mut frame);
    let output = frame.linear("output");
    let background = output.at(2, 2).truncate();
    assert!((background - Vec3::splat(intensity)).abs().max_element() < 0.01, "background {background}");
    let (mut worst_metal, mut worst_dielectric, mut pixels) = (0.0f32, 0.0f32, 0);
    for y in 0..H {
        for x in 0..W {
            let i = (y * W + x) as usize;
            if images.depth[i].x <= 0.0 {
                continue;
            }
            pixels += 1;
            let err = ((images.hdr[i].truncate() - Vec3::splat(intensity)).abs() / intensity).max_element();
            if y < H / 2 {
                worst_metal = worst_metal.max(err);
            } else {
                worst_dielectric = worst_dielectric.max(err);
            }
        }
    }
    assert!(pixels > 1000, "the spheres cover {pixels} pixels");
    assert!(worst_metal <= 0.03, "metal spheres differ from the background by up to {worst_metal}");
    assert!(worst_dielectric <= 0.05, "dielectric spheres differ from the background by up to {worst_dielectric}");
}

#[test]
fn mirror_sphere_reflects_the_map_in_the_reflected_direction() {
    let gpu = GpuTest::new();
    let map = EnvironmentImage::from_fn("smooth", 512, 256, smooth_radiance);
    let mut frame = gpu.render(W, H, |r| {
        let id = r.add_environment(&map, &IblDesc::default())?;
        Ok(RenderScene {
            camera: CameraView::look_at(Vec3::new(0.0, 0.0, 3.2), Vec3::ZERO, 45.0),
            objects: vec![sphere(r, Vec3::ZERO, 1.0, &Material::plain(Vec3::ONE, 0.0, 1.0))?],
            environment: lit_by(id),
            ..RenderScene::default()
        })
    });
    let images = gbuffer(&mut frame);
    let (mut checked, mut worst, mut report) = (0, 0.0f64, Vec::new());
    for y in (2..H).step_by(5) {
        for x in (2..W).step_by(5) {
            let Some(s) = surface_at(&mut frame, &images, x, y) else { continue };
            let nov = s.n.dot(s.v);
            if nov < 0.4 {
                continue;
            }
            let reflected = 2.0 * nov * s.n - s.v;
            let expected = smooth_radiance(reflected.as_vec3()).as_dvec3();
            let got = images.hdr[(y * W + x) as usize].truncate().as_dvec3();
            let err = ((got - expected).abs() / expected).max_element();
            worst = worst.max(err);
            checked += 1;
            report.push(format!("({x},{y}) R {reflected:.2}: {got:.3} vs {expected:.3}"));
        }
    }
    assert!(checked > 50, "only {checked} pixels checked");
    assert!(worst <= 0.04, "worst relative error {worst:.4}:\n{}", report.join("\n"));
}

#[test]
fn rotation_turns_the_map_about_y() {
    let gpu = GpuTest::new();
    let map = EnvironmentImage::from_fn("smooth", 512, 256, smooth_radiance);
    let mut frame = gpu.render(W, H, |r| {
        let id = r.add_environment(&map, &IblDesc { rotation_degrees: 90.0, ..IblDesc::default() })?;
        Ok(RenderScene {
            camera: CameraView::look_at(Vec3::new(0.0, 0.0, 3.2), Vec3::ZERO, 45.0),
            objects: vec![sphere(r, Vec3::ZERO, 1.0, &Material::plain(Vec3::ONE, 0.0, 1.0))?],
            environment: lit_by(id),
            tonemap: TonemapOperator::None,
            ..RenderScene::default()
        })
    });
    let images = gbuffer(&mut frame);
    // Turned +90 degrees about +Y (counter-clockwise seen from above), what was at +X is now
    // straight ahead (-Z): direction d sees the unturned map at R_y(-90) d = (-d.z, d.y, d.x).
    let turned = |d: DVec3| smooth_radiance(Vec3::new(-d.z as f32, d.y as f32, d.x as f32)).as_dvec3();
    let (mut worst_turned, mut worst_unturned) = (0.0f64, 0.0f64);
    for y in (2..H).step_by(5) {
        for x in (2..W).step_by(5) {
            let Some(s) = surface_at(&mut frame, &images, x, y) else { continue };
            let nov = s.n.dot(s.v);
            if nov < 0.4 {
                continue;
            }
            let reflected = 2.0 * nov * s.n - s.v;
            let got = images.hdr[(y * W + x) as usize].truncate().as_dvec3();
            let rel = |e: DVec3| ((got - e).abs() / e).max_element();
            worst_turned = worst_turned.max(rel(turned(reflected)));
            worst_unturned = worst_unturned.max(rel(smooth_radiance(reflected.as_vec3()).as_dvec3()));
        }
    }
    assert!(worst_turned <= 0.04, "the turned map is off by {worst_turned:.4}");
    assert!(worst_unturned > 0.2, "the unturned map should not fit ({worst_unturned:.4})");
    // The background turns with it.
    let ahead = frame.linear("output").at(W / 2, 2).truncate();
    let top = images.depth[(2 * W + W / 2) as usize].x;
    assert_eq!(top, 0.0, "the top centre pixel is background");
    let ray = Vec3::new(0.0, (22.5f32.to_radians()).tan() * (1.0 - 5.0 / H as f32), -1.0).normalize();
    // Tonemap `none` clamps to 1.
    let expected = turned(ray.as_dvec3()).as_vec3().min(Vec3::ONE);
    assert!((ahead - expected).abs().max_element() < 0.03, "background {ahead} vs {expected}");
}

/// A smooth map with a bright soft-edged disc off to one side (+X, up a little), so both a
/// turn and a scale show in reflections, rough lobes and the background. The edge is soft
/// (10 degrees) so the comparison measures interpolation, not where a hard edge aliases.
fn lopsided_radiance(d: Vec3) -> Vec3 {
    let cos = d.dot(Vec3::new(0.9, 0.3, -0.3).normalize());
    let t = ((cos - 25f32.to_radians().cos()) / (15f32.to_radians().cos() - 25f32.to_radians().cos())).clamp(0.0, 1.0);
    0.5 * smooth_radiance(d) + Vec3::new(0.8, 0.7, 0.5) * (t * t * (3.0 - 2.0 * t))
}

/// Three spheres (mirror metal, rough metal, rough dielectric) in front of the background.
fn three_spheres(r: &mut Renderer, environment: SceneEnvironment) -> VkResult<RenderScene> {
    Ok(RenderScene {
        camera: CameraView::look_at(Vec3::new(0.0, 0.3, 4.0), Vec3::ZERO, 45.0),
        objects: vec![
            sphere(r, Vec3::new(-1.1, 0.0, 0.0), 0.5, &Material::plain(Vec3::ONE, 0.0, 1.0))?,
            sphere(r, Vec3::new(0.0, 0.0, 0.0), 0.5, &Material::plain(Vec3::new(0.9, 0.8, 0.6), 0.5, 1.0))?,
            sphere(r, Vec3::new(1.1, 0.0, 0.0), 0.5, &Material::plain(Vec3::new(0.6, 0.6, 0.6), 0.9, 0.0))?,
        ],
        environment: Some(environment),
        tonemap: TonemapOperator::None,
        ..RenderScene::default()
    })
}

/// The scene's intensity and rotation are applied at lookup (turned direction, scaled result)
/// instead of baked, so the panel changes them for free: the image must be the baked one.
#[test]
fn live_intensity_and_rotation_match_the_baked_ones() {
    let gpu = GpuTest::new();
    let map = EnvironmentImage::from_fn("lopsided", 512, 256, lopsided_radiance);
    let (intensity, rotation_degrees) = (0.6, 50.0);
    let mut images = Vec::new();
    for (baked, live) in [
        (IblDesc { intensity, rotation_degrees }, (1.0, 0.0)),
        (IblDesc::default(), (intensity, rotation_degrees)),
        (IblDesc::default(), (1.0, 0.0)),
    ] {
        let mut frame = gpu.render(W, H, |r| {
            let id = r.add_environment(&map, &baked)?;
            let look = SceneEnvironment {
                intensity: live.0,
                rotation_degrees: live.1,
                ..SceneEnvironment::new(id, Background::Map)
            };
            three_spheres(r, look)
        });
        let depth = frame.linear("depth").texels;
        images.push((frame.linear("output").texels, depth));
    }
    let [(baked, depth), (live, _), (unturned, _)] = &images[..] else { unreachable!() };
    let (mut surface, mut sky, mut worst, mut mean, mut differs) = (0, 0, 0.0f32, 0.0f32, 0.0f32);
    for i in 0..baked.len() {
        let err = (baked[i] - live[i]).truncate().abs().max_element();
        worst = worst.max(err);
        mean += err;
        differs = differs.max((baked[i] - unturned[i]).truncate().abs().max_element());
        if depth[i].x > 0.0 {
            surface += 1;
        } else {
            sky += 1;
        }
    }
    mean /= baked.len() as f32;
    eprintln!("live vs baked: mean {mean:.5}, worst {worst:.4}; unturned differs by {differs:.3}");
    assert!(surface > 1500 && sky > 5000, "spheres {surface} px, background {sky} px");
    assert!(differs > 0.3, "the unturned, unscaled map must look different (by {differs})");
    // Resampling the turned cube differs from turning the lookup by a texel's interpolation.
    assert!(mean < 0.002 && worst < 0.03, "live vs baked: mean {mean:.5}, worst {worst:.4}");
}

/// A dark map with one bright disc straight ahead (-Z), 20 degrees across.
fn spot_radiance(d: Vec3) -> Vec3 {
    if d.dot(Vec3::NEG_Z) > 10f32.to_radians().cos() {
        Vec3::splat(0.9)
    } else {
        Vec3::splat(0.05)
    }
}

#[test]
fn background_shows_the_map_its_blur_or_the_sky_colour() {
    let gpu = GpuTest::new();
    let map = EnvironmentImage::from_fn("spot", 512, 256, spot_radiance);
    let sky_color = Vec3::new(0.1, 0.2, 0.4);
    let mut centre = Vec::new();
    for background in [Background::Map, Background::Blur, Background::Color] {
        let mut frame = gpu.render(W, H, |r| {
            let id = r.add_environment(&map, &IblDesc::default())?;
            Ok(RenderScene {
                camera: CameraView::look_at(Vec3::ZERO, Vec3::NEG_Z, 45.0),
                environment: Some(SceneEnvironment { background_blur: 1.0, ..SceneEnvironment::new(id, background) }),
                sky_color,
                tonemap: TonemapOperator::None,
                ..RenderScene::default()
            })
        });
        let out = frame.linear("output");
        centre.push((background, out.at(W / 2, H / 2).truncate(), out.at(W / 2, 2).truncate()));
    }
    let [(_, map_centre, map_edge), (_, blur_centre, blur_edge), (_, color_centre, _)] = centre[..] else {
        unreachable!()
    };
    assert!((map_centre - Vec3::splat(0.9)).abs().max_element() < 0.02, "map: the disc at the centre, {map_centre}");
    assert!((map_edge - Vec3::splat(0.05)).abs().max_element() < 0.02, "map: dark outside the disc, {map_edge}");
    // Roughness 1 spreads the disc's light over the hemisphere: dimmer at the centre, brighter out.
    assert!(blur_centre.x < 0.5 * map_centre.x && blur_edge.x > map_edge.x + 0.01, "blur: {blur_centre} / {blur_edge}");
    // The sky gradient: no trace of the disc, the sky colour's hue.
    assert!(color_centre.z > color_centre.x && color_centre.x < 0.5, "color background {color_centre}");
}

/// Direct light as docs/references.md writes Filament's model, in f64.
fn brdf_reference(s: &Surface, l: DVec3, metallic: f64, radiance: f64) -> DVec3 {
    let roughness = s.roughness.clamp(0.089, 1.0);
    let a = roughness * roughness;
    let h = (s.v + l).normalize();
    let nov = s.n.dot(s.v).abs() + 1e-5;
    let nol = s.n.dot(l).clamp(0.0, 1.0);
    let noh = s.n.dot(h).clamp(0.0, 1.0);
    let voh = s.v.dot(h).clamp(0.0, 1.0);
    let f0 = DVec3::splat(0.04).lerp(s.albedo, metallic);
    let f90 = (f0.dot(DVec3::splat(16.5))).clamp(0.0, 1.0);
    let f = f0 + (DVec3::splat(f90) - f0) * (1.0 - voh).powi(5);
    let specular = f * d_ggx(noh, a) * v_smith(nov, nol, a);
    let diffuse = (1.0 - metallic) * s.albedo / PI;
    (diffuse + specular) * radiance * nol
}

#[test]
fn direct_light_matches_a_cpu_evaluation_of_the_brdf() {
    let gpu = GpuTest::new();
    let toward_light = Vec3::new(0.4, 0.5, 0.75).normalize();
    for (albedo, roughness, metallic) in [(Vec3::new(0.8, 0.5, 0.3), 0.35, 0.0), (Vec3::new(0.9, 0.7, 0.4), 0.5, 1.0)] {
        let mut frame = gpu.render(W, H, |r| {
            Ok(RenderScene {
                camera: CameraView::look_at(Vec3::new(0.0, 0.0, 3.2), Vec3::ZERO, 45.0),
                objects: vec![sphere(r, Vec3::ZERO, 1.0, &Material::plain(albedo, roughness, metallic))?],
                lights: vec![Light::directional(-toward_light, Vec3::ONE, 3.0)],
                ..RenderScene::default()
            })
        });
        let images = gbuffer(&mut frame);
        let (mut checked, mut worst, mut report) = (0, 0.0f64, Vec::new());
        for y in (1..H).step_by(4) {
            for x in (1..W).step_by(4) {
                let Some(s) = surface_at(&mut frame, &images, x, y) else { continue };
                if s.n.dot(toward_light.as_dvec3()) < 0.1 || s.n.dot(s.v) < 0.1 {
                    continue;
                }
                let expected = brdf_reference(&s, toward_light.as_dvec3(), f64::from(metallic), 3.0);
                let got = images.hdr[(y * W + x) as usize].truncate().as_dvec3();
                // Relative, with a floor for dark pixels where f16 steps dominate.
                let err = ((got - expected).abs() / expected.max(DVec3::splat(0.05))).max_element();
                worst = worst.max(err);
                checked += 1;
                report.push(format!("({x},{y}): {got:.4} vs {expected:.4}"));
            }
        }
        assert!(checked > 100, "only {checked} pixels checked");
        assert!(worst <= 0.01, "metallic {metallic}: worst relative error {worst:.4}:\n{}", report.join("\n"));
    }
}

/// The DFG table's (A, B) at (NoV, roughness), bilinear between texel centres and clamped at the
/// edges, as the lighting pass's sampler reads it.
fn lut(table: &[Vec4], nov: f64, roughness: f64) -> (f64, f64) {
    let n = DFG_SIZE as f64;
    let (fx, fy) = ((nov * n - 0.5).clamp(0.0, n - 1.0), (roughness * n - 0.5).clamp(0.0, n - 1.0));
    let (x0, y0) = (fx.floor() as u32, fy.floor() as u32);
    let (x1, y1) = ((x0 + 1).min(DFG_SIZE - 1), (y0 + 1).min(DFG_SIZE - 1));
    let (tx, ty) = (fx - f64::from(x0), fy - f64::from(y0));
    let at = |x: u32, y: u32| table[(y * DFG_SIZE + x) as usize].truncate().truncate().as_dvec2();
    let v = at(x0, y0).lerp(at(x1, y0), tx).lerp(at(x0, y1).lerp(at(x1, y1), tx), ty);
    (v.x, v.y)
}

#[test]
fn ambient_occlusion_scales_diffuse_and_occludes_specular_as_lagarde() {
    let gpu = GpuTest::new();
    let uniform = EnvironmentImage::from_fn("white", 64, 32, |_| Vec3::ONE);
    let quarter = [64u8, 64, 64, 255];
    let mut id = None;
    let mut frame = gpu.render(W, H, |r| {
        let e = r.add_environment(&uniform, &IblDesc::default())?;
        id = Some(e);
        let ao =
            r.add_texture(&TextureUpload { name: "ao 1/4", width: 1, height: 1, srgb: false, levels: vec![&quarter] })?;
        let mut material = Material::plain(Vec3::ONE, 0.5, 0.0);
        material.maps.ao = Some(ao);
        Ok(RenderScene {
            camera: CameraView::look_at(Vec3::new(0.0, 0.0, 3.2), Vec3::ZERO, 45.0),
            objects: vec![sphere(r, Vec3::ZERO, 1.0, &material)?],
            environment: lit_by(e),
            ..RenderScene::default()
        })
    });
    let table = texels(&frame.renderer.ibl().read(id.unwrap(), IblImage::Dfg).unwrap());
    let images = gbuffer(&mut frame);
    let ao_target = frame.linear("emissive_ao").texels;
    let (mut checked, mut telling, mut worst, mut report) = (0, 0, 0.0f64, Vec::new());
    for y in (1..H).step_by(4) {
        for x in (1..W).step_by(4) {
            let Some(s) = surface_at(&mut frame, &images, x, y) else { continue };
            let i = (y * W + x) as usize;
            let ao = f64::from(ao_target[i].w);
            let nov = s.n.dot(s.v).clamp(1e-4, 1.0);
            let (a, b) = lut(&table, nov, s.roughness);
            // Fdez-Aguera with F0 = 0.04, f90 = 1, in a uniform environment of radiance 1.
            let (f0, ems) = (0.04, 1.0 - (a + b));
            let fss_ess = f0 * a + b;
            let f_avg = f0 + (1.0 - f0) / 21.0;
            let specular = fss_ess + fss_ess * f_avg / (1.0 - ems * f_avg) * ems;
            let occlusion =
                ((nov + ao).powf((-16.0 * s.roughness * s.roughness - 1.0).exp2()) - 1.0 + ao).clamp(0.0, 1.0);
            let expected = specular * occlusion + (1.0 - specular) * ao;
            let got = f64::from(images.hdr[i].x);
            let err = (got - expected).abs() / expected;
            worst = worst.max(err);
            checked += 1;
            report.push(format!("({x},{y}) NoV {nov:.2} ao {ao:.3}: {got:.4} vs {expected:.4}"));
            // Without specular occlusion (AO on the diffuse term alone) the pixel would be this.
            let unoccluded_specular = specular + (1.0 - specular) * ao;
            if (unoccluded_specular - expected).abs() > 0.05 * expected {
                telling += 1;
            }
        }
    }
    assert!(checked > 100, "only {checked} pixels checked");
    assert!(telling > checked / 4, "only {telling} of {checked} pixels would show a missing specular occlusion");
    assert!(worst <= 0.01, "worst relative error {worst:.4}:\n{}", report.join("\n"));
}
