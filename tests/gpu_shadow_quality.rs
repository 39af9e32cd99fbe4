//! Shadow quality on pixels (issue #24): open floor under a low sun keeps all its light in every
//! cascade (no acne), a shadow edge crossing the map's texels diagonally is a straight, monotonic
//! ramp (no stair-steps), a resting box's shadow starts at its foot (no peter-panning), and with
//! `soft` the penumbra widens away from the contact point (PCSS) while without it the width is the
//! PCF kernel's.

use glam::{Mat4, Quat, Vec3};
use piazza::assets::builtin_mesh;
use piazza::render::scene_input::{ShadowSettings, SoftShadows};
use piazza::render::{CameraView, DrawObject, Light, LightKind, Material, RenderScene, Renderer};
use piazza::testing::pixels::luminance;
use piazza::testing::{GpuTest, LinearImage, Rendered};
use piazza::vk::VkResult;

fn object(r: &mut Renderer, mesh: &str, world: Mat4) -> VkResult<DrawObject> {
    let mesh = r.add_mesh(&builtin_mesh(mesh).unwrap())?;
    let material = r.add_material("grey", &Material::plain(Vec3::splat(0.7), 0.9, 0.0))?;
    Ok(DrawObject { mesh, world, material, index_range: None, cast_shadows: true })
}

fn shadowed(mut light: Light) -> Light {
    light.shadows = true;
    light
}

/// A sun `elevation` degrees above the horizon, shining towards `azimuth` degrees (0: -Z).
/// `light` with its shadows switched and its soft-shadow size set.
fn with_shadows(mut light: Light, shadows: bool, soft: Option<SoftShadows>) -> Light {
    (light.shadows, light.soft) = (shadows, soft);
    light
}

fn sun(elevation: f32, azimuth: f32) -> Light {
    let (e, a) = (elevation.to_radians(), azimuth.to_radians());
    Light::directional(Vec3::new(-a.sin() * e.cos(), -e.sin(), -a.cos() * e.cos()), Vec3::ONE, 3.0)
}

fn spot(position: Vec3, target: Vec3) -> Light {
    let cone = LightKind::Spot { range: 30.0, inner_angle: 35f32.to_radians(), outer_angle: 45f32.to_radians() };
    Light::new(cone, position, (target - position).normalize(), Vec3::ONE, 40.0)
}

/// No ambient light: a pixel's radiance is then exactly its direct light times its visibility.
fn scene(camera: CameraView, objects: Vec<DrawObject>, light: Light, shadows: ShadowSettings) -> RenderScene {
    RenderScene { camera, objects, lights: vec![light], ambient: Vec3::ZERO, shadows, ..RenderScene::default() }
}

fn settings(map_size: u32, cascades: u32, distance: f32) -> ShadowSettings {
    ShadowSettings { map_size, cascades, filter: 2, distance }
}

/// Per pixel, the radiance with shadows over the radiance without (1 where the floor is lit, 0
/// in full shadow; NaN where the light does not reach even without shadows, such as the sky or
/// a face turned away), and the frame with shadows. Dividing by the
/// same scene without shadows takes out every falloff and angle term.
struct Visibility {
    frame: Rendered,
    width: u32,
    values: Vec<f32>,
}

impl Visibility {
    fn render(gpu: &GpuTest, w: u32, h: u32, build: impl Fn(&mut Renderer, bool) -> VkResult<RenderScene>) -> Self {
        let mut with = gpu.render(w, h, |r| build(r, true));
        let mut without = gpu.render(w, h, |r| build(r, false));
        let (a, b) = (with.linear("hdr"), without.linear("hdr"));
        let values = a
            .texels
            .iter()
            .zip(&b.texels)
            .map(|(&s, &u)| if luminance(u) > 1e-4 { luminance(s) / luminance(u) } else { f32::NAN })
            .collect();
        Visibility { frame: with, width: w, values }
    }

    fn at(&self, x: u32, y: u32) -> f32 {
        self.values[(y * self.width + x) as usize]
    }

    /// At the pixel holding world point `p`.
    fn at_point(&self, p: Vec3) -> f32 {
        let (x, y) = self.frame.project(p);
        self.at(x as u32, y as u32)
    }
}

fn percentile(mut v: Vec<f32>, p: f32) -> f32 {
    v.sort_by(f32::total_cmp);
    v[((v.len() - 1) as f32 * p).round() as usize]
}

// ---------------------------------------------------------------------------------------------
// Acne

