//! The piazza's architecture and figures, built from quads, boxes and lathes. Metres, +Y up,
//! each model standing on y = 0.

use super::mesh::{MeshBuilder, UV_METRES};
use glam::{Mat4, Quat, Vec2, Vec3};
use std::f32::consts::PI;

/// The arcade's dimensions (the scenes place it by these numbers).
pub mod arcade {
    pub const BAYS: usize = 8;
    pub const PIER: f32 = 0.9;
    pub const OPENING: f32 = 2.3;
    pub const SPRING: f32 = 3.0;
    pub const STOREY: f32 = 5.0;
    pub const HEIGHT: f32 = 8.6;
    pub const DEPTH: f32 = 4.5;
    pub const WALL: f32 = 0.6;
    pub const LENGTH: f32 = BAYS as f32 * (PIER + OPENING) + PIER;
}

const ARCH_STEPS: usize = 16;

/// A two-storey block with a ground-floor arcade of round arches. The facade runs along +X from
/// x = 0 to `arcade::LENGTH`, faces +Z at z = 0 and the block reaches back to `-DEPTH`. Returns
/// the lit shell and the portico's inside (its own mesh, so a scene can keep it in shade).
pub fn arcade() -> (MeshBuilder, MeshBuilder) {
    use arcade::*;
    let mut shell = MeshBuilder::new();
    let v = Vec3::new;
    let r = OPENING * 0.5;
    let t = WALL;
    for z in [0.0, -t] {
        let front = z == 0.0;
        // A face at depth z: seen from +Z when `front`, from -Z otherwise (winding flips).
        let mut face = |a: Vec3, b: Vec3, c: Vec3, d: Vec3| {
            if front {
                shell.quad(a, b, c, d)
            } else {
                shell.quad(b, a, d, c)
            }
        };
        for bay in 0..=BAYS {
            let x0 = bay as f32 * (PIER + OPENING);
            face(v(x0, 0.0, z), v(x0 + PIER, 0.0, z), v(x0 + PIER, STOREY, z), v(x0, STOREY, z));
            if bay == BAYS {
                break;
            }
            // The spandrel above the arch, in slices from the arch's curve up to the storey line.
            let cx = x0 + PIER + r;
            for k in 0..ARCH_STEPS {
                let a0 = PI - PI * k as f32 / ARCH_STEPS as f32;
                let a1 = PI - PI * (k + 1) as f32 / ARCH_STEPS as f32;
                let p0 = v(cx + r * a0.cos(), SPRING + r * a0.sin(), z);
                let p1 = v(cx + r * a1.cos(), SPRING + r * a1.sin(), z);
                face(p0, p1, v(p1.x, STOREY, z), v(p0.x, STOREY, z));
            }
        }
        // The upper storey is one plain wall (a de Chirico facade is mostly blank).
        if front {
            face(v(0.0, STOREY, z), v(LENGTH, STOREY, z), v(LENGTH, HEIGHT, z), v(0.0, HEIGHT, z));
        }
    }
    for bay in 0..BAYS {
        let xl = bay as f32 * (PIER + OPENING) + PIER;
        let xr = xl + OPENING;
        // Jambs: the piers' sides inside each opening.
        shell.quad(v(xl, 0.0, 0.0), v(xl, 0.0, -t), v(xl, SPRING, -t), v(xl, SPRING, 0.0));
        shell.quad(v(xr, 0.0, -t), v(xr, 0.0, 0.0), v(xr, SPRING, 0.0), v(xr, SPRING, -t));
        // Intrados: the arch's underside, normals towards the arch's centre.
        let cx = xl + r;
        for k in 0..ARCH_STEPS {
            let a0 = PI - PI * k as f32 / ARCH_STEPS as f32;
            let a1 = PI - PI * (k + 1) as f32 / ARCH_STEPS as f32;
            let d0 = Vec3::new(a0.cos(), a0.sin(), 0.0);
            let d1 = Vec3::new(a1.cos(), a1.sin(), 0.0);
            let c = Vec3::new(cx, SPRING, 0.0);
            let s0 = r * (PI - a0) / UV_METRES;
            let s1 = r * (PI - a1) / UV_METRES;
            let w = t / UV_METRES;
            shell.quad_uv(
                [c + d0 * r, c + d0 * r - Vec3::Z * t, c + d1 * r - Vec3::Z * t, c + d1 * r],
                [-d0, -d0, -d1, -d1],
                [Vec2::new(s0, 0.0), Vec2::new(s0, w), Vec2::new(s1, w), Vec2::new(s1, 0.0)],
            );
        }
    }
    // Ends, back and the cornice that caps the block.
    let back = -DEPTH;
    shell.quad(v(0.0, 0.0, back), v(0.0, 0.0, 0.0), v(0.0, HEIGHT, 0.0), v(0.0, HEIGHT, back));
    shell.quad(v(LENGTH, 0.0, 0.0), v(LENGTH, 0.0, back), v(LENGTH, HEIGHT, back), v(LENGTH, HEIGHT, 0.0));
    shell.quad(v(LENGTH, 0.0, back), v(0.0, 0.0, back), v(0.0, HEIGHT, back), v(LENGTH, HEIGHT, back));
    shell.cuboid(v(-0.2, HEIGHT, back - 0.2), v(LENGTH + 0.2, HEIGHT + 0.45, 0.3));
    shell.cuboid(v(-0.05, STOREY, -0.05), v(LENGTH + 0.05, STOREY + 0.2, 0.12));

    // The portico's inside: back wall, ceiling and end walls, facing into the gallery.
    let mut inside = MeshBuilder::new();
    let (zi, zb) = (-t, back + 0.3);
    inside.quad(v(0.0, 0.0, zb), v(LENGTH, 0.0, zb), v(LENGTH, STOREY, zb), v(0.0, STOREY, zb));
    inside.quad(v(0.0, SPRING + r, zb), v(LENGTH, SPRING + r, zb), v(LENGTH, SPRING + r, zi), v(0.0, SPRING + r, zi));
    inside.quad(v(0.05, 0.0, zi), v(0.05, 0.0, zb), v(0.05, STOREY, zb), v(0.05, STOREY, zi));
    inside.quad(
        v(LENGTH - 0.05, 0.0, zb),
        v(LENGTH - 0.05, 0.0, zi),
        v(LENGTH - 0.05, STOREY, zi),
        v(LENGTH - 0.05, STOREY, zb),
    );
    // Doors in the back wall, one per bay, a shade darker by standing proud of it.
    for bay in 0..BAYS {
        let cx = bay as f32 * (PIER + OPENING) + PIER + r;
        inside.cuboid(v(cx - 0.55, 0.0, zb), v(cx + 0.55, 2.4, zb + 0.06));
    }
    (shell, inside)
}

