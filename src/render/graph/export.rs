//! The graph as data, for `piazza graph` and the workbench: JSON (passes with what they read
//! and write, resources with their lifetimes, sizes and the block of memory they share) and
//! Graphviz DOT (passes as boxes, resources as ellipses, reads of last frame's contents dashed).

use super::declare::{Graph, Lifetime, Resource};
use serde_json::{json, Value};

/// One pass's reads or writes as `piazza graph --json` prints them: a resource's name, or
/// `{"resource": NAME, "history": true}` for a read of last frame's contents.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Edge {
    pub resource: String,
    pub history: bool,
}

/// A pass as the exports show it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PassView {
    pub name: String,
    pub queue: &'static str,
    pub reads: Vec<Edge>,
    pub writes: Vec<Edge>,
}

/// A resource as the exports show it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ResourceView {
    pub name: String,
    pub lifetime: &'static str,
    pub bytes: u64,
    pub exported: bool,
    /// The block of memory it shares with other transients (their uses never overlap), if any.
    pub memory_block: Option<u32>,
    /// The image it is one mip of, if it is (the parts of one image may be in use at once).
    pub part_of: Option<&'static str>,
}

/// A frame's graph as data: what `piazza graph` prints and the workbench shows.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct GraphView {
    pub passes: Vec<PassView>,
    pub resources: Vec<ResourceView>,
}

impl GraphView {
    /// The passes in order, with their reads (a read of a history resource before this frame's
    /// first write is a history read) and writes, and the resources.
    pub fn of(graph: &Graph) -> GraphView {
        let mut written = vec![false; graph.resources.len()];
        let passes = graph
            .declarations()
            .map(|d| {
                let mut view =
                    PassView { name: d.name.to_string(), queue: d.queue.name(), reads: vec![], writes: vec![] };
                for u in &d.uses {
                    let r = u.resource.0 as usize;
                    let resource = graph.resources[r].name.to_string();
                    if u.reads() {
                        let history = graph.resources[r].lifetime == Lifetime::History && !written[r];
                        view.reads.push(Edge { resource: resource.clone(), history });
                    }
                    if u.writes() {
                        view.writes.push(Edge { resource, history: false });
                    }
                }
                for u in d.uses.iter().filter(|u| u.writes()) {
                    written[u.resource.0 as usize] = true;
                }
                view
            })
            .collect();
        let resources = graph
            .resources
            .iter()
            .map(|r| ResourceView {
                name: r.name.to_string(),
                lifetime: lifetime(r),
                bytes: r.handle.bytes(),
                exported: r.exported,
                memory_block: r.alias.as_ref().map(|a| a.heap),
                part_of: r.part_of,
            })
            .collect();
        GraphView { passes, resources }
    }

    /// `{"passes": [...], "imported": [...], "resources": [...]}`.
    pub fn to_json(&self) -> Value {
        let passes: Vec<Value> = self
            .passes
            .iter()
            .map(|p| {
                json!({
                    "name": p.name,
                    "queue": p.queue,
                    "reads": p.reads.iter().map(edge_json).collect::<Vec<_>>(),
                    "writes": p.writes.iter().map(edge_json).collect::<Vec<_>>(),
                })
            })
            .collect();
        let imported: Vec<&str> =
            self.resources.iter().filter(|r| r.lifetime != "transient").map(|r| r.name.as_str()).collect();
        let resources: Vec<Value> = self
            .resources
            .iter()
            .map(|r| {
                json!({
                    "name": r.name,
                    "lifetime": r.lifetime,
                    "bytes": r.bytes,
                    "exported": r.exported,
                    "memory_block": r.memory_block,
                    "part_of": r.part_of,
                })
            })
            .collect();
        json!({"passes": passes, "imported": imported, "resources": resources})
    }

    /// A Graphviz digraph (`dot -Tsvg` draws it): passes as boxes, resources as ellipses
    /// (imported and history ones grey), reads of last frame's contents dashed.
    pub fn to_dot(&self) -> String {
        let mut out = String::from("digraph frame {\n  rankdir=LR;\n  node [fontname=\"monospace\"];\n");
        for r in &self.resources {
            let style = if r.lifetime == "transient" { "" } else { ", style=filled, fillcolor=\"#e8e8e8\"" };
            let block = r.memory_block.map_or(String::new(), |b| format!(", block {b}"));
            out += &format!(
                "  \"r:{0}\" [label=\"{0}\\n{1}, {2}{block}\", shape=ellipse{style}];\n",
                r.name,
                r.lifetime,
                size(r.bytes)
            );
        }
        for p in &self.passes {
            out += &format!("  \"p:{0}\" [label=\"{0}\\n{1}\", shape=box];\n", p.name, p.queue);
            for e in &p.reads {
                let style = if e.history { " [style=dashed]" } else { "" };
                out += &format!("  \"r:{}\" -> \"p:{}\"{style};\n", e.resource, p.name);
            }
            for e in &p.writes {
                out += &format!("  \"p:{}\" -> \"r:{}\";\n", p.name, e.resource);
            }
        }
        out + "}\n"
    }

    /// One line per pass: its queue, what it reads and what it writes.
    pub fn to_text(&self) -> String {
        let names = edge_list;
        let mut out = String::new();
        for p in &self.passes {
            out += &format!(
                "{:<24} {:<8}  reads {}\n{:<34}writes {}\n",
                p.name,
                p.queue,
                names(&p.reads),
                "",
                names(&p.writes)
            );
        }
        out += "resources:\n";
        for r in &self.resources {
            out += &format!(
                "  {:<24} {:<9} {:>10}{}{}\n",
                r.name,
                r.lifetime,
                size(r.bytes),
                if r.exported { "  exported" } else { "" },
                r.memory_block.map_or(String::new(), |b| format!("  memory block {b}"))
            );
        }
        out
    }
}

/// `a, b (last frame)`: the resources of `edges`, a history read marked; `-` for none.
pub fn edge_list(edges: &[Edge]) -> String {
    let list: Vec<String> = edges
        .iter()
        .map(|e| if e.history { format!("{} (last frame)", e.resource) } else { e.resource.clone() })
        .collect();
    if list.is_empty() {
        "-".into()
    } else {
        list.join(", ")
    }
}

/// Bytes as KiB or MiB.
fn size(bytes: u64) -> String {
    if bytes >= 1 << 20 {
        format!("{:.1} MiB", bytes as f64 / (1 << 20) as f64)
    } else {
        format!("{} KiB", bytes.div_ceil(1024))
    }
}

fn lifetime(r: &Resource) -> &'static str {
    match r.lifetime {
        Lifetime::Imported => "imported",
        Lifetime::Transient => "transient",
        Lifetime::History => "history",
    }
}

fn edge_json(e: &Edge) -> Value {
    if e.history {
        json!({"resource": e.resource, "history": true})
    } else {
        json!(e.resource)
    }
}
