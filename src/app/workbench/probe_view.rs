//! The Probe section: the pixel under the cursor (or the one a click froze), read back from
//! every target a frame later (`render::probe`), with its depth turned into a world position and
//! a distance from the camera.

use crate::render::probe::ProbeSample;
use crate::render::probe_lighting::ProbeLighting;
use glam::{Mat4, Vec3, Vec4};

/// A probe sample with what follows from the depth.
#[derive(Clone, Debug)]
pub struct ProbeReading {
    pub sample: ProbeSample,
    /// `None` where nothing was drawn (depth 0, the far plane of reverse-Z).
    pub world: Option<Vec3>,
    /// From the camera to `world`.
    pub distance: Option<f32>,
    /// The lighting pass's choices there: the tile's lights and each shadowed sun's cascade.
    pub lighting: Option<ProbeLighting>,
}

#[derive(Default)]
pub struct Probe {
    /// The pixel a click froze the probe at (`None`: it follows the cursor).
    pub frozen: Option<(u32, u32)>,
    pub reading: Option<ProbeReading>,
    /// The frozen pixel's reading was printed (once per freeze, for tests and logs).
    printed: bool,
}

impl Probe {
    /// Freezes the probe at `pixel`, or unfreezes it when it is frozen there already.
    pub fn click(&mut self, pixel: (u32, u32)) {
        self.frozen = if self.frozen == Some(pixel) { None } else { Some(pixel) };
        self.printed = false;
    }

    /// The pixel to read back this frame.
    pub fn target(&self, cursor: Option<(u32, u32)>) -> Option<(u32, u32)> {
        self.frozen.or(cursor)
    }

    /// Takes the renderer's latest sample, read with the camera of this frame; `lighting` gives
    /// the lighting pass's choices for the sampled pixel at its world position.
    pub fn update(
        &mut self,
        sample: Option<ProbeSample>,
        inverse_view_proj: Mat4,
        extent: (u32, u32),
        eye: Vec3,
        lighting: impl FnOnce((u32, u32), Vec3) -> Option<ProbeLighting>,
    ) {
        let Some(sample) = sample else { return };
        let world = (sample.depth > 0.0).then(|| unproject(sample.pixel, sample.depth, inverse_view_proj, extent));
        let lighting = world.and_then(|w| lighting(sample.pixel, w));
        self.reading = Some(ProbeReading { sample, world, distance: world.map(|w| w.distance(eye)), lighting });
        if self.frozen == Some(sample.pixel) && !self.printed {
            self.printed = true;
            if let Some(r) = &self.reading {
                println!("{}", log_line(r));
            }
        }
    }

    /// A ring around the frozen pixel, over the image.
    pub fn marker(&self, ctx: &egui::Context) {
        let Some((x, y)) = self.frozen else { return };
        let ppp = ctx.pixels_per_point();
        let at = egui::pos2((x as f32 + 0.5) / ppp, (y as f32 + 0.5) / ppp);
        let painter = ctx.layer_painter(egui::LayerId::new(egui::Order::Foreground, egui::Id::new("probe marker")));
        painter.circle_stroke(at, 5.0, egui::Stroke::new(1.5, egui::Color32::from_rgb(255, 220, 0)));
    }

    pub fn ui(&self, ui: &mut egui::Ui) {
        let state = match self.frozen {
            Some((x, y)) => format!("frozen at ({x}, {y}); click it again to follow the cursor"),
            None => "follows the cursor; click the image to freeze".into(),
        };
        ui.label(state);
        let Some(r) = &self.reading else {
            ui.label("no sample yet (move the cursor over the image)");
            return;
        };
        let s = &r.sample;
        let v3 = |v: [f32; 3]| format!("{:.2} {:.2} {:.2}", v[0], v[1], v[2]);
        egui::Grid::new("probe").num_columns(2).striped(true).show(ui, |ui| {
            let mut row = |name: &str, value: String| {
                ui.label(name);
                ui.monospace(value);
                ui.end_row();
            };
            row("pixel", format!("{} {}", s.pixel.0, s.pixel.1));
            row("depth (rev. Z)", format!("{:.6}", s.depth));
            row("distance", r.distance.map_or("sky".into(), |d| format!("{d:.3}")));
            row("world", r.world.map_or("sky".into(), |w| v3(w.to_array())));
            row("normal", v3(s.normal));
            row("albedo", v3(s.albedo));
            row("roughness", format!("{:.3}", s.roughness));
            row("metallic", format!("{:.3}", s.metallic));
            row("AO mat. / SSAO", format!("{:.3} {:.3}", s.material_ao, s.ssao));
            row("emissive", v3(s.emissive));
            row("HDR (linear)", v3(s.hdr));
            row("final sRGB", format!("{} {} {}", s.output[0], s.output[1], s.output[2]));
            if let Some(l) = &r.lighting {
                row("light tile", format!("{} {}", l.tile.0, l.tile.1));
                row("tile lights", light_list(&l.tile_lights));
                for c in &l.cascades {
                    row(&format!("cascade (light {})", c.light), cascade_text(c));
                }
            }
        });
    }
}

