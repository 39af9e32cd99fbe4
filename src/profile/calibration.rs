//! The calibration beside the per-pass table (`piazza profile --calibrate`): each floor pass's
//! statistics and what it touches per pixel, and every frame pass as a multiple of the copy
//! floor at the same size.

use super::report::{PassStats, Stat};
use super::stats::summarize;
use crate::render::calibrate::{CalibrationPass, COPY_FLOOR};
use std::fmt::Write as _;

/// One floor pass in the report.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct FloorPass {
    pub name: String,
    #[serde(flatten)]
    pub stat: Stat,
    pub bytes_read_per_pixel: u32,
    pub bytes_written_per_pixel: u32,
    pub taps: u32,
    /// median / the copy floor's median.
    pub x_copy: f64,
}

/// A frame pass (or sub-pass) against the copy floor.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct PassMultiple {
    pub name: String,
    pub median_ms: f64,
    pub x_copy: f64,
}

/// `calibration` in the profile's JSON.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Calibration {
    pub repeats: usize,
    /// The median of `copy/rgba16f_to_rgba16f`: one RGBA16F texel read and one written per pixel.
    pub copy_floor_ms: f64,
    pub floors: Vec<FloorPass>,
    /// Every pass of the profiled frame, depth first, as a multiple of the copy floor.
    pub passes: Vec<PassMultiple>,
}

impl Calibration {
    /// Statistics of the floor passes, and `frame` (the report's pass tree) against the floor.
    pub fn new(measured: &[CalibrationPass], frame: &[PassStats]) -> Calibration {
        let stat_of = |p: &CalibrationPass| summarize(&p.samples_ms).map(Stat::from).unwrap_or_default();
        let floor = measured.iter().find(|p| p.name == COPY_FLOOR).map_or(0.0, |p| stat_of(p).median_ms);
        let x = |ms: f64| if floor > 0.0 { ms / floor } else { 0.0 };
        let floors = measured
            .iter()
            .map(|p| {
                let stat = stat_of(p);
                FloorPass {
                    name: p.name.clone(),
                    stat,
                    bytes_read_per_pixel: p.bytes_read_per_pixel,
                    bytes_written_per_pixel: p.bytes_written_per_pixel,
                    taps: p.taps,
                    x_copy: x(stat.median_ms),
                }
            })
            .collect();
        let mut passes = Vec::new();
        fn walk(out: &mut Vec<PassMultiple>, passes: &[PassStats], x: &dyn Fn(f64) -> f64) {
            for p in passes {
                out.push(PassMultiple {
                    name: p.name.clone(),
                    median_ms: p.stat.median_ms,
                    x_copy: x(p.stat.median_ms),
                });
                walk(out, &p.children, x);
            }
        }
        walk(&mut passes, frame, &x);
        let repeats = measured.iter().map(|p| p.samples_ms.len()).max().unwrap_or(0);
        Calibration { repeats, copy_floor_ms: floor, floors, passes }
    }

    /// The floor table, then the frame's passes as multiples of the copy floor.
    pub fn table(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(
            out,
            "{:<28} {:>9} {:>9} {:>7} {:>7} {:>5} {:>7}",
            "floor (GPU)", "median ms", "p95 ms", "read B", "write B", "taps", "x copy"
        );
        for f in &self.floors {
            let _ = writeln!(
                out,
                "{:<28} {:>9.3} {:>9.3} {:>7} {:>7} {:>5} {:>7.2}",
                f.name,
                f.stat.median_ms,
                f.stat.p95_ms,
                f.bytes_read_per_pixel,
                f.bytes_written_per_pixel,
                f.taps,
                f.x_copy
            );
        }
        let _ = writeln!(out, "{:<28} {:>9} {:>7}", "pass vs copy floor", "median ms", "x copy");
        for p in &self.passes {
            let depth = p.name.matches('/').count();
            let leaf = p.name.rsplit('/').next().unwrap_or(&p.name);
            let _ =
                writeln!(out, "{:<28} {:>9.3} {:>7.2}", format!("{}{leaf}", "  ".repeat(depth)), p.median_ms, p.x_copy);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn passes_are_multiples_of_the_copy_floor_median() {
        let floor = |name: &str, samples: Vec<f64>| CalibrationPass {
            name: name.into(),
            bytes_read_per_pixel: 8,
            bytes_written_per_pixel: 8,
            taps: 1,
            samples_ms: samples,
        };
        let measured = [floor("null/r8", vec![1.0, 1.0, 1.0]), floor(COPY_FLOOR, vec![2.0, 9.0, 2.0])];
        let stat = |ms| Stat { median_ms: ms, p95_ms: ms, max_ms: ms };
        let child = PassStats {
            name: "post/fxaa".into(),
            stat: stat(3.0),
            share: 0.5,
            children: vec![],
            cpu: None,
            pipeline: None,
        };
        let frame = [PassStats {
            name: "post".into(),
            stat: stat(6.0),
            share: 1.0,
            children: vec![child],
            cpu: None,
            pipeline: None,
        }];
        let c = Calibration::new(&measured, &frame);
        assert_eq!(c.copy_floor_ms, 2.0);
        assert_eq!(c.repeats, 3);
        assert_eq!(c.floors[0].x_copy, 0.5);
        assert_eq!(
            c.passes.iter().map(|p| (p.name.as_str(), p.x_copy)).collect::<Vec<_>>(),
            [("post", 3.0), ("post/fxaa", 1.5)]
        );
        let table = c.table();
        assert!(table.contains("  fxaa"), "{table}");
    }
}