/// The 2nd percentile of the visibility over the floor pixels (not the sky) in a row range.
fn kept_light(vis: &Visibility, sky: &LinearImage, rows: std::ops::Range<u32>) -> Option<f32> {
    let mut kept = Vec::new();
    for y in rows.start..rows.end.min(sky.height) {
        for x in 0..vis.width {
            if luminance(sky.at(x, y)) > 1e-3 {
                kept.push(vis.at(x, y));
            }
        }
    }
    assert!(kept.iter().all(|v| !v.is_nan()), "every floor pixel is lit without shadows");
    (kept.len() >= 20).then(|| percentile(kept, 0.02))
}

#[test]
fn a_low_sun_leaves_a_receding_floor_free_of_acne_in_every_cascade() {
    let gpu = GpuTest::new();
    let (w, h) = (320, 180);
    // Eye 2 m above a floor 600 m across, looking 6 degrees down: the floor recedes from 3 m to
    // past the last cascade (100 m) towards the horizon. Nothing else casts.
    let camera = CameraView::look_at(Vec3::new(0.0, 2.0, 0.0), Vec3::new(0.0, 0.0, -20.0), 50.0);
    for (elevation, azimuth) in [(20.0, 40.0), (25.0, 160.0), (22.0, -90.0)] {
        let mut vis = Visibility::render(&gpu, w, h, |r, shadows| {
            let floor = object(r, "plane", Mat4::from_scale(Vec3::splat(600.0)))?;
            Ok(scene(
                camera,
                vec![floor],
                with_shadows(sun(elevation, azimuth), shadows, None),
                settings(512, 4, 100.0),
            ))
        });
        // The frame's own radiance marks the floor: the sky is black with no ambient light.
        let floor = vis.frame.linear("hdr");
        let mut bands = 0;
        let mut worst = f32::INFINITY;
        for y0 in (0..h).step_by(20) {
            if let Some(kept) = kept_light(&vis, &floor, y0..y0 + 20) {
                bands += 1;
                worst = worst.min(kept);
                assert!(kept >= 0.99, "sun {elevation}/{azimuth}: rows {y0}..{}: 2nd percentile {kept}", y0 + 20);
            }
        }
        assert!(bands >= 5, "the floor fills at least five bands ({bands})");
        // Centred on each cascade's far split (where the blend with the next cascade ends) and on
        // the start of that blend, wherever it is on screen.
        let views = vis.frame.renderer.shadow_plan().views.clone();
        let forward = (Vec3::new(0.0, 0.0, -20.0) - Vec3::new(0.0, 2.0, 0.0)).normalize();
        let up = forward.cross(Vec3::Y).cross(forward).normalize();
        let mut boundaries = 0;
        let mut previous = 0.0;
        for view in &views[..views.len() - 1] {
            let split = view.params.y;
            for distance in [split - 0.1 * (split - previous), split] {
                // The floor point straight ahead at this view distance.
                let t = -(2.0 + distance * forward.y) / up.y;
                let p = Vec3::new(0.0, 2.0, 0.0) + forward * distance + up * t;
                let (_, row) = vis.frame.project(p);
                if !(10.0..(h - 10) as f32).contains(&row) {
                    continue;
                }
                let rows = row as u32 - 10..row as u32 + 10;
                let kept = kept_light(&vis, &floor, rows.clone()).expect("floor at a cascade boundary");
                boundaries += 1;
                worst = worst.min(kept);
                assert!(
                    kept >= 0.99,
                    "sun {elevation}/{azimuth}: cascade boundary {distance} m (rows {rows:?}): {kept}"
                );
            }
            previous = split;
        }
        assert!(boundaries >= 4, "at least four boundary bands on screen ({boundaries})");
        eprintln!(
            "sun {elevation}/{azimuth}: worst 2nd percentile {worst} over {bands} bands and {boundaries} boundaries"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Smooth penumbrae

/// Where a shadow `light` casts the point `q` onto the floor (y = 0).
fn shadow_on_floor(light: &Light, q: Vec3) -> Vec3 {
    match light.kind {
        LightKind::Directional => q + light.direction * (q.y / -light.direction.y),
        _ => light.position + (q - light.position) * (light.position.y / (light.position.y - q.y)),
    }
}

/// The 50% crossings of the shadow edge cast by the segment `a`-`b`, row by row along its middle
/// 60%, each row walked from the lit side (lower x) into the shadow; asserts that each row's
/// profile falls monotonically from lit to shadowed.
fn edge_crossings(vis: &Visibility, light: &Light, a: Vec3, b: Vec3) -> Vec<(f32, f32)> {
    let frame = &vis.frame;
    let (fa, fb) = (frame.project(shadow_on_floor(light, a)), frame.project(shadow_on_floor(light, b)));
    let (y0, y1) = (fa.1.min(fb.1), fa.1.max(fb.1));
    let (from, to) = ((y0 + 0.2 * (y1 - y0)).ceil() as u32, (y1 - 0.2 * (y1 - y0)) as u32);
    let mut crossings = Vec::new();
    for y in from..=to {
        // The edge's expected column in this row (pixel centres at +0.5).
        let t = (y as f32 + 0.5 - fa.1) / (fb.1 - fa.1);
        let x_edge = fa.0 + t * (fb.0 - fa.0);
        let window: Vec<f32> = (0..32).map(|i| vis.at((x_edge as i32 - 16 + i) as u32, y)).collect();
        assert!(window[0] > 0.97 && window[31] < 0.03, "row {y}: the window spans lit to shadow: {window:?}");
        for pair in window.windows(2) {
            assert!(pair[1] <= pair[0] + 1e-3, "row {y}: the profile across the edge is not monotonic: {window:?}");
        }
        let i = window.iter().position(|&v| v < 0.5).unwrap();
        let f = (window[i - 1] - 0.5) / (window[i - 1] - window[i]);
        crossings.push(((x_edge as i32 - 16 + i as i32 - 1) as f32 + 0.5 + f, y as f32 + 0.5));
    }
    crossings
}

/// Root mean square distance (in x) of `points` from their least-squares line x = a y + b.
fn rms_from_line(points: &[(f32, f32)]) -> f32 {
    let n = points.len() as f64;
    let (sy, sx) = points.iter().fold((0.0, 0.0), |(sy, sx), &(x, y)| (sy + y as f64, sx + x as f64));
    let (my, mx) = (sy / n, sx / n);
    let (syy, sxy) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), &(x, y)| (a + (y as f64 - my).powi(2), b + (y as f64 - my) * (x as f64 - mx)));
    let slope = sxy / syy;
    let ss = points.iter().map(|&(x, y)| (x as f64 - (mx + slope * (y as f64 - my))).powi(2)).sum::<f64>();
    (ss / n).sqrt() as f32
}

#[test]
fn a_shadow_edge_across_the_texels_is_a_straight_monotonic_ramp() {
    let gpu = GpuTest::new();
    // A 3 x 1 x 3 box turned 30 degrees about Y, seen from above; the light is on the +X side, so
    // the shadow of the top face's edge from corner (-1, -1) to (-1, +1) (in the box's frame)
    // bounds the shadow on the lit (-X) side and runs diagonally across the map's texels.
    let rotation = Quat::from_rotation_y(30f32.to_radians());
    let box_world = Mat4::from_scale_rotation_translation(Vec3::new(3.0, 1.0, 3.0), rotation, Vec3::new(0.0, 0.5, 0.0));
    let corner = |x: f32, z: f32| box_world.transform_point3(Vec3::new(0.5 * x, 0.5, 0.5 * z));
    let lights = [
        // One cascade over 30 m: texels of about 2.5 pixels, so steps would show.
        ("directional", sun(45.0, 90.0), settings(512, 1, 30.0)),
        ("spot", spot(Vec3::new(3.0, 4.0, 0.5), Vec3::new(-1.0, 0.0, 0.5)), settings(256, 1, 30.0)),
        ("point", Light::point(Vec3::new(3.0, 4.0, 0.5), 30.0, Vec3::ONE, 40.0), settings(256, 1, 30.0)),
    ];
    for (name, light, shadow_settings) in lights {
        let light = shadowed(light);
        let (a, b) = (corner(-1.0, -1.0), corner(-1.0, 1.0));
        let target = (shadow_on_floor(&light, a) + shadow_on_floor(&light, b)) * 0.5;
        let camera = CameraView::look_at(target + Vec3::new(0.0, 8.0, 0.01), target, 30.0);
        let vis = Visibility::render(&gpu, 160, 160, |r, shadows| {
            let floor = object(r, "plane", Mat4::from_scale(Vec3::splat(40.0)))?;
            let block = object(r, "cube", box_world)?;
            Ok(scene(camera, vec![floor, block], with_shadows(light, shadows, light.soft), shadow_settings))
        });
        let crossings = edge_crossings(&vis, &light, a, b);
        assert!(crossings.len() >= 40, "{name}: {} rows measured", crossings.len());
        let rms = rms_from_line(&crossings);
        eprintln!("{name}: 50% crossings over {} rows lie {rms:.3} px RMS from a line", crossings.len());
        assert!(rms <= 0.25, "{name}: the 50% crossings lie {rms} px RMS from a straight line (stair-steps)");
    }
}

// ---------------------------------------------------------------------------------------------
// Peter-panning

#[test]
fn a_resting_box_has_no_light_gap_under_its_shadow() {
    let gpu = GpuTest::new();
    // A box 0.1 m thin (x), 1 m tall and 1.5 m wide on the floor, lit low from +X: its shadow
    // must start at its -X face. Thin, so that a bias moving receivers more than about 0.1 m
    // towards the light (past the box) would open a lit gap there.
    let lights = [
        ("directional", sun(25.0, 90.0)),
        ("spot", spot(Vec3::new(4.0, 2.3, 0.0), Vec3::new(0.0, 0.3, 0.0))),
        ("point", Light::point(Vec3::new(3.5, 2.0, 0.0), 30.0, Vec3::ONE, 40.0)),
    ];
    let slab =
        Mat4::from_scale_rotation_translation(Vec3::new(0.1, 1.0, 1.5), Quat::IDENTITY, Vec3::new(0.0, 0.5, 0.0));
    for (name, light) in lights {
        let light = shadowed(light);
        let camera = CameraView::look_at(Vec3::new(-1.0, 5.0, 0.01), Vec3::new(-1.0, 0.0, 0.0), 30.0);
        let vis = Visibility::render(&gpu, 128, 128, |r, shadows| {
            let floor = object(r, "plane", Mat4::from_scale(Vec3::splat(30.0)))?;
            let block = object(r, "cube", slab)?;
            Ok(scene(camera, vec![floor, block], with_shadows(light, shadows, light.soft), settings(512, 4, 100.0)))
        });
        assert!(vis.at_point(Vec3::new(-1.5, 0.0, 1.25)) > 0.97, "{name}: the floor beside the shadow is lit");
        for z in [-0.5, 0.0, 0.5] {
            for step in 0..24 {
                // From 3 cm (1.5 pixels) off the box to half a metre into the shadow.
                let d = 0.03 + 0.02 * step as f32;
                let v = vis.at_point(Vec3::new(-0.05 - d, 0.0, z));
                assert!(v < 0.1, "{name}: the floor {d:.2} m from the box's foot (z {z}) is lit ({v:.3} of lit)");
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Contact-hardening soft shadows

/// The 10%-90% width (world units, across z) of the shadow edge of a post at floor x = `x`,
/// averaged over the post's two long edges and five columns around `x`.
fn penumbra_width(vis: &Visibility, x: f32, half_width: f32) -> f32 {
    let frame = &vis.frame;
    let metres_per_row = {
        let (_, a) = frame.project(Vec3::new(x, 0.0, 0.0));
        let (_, b) = frame.project(Vec3::new(x, 0.0, 1.0));
        1.0 / (b - a).abs()
    };
    let (column, centre_row) = frame.project(Vec3::new(x, 0.0, 0.0));
    let reach = ((half_width + 0.6) / metres_per_row) as i32;
    let mut widths = Vec::new();
    for dx in -2..=2 {
        let col = (column as i32 + dx) as u32;
        for direction in [-1i32, 1] {
            // From the shadow's centre line outwards into the light.
            let profile: Vec<f32> =
                (0..reach).map(|i| vis.at(col, (centre_row as i32 + direction * i) as u32)).collect();
            assert!(profile[reach as usize - 1] > 0.97, "column {col}: the profile ends in the light: {profile:?}");
            assert!(profile[0] < 0.1, "column {col}: the profile starts in the shadow: {profile:?}");
            let crossing = |level: f32| {
                let i = profile.iter().position(|&v| v >= level).unwrap();
                i as f32 - 1.0 + (level - profile[i - 1]) / (profile[i] - profile[i - 1])
            };
            widths.push((crossing(0.9) - crossing(0.1)) * metres_per_row);
        }
    }
    widths.iter().sum::<f32>() / widths.len() as f32
}

#[test]
fn soft_shadows_harden_at_contact_and_widen_with_distance() {
    let gpu = GpuTest::new();
    // A post 4 m tall and 0.8 m across (z), a sun 45 degrees up from +X with an angular diameter
    // of 4 degrees: its shadow runs along -X, and the penumbra of its long edges grows as
    // 2 tan(2 degrees) times the distance along the light from the post.
    let post =
        Mat4::from_scale_rotation_translation(Vec3::new(0.3, 4.0, 0.8), Quat::IDENTITY, Vec3::new(0.0, 2.0, 0.0));
    let camera = CameraView::look_at(Vec3::new(-1.75, 7.0, 0.01), Vec3::new(-1.75, 0.0, 0.0), 35.0);
    let (near_x, far_x) = (-0.6, -3.0);
    let widths = |soft: Option<f32>| {
        let vis = Visibility::render(&gpu, 320, 180, |r, shadows| {
            let floor = object(r, "plane", Mat4::from_scale(Vec3::splat(40.0)))?;
            let post = object(r, "cube", post)?;
            let light = with_shadows(sun(45.0, 90.0), shadows, soft.map(|d| SoftShadows { size: d.to_radians() }));
            Ok(scene(camera, vec![floor, post], light, settings(512, 2, 10.0)))
        });
        let plan = &vis.frame.renderer.shadow_plan().views;
        // The floor here lies in the second cascade (2 to 10 m from the camera).
        assert!(plan[0].params.y < 6.0 && plan[1].params.y >= 10.0, "cascade splits {:?}", plan);
        let texel = plan[1].params.x;
        (penumbra_width(&vis, near_x, 0.4), penumbra_width(&vis, far_x, 0.4), texel)
    };
    let (hard_near, hard_far, texel) = widths(None);
    let (soft_near, soft_far, _) = widths(Some(4.0));
    eprintln!(
        "penumbra 10-90% widths (m): PCF {hard_near:.3} / {hard_far:.3}, PCSS {soft_near:.3} / {soft_far:.3}; texel {texel:.4} m"
    );
    // `soft` off: the fixed PCF tent of half-width 3 texels (filter 2) everywhere, whose step
    // response rises from 10% to 90% over 2 (1 - sqrt(0.2)) = 1.106 half-widths.
    let pcf = 1.106 * 3.0 * texel;
    for w in [hard_near, hard_far] {
        assert!((0.7 * pcf..1.4 * pcf).contains(&w), "PCF penumbra {w} m, the tent gives {pcf} m");
    }
    // PCSS: narrow at the foot, wide away from it. Along the light the far edge is
    // 2.85 / cos(45) = 4.03 m from the post, so its tent half-width is tan(2) 4.03 m.
    assert!(soft_far > 2.0 * soft_near, "PCSS widens away from contact: {soft_near} -> {soft_far}");
    let expected = 1.106 * 2f32.to_radians().tan() * 4.03;
    assert!(
        (0.6 * expected..1.5 * expected).contains(&soft_far),
        "PCSS far penumbra {soft_far} m, expected {expected}"
    );
    assert!(soft_near < 1.5 * pcf, "at the foot PCSS is at least as hard as PCF: {soft_near} vs {pcf}");
}

#[test]
fn a_spot_lights_soft_shadow_widens_with_distance_from_the_caster() {
    let gpu = GpuTest::new();
    // The same post under a spot light 0.5 m across, up and to the right: the penumbra is
    // size (d_receiver - d_blocker) / d_blocker, measured along the spot's axis.
    let post =
        Mat4::from_scale_rotation_translation(Vec3::new(0.3, 4.0, 0.8), Quat::IDENTITY, Vec3::new(0.0, 2.0, 0.0));
    let camera = CameraView::look_at(Vec3::new(-1.75, 7.0, 0.01), Vec3::new(-1.75, 0.0, 0.0), 35.0);
    let (position, target) = (Vec3::new(6.0, 6.0, 0.0), Vec3::new(-1.5, 0.0, 0.0));
    let size = 0.5;
    let vis = Visibility::render(&gpu, 320, 180, |r, shadows| {
        let floor = object(r, "plane", Mat4::from_scale(Vec3::splat(40.0)))?;
        let post = object(r, "cube", post)?;
        let light = with_shadows(spot(position, target), shadows, Some(SoftShadows { size }));
        Ok(scene(camera, vec![floor, post], light, settings(512, 1, 10.0)))
    });
    let axis = (target - position).normalize();
    // Depth along the axis of the floor point at x and of where its ray passes the post's edge.
    let penumbra = |x: f32| {
        let receiver = Vec3::new(x, 0.0, 0.0);
        let t = (position.x - 0.15) / (position.x - x);
        let blocker = position + (receiver - position) * t;
        let (d_r, d_b) = ((receiver - position).dot(axis), (blocker - position).dot(axis));
        size * (d_r - d_b) / d_b
    };
    let (near, far) = (penumbra_width(&vis, -0.6, 0.45), penumbra_width(&vis, -3.0, 0.65));
    let expected = 1.106 * 0.5 * penumbra(-3.0);
    eprintln!("spot PCSS 10-90% widths (m): {near:.3} / {far:.3}; expected far {expected:.3}");
    assert!(far > 2.0 * near, "the spot's penumbra widens away from contact: {near} -> {far}");
    assert!((0.6 * expected..1.5 * expected).contains(&far), "far penumbra {far} m, expected {expected}");
}