/// A Doric-ish column, 4 m: square plinth, torus-like base, a shaft with entasis, capital and
/// abacus.
pub fn column() -> MeshBuilder {
    let mut m = MeshBuilder::new();
    m.cuboid(Vec3::new(-0.45, 0.0, -0.45), Vec3::new(0.45, 0.25, 0.45));
    let mut profile = vec![(0.0, 0.25), (0.4, 0.25), (0.42, 0.32), (0.4, 0.4), (0.32, 0.45)];
    for k in 0..=6 {
        let f = k as f32 / 6.0;
        let y = 0.45 + f * 3.05;
        profile.push((0.32 - 0.05 * f * f + 0.015 * (f * PI).sin(), y));
    }
    profile.extend([(0.3, 3.5), (0.36, 3.6), (0.4, 3.7), (0.0, 3.7)]);
    m.lathe(&profile, 24);
    m.cuboid(Vec3::new(-0.46, 3.7, -0.46), Vec3::new(0.46, 4.0, 0.46));
    m
}

/// A tall round tower: drum, shaft, a balcony with a railing, an open ring of columns, a dome
/// and a flagpole (its top at 23 m, where a scene hangs the flag).
pub fn tower() -> MeshBuilder {
    let mut m = MeshBuilder::new();
    m.lathe(
        &[
            (0.0, 0.0),
            (2.6, 0.0),
            (2.6, 0.5),
            (2.3, 0.6),
            (2.3, 4.0),
            (2.55, 4.2),
            (2.55, 4.5),
            (1.75, 4.6),
            (1.65, 15.0),
            (2.35, 15.0),
            (2.35, 15.35),
            (0.0, 15.35),
        ],
        32,
    );
    // Balcony railing: posts and a rail.
    for k in 0..36 {
        let a = k as f32 / 36.0 * std::f32::consts::TAU;
        let p = Vec3::new(a.sin(), 0.0, a.cos()) * 2.2;
        let mut post = MeshBuilder::new();
        post.cylinder(0.04, 15.35, 16.2, 6);
        m.append(&post, Mat4::from_translation(p));
    }
    m.lathe(&[(2.15, 16.1), (2.28, 16.1), (2.28, 16.25), (2.15, 16.25), (2.15, 16.1)], 32);
    // The open ring: a dark core inside ten columns, then cap, dome, finial and pole.
    m.cylinder(0.95, 15.35, 18.2, 20);
    for k in 0..10 {
        let a = (k as f32 + 0.5) / 10.0 * std::f32::consts::TAU;
        let p = Vec3::new(a.sin(), 0.0, a.cos()) * 1.5;
        let mut col = MeshBuilder::new();
        col.lathe(&[(0.0, 15.35), (0.16, 15.35), (0.13, 15.5), (0.11, 18.0), (0.17, 18.2), (0.0, 18.2)], 10);
        m.append(&col, Mat4::from_translation(p));
    }
    let mut dome = vec![(0.0, 18.2), (1.95, 18.2), (1.95, 18.55), (1.45, 18.6)];
    for k in 1..=8 {
        let a = k as f32 / 8.0 * PI * 0.5;
        dome.push((1.45 * a.cos(), 18.6 + 1.2 * a.sin()));
    }
    m.lathe(&dome, 32);
    m.lathe(&[(0.0, 19.75), (0.18, 19.75), (0.1, 20.0), (0.0, 20.0)], 12);
    m.cylinder(0.1, 19.9, 23.2, 8);
    m
}