/// Light indices as `0 2 5` (`none` for an empty tile).
fn light_list(lights: &[u32]) -> String {
    if lights.is_empty() {
        return "none".into();
    }
    lights.iter().map(u32::to_string).collect::<Vec<_>>().join(" ")
}

/// `1`, `1 (+0.40 of 2)` inside a blend band, or `beyond` past the last cascade.
fn cascade_text(c: &crate::render::probe_lighting::CascadeChoice) -> String {
    match c.cascade {
        None => "beyond".into(),
        Some(i) if c.blend_next > 0.0 => format!("{i} (+{:.2} of {})", c.blend_next, i + 1),
        Some(i) => i.to_string(),
    }
}

/// The world position of `pixel` (top-left origin, its centre) at reverse-Z `depth`.
pub fn unproject(pixel: (u32, u32), depth: f32, inverse_view_proj: Mat4, (w, h): (u32, u32)) -> Vec3 {
    let x = (pixel.0 as f32 + 0.5) / w.max(1) as f32 * 2.0 - 1.0;
    // The negative-height viewport puts NDC +Y at the top row.
    let y = 1.0 - (pixel.1 as f32 + 0.5) / h.max(1) as f32 * 2.0;
    let p = inverse_view_proj * Vec4::new(x, y, depth, 1.0);
    p.truncate() / p.w
}

/// One line a test can parse: `probe: pixel X Y depth D distance L world X Y Z normal ...`,
/// ending `tile X Y lights [I ...] cascades [LIGHT:CASCADE ...]` (`-` beyond the last).
fn log_line(r: &ProbeReading) -> String {
    let s = &r.sample;
    let lighting = r.lighting.as_ref().map_or(" tile - - lights [] cascades []".into(), |l| {
        let cascades: Vec<String> = l
            .cascades
            .iter()
            .map(|c| format!("{}:{}", c.light, c.cascade.map_or("-".into(), |i| i.to_string())))
            .collect();
        format!(
            " tile {} {} lights [{}] cascades [{}]",
            l.tile.0,
            l.tile.1,
            light_list(&l.tile_lights),
            cascades.join(" ")
        )
    });
    let v = |a: [f32; 3]| format!("{:.4} {:.4} {:.4}", a[0], a[1], a[2]);
    let world = r.world.map_or([f32::NAN; 3], |w| w.to_array());
    format!(
        "probe: pixel {} {} depth {:.6} distance {:.4} world {} normal {} albedo {} roughness {:.4} metallic {:.4} ao {:.4} ssao {:.4} hdr {} srgb {} {} {}{}",
        s.pixel.0,
        s.pixel.1,
        s.depth,
        r.distance.unwrap_or(f32::NAN),
        v(world),
        v(s.normal),
        v(s.albedo),
        s.roughness,
        s.metallic,
        s.material_ao,
        s.ssao,
        v(s.hdr),
        s.output[0],
        s.output[1],
        s.output[2],
        lighting
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::CameraView;

    #[test]
    fn unprojecting_a_projected_point_gives_it_back() {
        let camera = CameraView::look_at(Vec3::new(1.0, 2.0, 5.0), Vec3::ZERO, 60.0);
        let (w, h) = (320u32, 180u32);
        let vp = camera.view_projection(w as f32 / h as f32);
        let point = Vec3::new(0.3, -0.2, 0.4);
        let clip = vp * point.extend(1.0);
        let ndc = clip.truncate() / clip.w;
        // The pixel whose centre the point projects to, exactly (choose the point from it).
        let px = (((ndc.x + 1.0) / 2.0 * w as f32) - 0.5, ((1.0 - ndc.y) / 2.0 * h as f32) - 0.5);
        let pixel = (px.0.round() as u32, px.1.round() as u32);
        let back = unproject(pixel, ndc.z, vp.inverse(), (w, h));
        // Within the half-pixel rounding, at this distance.
        assert!(back.distance(point) < 0.02, "{back} vs {point}");
    }
}
