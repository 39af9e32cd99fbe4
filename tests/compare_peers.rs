//! `piazza::compare` is the Render-Fidelity generator's metric: it recomputes the peers' scores
//! in `tests/data/gltf/peer_spread.json` (each peer's golden thumbnail as the candidate
//! against the Sample Viewer's, computed there by an independent numpy implementation) from the
//! goldens themselves, both ways (the metric is asymmetric: it counts the candidate's opaque
//! pixels), to 0.1 dB, and FLIP's mean to 0.005.

use piazza::compare::{compare, rf_metric, RgbaImage};
use piazza::testing::data::gltf_data;
use serde_json::Value;
use std::path::Path;

const DB_TOLERANCE: f64 = 0.1;
const FLIP_TOLERANCE: f64 = 0.005;

fn load(dir: &Path, model: &str, renderer: &str) -> RgbaImage {
    RgbaImage::load_png(&dir.join(format!("goldens/{model}/{renderer}.png"))).unwrap_or_else(|e| panic!("{e}"))
}

fn number(v: &Value, what: &str) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("peer_spread.json: {what} is not a number"))
}

#[test]
fn render_fidelity_metric_reproduces_every_peer_score_from_the_goldens() {
    let dir = gltf_data();
    let spread: Value = serde_json::from_slice(&std::fs::read(dir.join("peer_spread.json")).unwrap()).unwrap();
    let reference = spread["reference"].as_str().unwrap();
    let mut checked = 0;
    for (model, peers) in spread["results"].as_object().unwrap() {
        let golden = load(&dir, model, reference);
        for (peer, want) in peers.as_object().unwrap() {
            if !dir.join(format!("goldens/{model}/{peer}.png")).is_file() {
                continue; // peer_spread.json scores peers whose thumbnails are not shipped
            }
            let candidate = load(&dir, model, peer);
            let forward = rf_metric::score(&candidate, &golden).unwrap();
            let reverse = rf_metric::score(&golden, &candidate).unwrap();
            let (db, db_reverse) = (number(&want["dB"], "dB"), number(&want["dB_reverse"], "dB_reverse"));
            assert!(
                (forward.db() - db).abs() <= DB_TOLERANCE,
                "{model}/{peer}: {:.3} dB, peer_spread.json says {db}",
                forward.db()
            );
            assert!(
                (reverse.db() - db_reverse).abs() <= DB_TOLERANCE,
                "{model}/{peer} reversed: {:.3} dB, peer_spread.json says {db_reverse}",
                reverse.db()
            );
            assert_eq!(forward.counted as f64, number(&want["px"], "px"), "{model}/{peer}: counted pixels");
            checked += 1;
        }
    }
    // 13 models x filament, model-viewer, blender-cycles.
    assert!(checked >= 39, "only {checked} peer scores had thumbnails to check");
}

#[test]
fn flip_mean_reproduces_peer_scores() {
    let dir = gltf_data();
    let spread: Value = serde_json::from_slice(&std::fs::read(dir.join("peer_spread.json")).unwrap()).unwrap();
    let reference = spread["reference"].as_str().unwrap();
    for (model, peer) in
        [("MetalRoughSpheresNoTextures", "filament"), ("Avocado", "model-viewer"), ("Suzanne", "blender-cycles")]
    {
        let (result, map) = compare(&load(&dir, model, peer), &load(&dir, model, reference)).unwrap();
        let want = number(&spread["results"][model][peer]["flip_mean"], "flip_mean");
        assert!(
            (result.flip_mean as f64 - want).abs() <= FLIP_TOLERANCE,
            "{model}/{peer}: FLIP mean {:.4}, peer_spread.json says {want}",
            result.flip_mean
        );
        assert_eq!(map.heat_map_rgba8().len(), map.error.len() * 4);
    }
}