/// One strip of the flag: 0.5 m wide from its hinge at x = 0, 0.9 m tall, both sides. A scene
/// chains several, each the child of the one before, and a script swings them.
pub fn flag_strip() -> MeshBuilder {
    let mut m = MeshBuilder::new();
    let v = Vec3::new;
    let uv = |x: f32, y: f32| Vec2::new(x / 0.5, (0.45 - y) / 0.9);
    let quad = [v(0.0, -0.45, 0.0), v(0.5, -0.45, 0.0), v(0.5, 0.45, 0.0), v(0.0, 0.45, 0.0)];
    let uvs = quad.map(|p| uv(p.x, p.y));
    m.quad_uv(quad, [Vec3::Z; 4], uvs);
    m.quad_uv([quad[1], quad[0], quad[3], quad[2]], [-Vec3::Z; 4], [uvs[1], uvs[0], uvs[3], uvs[2]]);
    m
}

/// A flight of steps, 6 m wide, rising towards -Z.
pub fn stairs() -> MeshBuilder {
    let mut m = MeshBuilder::new();
    for k in 0..6 {
        let h = 0.17 * (k + 1) as f32;
        let z0 = -0.42 * k as f32;
        m.cuboid(Vec3::new(-3.0, 0.0, z0 - 0.42 * (6 - k) as f32), Vec3::new(3.0, h, z0));
    }
    m
}

/// A plinth with a stepped base, a die and a cornice; its top is at 2.2 m.
pub fn plinth() -> MeshBuilder {
    let mut m = MeshBuilder::new();
    let b = |m: &mut MeshBuilder, half: f32, y0: f32, y1: f32| {
        m.cuboid(Vec3::new(-half, y0, -half), Vec3::new(half, y1, half));
    };
    b(&mut m, 1.15, 0.0, 0.2);
    b(&mut m, 0.95, 0.2, 0.4);
    b(&mut m, 0.75, 0.4, 1.9);
    b(&mut m, 0.9, 1.9, 2.05);
    b(&mut m, 0.85, 2.05, 2.2);
    m
}

