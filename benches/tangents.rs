//! What tangents cost next to parsing: Lengyel tangents as a fraction of the OBJ parse.
//!
//! The mesh is a generated UV sphere written as OBJ text (positions, UVs and normals, ~131k
//! triangles), so the bench needs no files. Three timings: tobj's parse alone, piazza's whole
//! OBJ load (parse, vertex assembly, tangents), and the tangent pass alone. The figure in
//! docs/performance.md is `tangents / tobj parse`.
//!
//! Run: `cargo bench --bench tangents -- --measurement-time 3`

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use piazza::assets::obj::parse_obj;
use piazza::assets::tangents::generate_tangents;
use std::f32::consts::{PI, TAU};
use std::fmt::Write;
use std::io::{BufReader, Cursor};
use std::path::Path;

fn sphere_obj(segs_u: usize, segs_v: usize) -> String {
    let mut s = String::with_capacity(segs_u * segs_v * 120);
    for j in 0..=segs_v {
        for i in 0..=segs_u {
            let (u, v) = (i as f32 / segs_u as f32, j as f32 / segs_v as f32);
            let (theta, phi) = (u * TAU, v * PI);
            let n = [theta.sin() * phi.sin(), phi.cos(), theta.cos() * phi.sin()];
            let _ = writeln!(s, "v {:.6} {:.6} {:.6}", n[0] * 0.5, n[1] * 0.5, n[2] * 0.5);
            let _ = writeln!(s, "vt {u:.6} {:.6}", 1.0 - v);
            let _ = writeln!(s, "vn {:.6} {:.6} {:.6}", n[0], n[1], n[2]);
        }
    }
    let row = segs_u + 1;
    for j in 0..segs_v {
        for i in 0..segs_u {
            let a = j * row + i + 1;
            let (b, c, d) = (a + 1, a + row + 1, a + row);
            let _ = writeln!(s, "f {a}/{a}/{a} {d}/{d}/{d} {c}/{c}/{c} {b}/{b}/{b}");
        }
    }
    s
}

fn bench(c: &mut Criterion) {
    let text = sphere_obj(256, 256);
    let bytes = text.as_bytes();
    let options = tobj::LoadOptions { single_index: true, triangulate: true, ignore_points: true, ignore_lines: true };
    let none = |_: &Path| Err::<Vec<u8>, String>("no MTL".into());
    let mesh = parse_obj("sphere.obj", bytes, Path::new(""), &none).expect("the generated OBJ parses").mesh;
    println!(
        "mesh: {} vertices, {} triangles, {:.1} MB of OBJ",
        mesh.vertices.len(),
        mesh.triangle_count(),
        bytes.len() as f64 / 1e6
    );

    let mut g = c.benchmark_group("obj");
    g.sample_size(10);
    g.bench_function("tobj_parse", |b| {
        b.iter(|| {
            tobj::load_obj_buf(&mut BufReader::new(Cursor::new(black_box(bytes))), &options, |_| Ok(Default::default()))
        })
    });
    g.bench_function("piazza_load_obj", |b| b.iter(|| parse_obj("sphere.obj", black_box(bytes), Path::new(""), &none)));
    let mut vertices = mesh.vertices.clone();
    g.bench_function("tangents", |b| b.iter(|| generate_tangents(black_box(&mut vertices), &mesh.indices)));
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
