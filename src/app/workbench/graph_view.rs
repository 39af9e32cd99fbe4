//! The Frame graph section: the last frame's passes in order, what each reads and writes (a
//! read of last frame's contents marked), and the resources with their lifetimes, sizes and the
//! block of memory they share, as `piazza graph` prints them.

use crate::render::graph::export::edge_list;
use crate::render::graph::GraphView;
use crate::render::passes::GraphStats;

/// The section's body; `view` is `None` until a frame was recorded with the panel open.
pub fn ui(ui: &mut egui::Ui, view: Option<&GraphView>, stats: &GraphStats) {
    let Some(view) = view else {
        ui.small("(the next frame's graph)");
        return;
    };
    ui.small(stats.summary());
    for pass in &view.passes {
        let names = edge_list;
        ui.label(egui::RichText::new(format!("{}  ({})", pass.name, pass.queue)).monospace().small());
        ui.small(format!("    reads {}", names(&pass.reads)));
        ui.small(format!("    writes {}", names(&pass.writes)));
    }
    ui.separator();
    egui::Grid::new("graph resources").num_columns(3).striped(true).show(ui, |ui| {
        for r in &view.resources {
            ui.label(egui::RichText::new(&r.name).monospace().small());
            // A transient sharing memory says with which block (the panel is narrow).
            ui.small(r.memory_block.map_or(r.lifetime.to_string(), |b| format!("{}, block {b}", r.lifetime)));
            ui.small(format!("{} KiB", r.bytes.div_ceil(1024)));
            ui.end_row();
        }
    });
}