/// A lathe about an arbitrary segment: `profile` (radius, t) runs along from `a` (t = 0) to `b`
/// (t = 1).
fn limb(m: &mut MeshBuilder, a: Vec3, b: Vec3, profile: &[(f32, f32)], segments: u32) {
    let len = (b - a).length();
    let mut part = MeshBuilder::new();
    let scaled: Vec<(f32, f32)> = profile.iter().map(|&(r, t)| (r, t * len)).collect();
    part.lathe(&scaled, segments);
    let rot = Quat::from_rotation_arc(Vec3::Y, (b - a) / len);
    m.append(&part, Mat4::from_rotation_translation(rot, a));
}

/// A faceless mannequin after de Chirico's muses: egg head, long neck, a draped torso on a
/// column-like skirt, one arm at its side and one bent to the chest. 2.3 m, standing on y = 0.
pub fn statue() -> MeshBuilder {
    let mut m = MeshBuilder::new();
    let v = Vec3::new;
    // Skirt and torso as one lathe (a draped column), waist, chest, shoulders.
    m.lathe(
        &[
            (0.0, 0.0),
            (0.36, 0.0),
            (0.36, 0.08),
            (0.3, 0.12),
            (0.27, 0.6),
            (0.22, 1.05),
            (0.19, 1.15),
            (0.23, 1.35),
            (0.25, 1.55),
            (0.24, 1.65),
            (0.15, 1.72),
            (0.07, 1.76),
            (0.0, 1.76),
        ],
        20,
    );
    // Shoulders: a flattened ball either side, arms as tapered limbs.
    let mut shoulder = MeshBuilder::new();
    let ball: Vec<(f32, f32)> = (0..=8).map(|k| ((k as f32 / 8.0 * PI).sin(), -(k as f32 / 8.0 * PI).cos())).collect();
    shoulder.lathe(&ball, 12);
    for side in [-1.0f32, 1.0] {
        m.append(
            &shoulder,
            Mat4::from_scale_rotation_translation(Vec3::splat(0.1), Quat::IDENTITY, v(side * 0.25, 1.6, 0.0)),
        );
    }
    let arm = [(0.0, 0.0), (0.075, 0.05), (0.06, 0.5), (0.05, 0.95), (0.0, 1.0)];
    limb(&mut m, v(-0.27, 1.62, 0.0), v(-0.33, 1.05, 0.04), &arm, 10);
    limb(&mut m, v(-0.33, 1.05, 0.04), v(-0.3, 0.62, 0.12), &arm, 10);
    limb(&mut m, v(0.27, 1.62, 0.0), v(0.3, 1.2, 0.12), &arm, 10);
    limb(&mut m, v(0.3, 1.2, 0.12), v(0.02, 1.42, 0.22), &arm, 10);
    // Neck and the egg-shaped head, tilted as if listening.
    limb(&mut m, v(0.0, 1.72, 0.0), v(0.0, 1.98, 0.02), &[(0.0, 0.0), (0.065, 0.0), (0.055, 1.0), (0.0, 1.0)], 12);
    let egg: Vec<(f32, f32)> = (0..=12)
        .map(|k| {
            let a = k as f32 / 12.0 * PI;
            let y = -a.cos();
            // Wider below the middle, like an egg standing on its broad end.
            (a.sin() * (1.0 - 0.18 * y), y)
        })
        .collect();
    let mut head = MeshBuilder::new();
    head.lathe(&egg, 16);
    let tilt = Quat::from_rotation_z(0.18) * Quat::from_rotation_x(-0.1);
    m.append(&head, Mat4::from_scale_rotation_translation(v(0.13, 0.19, 0.14), tilt, v(0.02, 2.14, 0.02)));
    // A seam across the face, the muses' one feature.
    limb(&mut m, v(-0.02, 2.05, 0.13), v(0.05, 2.26, 0.12), &[(0.0, 0.0), (0.012, 0.1), (0.012, 0.9), (0.0, 1.0)], 6);
    m
}

