//! The graph as data, for `piazza graph` and the workbench: JSON (passes with what they read
//! and write, resources with their lifetimes and sizes) and Graphviz DOT (passes as boxes,
//! resources as ellipses, reads of last frame's contents dashed).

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

/// The passes in order, with their reads (a read of a history resource before this frame's
/// first write is a history read) and writes.
pub fn passes(graph: &Graph) -> Vec<PassView> {
    let mut written = vec![false; graph.resources.len()];
    graph
        .declarations()
        .map(|d| {
            let mut view = PassView { name: d.name.clone(), queue: d.queue.name(), reads: vec![], writes: vec![] };
            for u in &d.uses {
                let r = u.resource.0 as usize;
                let resource = graph.resources[r].name.clone();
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
        .collect()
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

/// `{"passes": [...], "imported": [...], "resources": [...]}`.
pub fn to_json(graph: &Graph) -> Value {
    let passes: Vec<Value> = passes(graph)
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
        graph.resources.iter().filter(|r| r.lifetime != Lifetime::Transient).map(|r| r.name.as_str()).collect();
    let resources: Vec<Value> = graph
        .resources
        .iter()
        .map(|r| json!({"name": r.name, "lifetime": lifetime(r), "bytes": r.handle.bytes(), "exported": r.exported}))
        .collect();
    json!({"passes": passes, "imported": imported, "resources": resources})
}

/// A Graphviz digraph: `dot -Tsvg` draws it.
pub fn to_dot(graph: &Graph) -> String {
    let mut out = String::from("digraph frame {\n  rankdir=LR;\n  node [fontname=\"monospace\"];\n");
    for r in &graph.resources {
        let style = match r.lifetime {
            Lifetime::Transient => "",
            _ => ", style=filled, fillcolor=\"#e8e8e8\"",
        };
        out += &format!(
            "  \"r:{0}\" [label=\"{0}\\n{1}, {2} KiB\", shape=ellipse{style}];\n",
            r.name,
            lifetime(r),
            r.handle.bytes().div_ceil(1024)
        );
    }
    for p in passes(graph) {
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