/// A steam locomotive and tender with two coaches, 22 m along +X, wheels on y = 0.
pub fn train() -> MeshBuilder {
    let mut m = MeshBuilder::new();
    let v = Vec3::new;
    let wheel = |m: &mut MeshBuilder, x: f32, r: f32| {
        for z in [-0.75f32, 0.75] {
            let mut w = MeshBuilder::new();
            w.cylinder(r, -0.08, 0.08, 14);
            m.append(&w, Mat4::from_rotation_translation(Quat::from_rotation_x(PI * 0.5), v(x, r, z)));
        }
    };
    // Locomotive: frame, boiler along +X, smokebox, chimney, dome, cab.
    m.cuboid(v(0.0, 0.5, -0.8), v(7.0, 0.9, 0.8));
    limb(&mut m, v(0.3, 1.75, 0.0), v(5.0, 1.75, 0.0), &[(0.0, 0.0), (0.78, 0.0), (0.78, 1.0), (0.0, 1.0)], 18);
    limb(
        &mut m,
        v(0.0, 1.75, 0.0),
        v(0.3, 1.75, 0.0),
        &[(0.0, 0.0), (0.7, 0.0), (0.84, 0.5), (0.84, 1.0), (0.0, 1.0)],
        18,
    );
    let mut chimney = MeshBuilder::new();
    chimney.lathe(&[(0.0, 2.3), (0.24, 2.3), (0.2, 3.1), (0.34, 3.4), (0.34, 3.5), (0.0, 3.5)], 12);
    m.append(&chimney, Mat4::from_translation(v(0.75, 0.0, 0.0)));
    let mut dome = MeshBuilder::new();
    dome.lathe(&[(0.0, 2.3), (0.3, 2.3), (0.28, 2.65), (0.15, 2.78), (0.0, 2.8)], 12);
    m.append(&dome, Mat4::from_translation(v(2.6, 0.0, 0.0)));
    m.cuboid(v(5.0, 0.9, -0.95), v(7.0, 3.1, 0.95));
    m.cuboid(v(4.85, 3.1, -1.05), v(7.15, 3.25, 1.05));
    for x in [1.0, 2.6, 4.2] {
        wheel(&mut m, x, 0.55);
    }
    wheel(&mut m, 6.2, 0.4);
    // Tender and coaches, each a body, a roof and wheels.
    let car = |m: &mut MeshBuilder, x0: f32, len: f32, h: f32| {
        m.cuboid(v(x0, 0.5, -1.0), v(x0 + len, h, 1.0));
        m.cuboid(v(x0 - 0.1, h, -1.1), v(x0 + len + 0.1, h + 0.15, 1.1));
        for k in [0.6, len - 0.6] {
            wheel(m, x0 + k, 0.42);
        }
    };
    car(&mut m, 7.3, 3.6, 2.3);
    car(&mut m, 11.3, 5.0, 2.9);
    car(&mut m, 16.6, 5.0, 2.9);
    m
}

/// A square of ground, `size` metres a side, in `cells` squares a side, facing +Y, UVs in the
/// generator's texture metres.
pub fn ground(size: f32, cells: u32) -> MeshBuilder {
    let mut m = MeshBuilder::new();
    let step = size / cells as f32;
    let h = size * 0.5;
    for j in 0..cells {
        for i in 0..cells {
            let (x0, z0) = (-h + i as f32 * step, -h + j as f32 * step);
            let (x1, z1) = (x0 + step, z0 + step);
            m.quad(v3(x0, z1), v3(x1, z1), v3(x1, z0), v3(x0, z0));
        }
    }
    m
}

fn v3(x: f32, z: f32) -> Vec3 {
    Vec3::new(x, 0.0, z)
}
