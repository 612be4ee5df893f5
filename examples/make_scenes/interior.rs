//! `large-interior` (not bundled: the speed benchmark generates it, `make_scenes
//! large-interior --out DIR`): the living room of `living.rs` (sun and Preetham sky through
//! glass windows, textured and normal-mapped floor and walls) furnished with about 290k
//! triangles of clutter in a second glTF: a bookcase of 640 rounded books, a torus knot on
//! the coffee table, three potted plants of 560 curved leaves each, four cushions, a
//! glass-bead chandelier and a shag rug of 16k tufts. Deterministic (no RNG, no clock);
//! about 30 MB, so it is not committed.

use crate::geom::*;
use crate::gltf::{Doc, Mat};
use crate::living;
use crate::textures::hash;
use glam::{Vec2, Vec3};
use std::f32::consts::PI;
use std::path::Path;

/// A tube of radius `r` along the closed curve `c(t)`, t in [0, 1): `n` rings of `m` vertices.
fn tube(c: impl Fn(f32) -> Vec3, r: f32, n: u32, m: u32) -> Mesh {
    let mut mesh = Mesh::default();
    for i in 0..=n {
        let t = i as f32 / n as f32;
        let (p, q) = (c(t), c(t + 1e-3));
        let tan = (q - p).normalize();
        let side = tan.cross(Vec3::Y).try_normalize().unwrap_or(Vec3::X);
        let up = side.cross(tan);
        for j in 0..=m {
            let a = j as f32 / m as f32 * 2.0 * PI;
            let d = side * a.cos() + up * a.sin();
            mesh.pos.push(p + d * r);
            mesh.nrm.push(d);
            mesh.uv.push(Vec2::new(t * 8.0, j as f32 / m as f32));
        }
    }
    let row = m + 1;
    for i in 0..n {
        for j in 0..m {
            let (a, b, c2, d) = (
                i * row + j,
                i * row + j + 1,
                (i + 1) * row + j + 1,
                (i + 1) * row + j,
            );
            mesh.idx.extend([a, d, c2, a, c2, b]);
        }
    }
    mesh
}

/// A (2, 3) torus knot of overall radius `s` centred at `c`.
fn torus_knot(c: Vec3, s: f32) -> Mesh {
    let curve = |t: f32| {
        let a = t * 2.0 * PI;
        let r = 0.55 + 0.25 * (3.0 * a).cos();
        c + Vec3::new(
            r * (2.0 * a).cos(),
            0.25 * (3.0 * a).sin() + 0.32,
            r * (2.0 * a).sin(),
        ) * s
    };
    tube(curve, 0.09 * s, 900, 32)
}

/// A leaf: a curved strip from `base` along `dir` (unit), `len` long, bending down.
fn leaf(base: Vec3, dir: Vec3, len: f32, width: f32) -> Mesh {
    let side = dir.cross(Vec3::Y).try_normalize().unwrap_or(Vec3::X);
    let mut m = Mesh::default();
    let (n, w) = (8u32, 2u32);
    for i in 0..=n {
        let t = i as f32 / n as f32;
        let p = base + dir * (len * t) - Vec3::Y * (len * 0.35 * t * t);
        let half = width * (PI * t).sin().max(0.05) * 0.5;
        for j in 0..=w {
            let s = j as f32 / w as f32 * 2.0 - 1.0;
            let q = p + side * (half * s) + Vec3::Y * (0.15 * half * (1.0 - s * s));
            m.pos.push(q);
            m.nrm.push(Vec3::Y);
            m.uv.push(Vec2::new(t, 0.5 + 0.5 * s));
        }
    }
    let row = w + 1;
    for i in 0..n {
        for j in 0..w {
            let (a, b, c2, d) = (
                i * row + j,
                i * row + j + 1,
                (i + 1) * row + j + 1,
                (i + 1) * row + j,
            );
            m.idx.extend([a, b, c2, a, c2, d]);
        }
    }
    // Normals from the geometry (the strip curls).
    let mut nrm = vec![Vec3::ZERO; m.pos.len()];
    for t in m.idx.chunks(3) {
        let (a, b, c2) = (t[0] as usize, t[1] as usize, t[2] as usize);
        let f = (m.pos[b] - m.pos[a]).cross(m.pos[c2] - m.pos[a]);
        for k in [a, b, c2] {
            nrm[k] += f;
        }
    }
    m.nrm = nrm
        .iter()
        .map(|n| n.try_normalize().unwrap_or(Vec3::Y))
        .collect();
    m
}

/// A potted plant at `c` (on the floor): pot, soil, `k` leaves on spiralling stems.
fn plant(c: Vec3, k: u32, seed: u32) -> (Mesh, Mesh) {
    let pot = cylinder(c, 0.16, 0.2, 0.0, 0.38, 48, true);
    let mut leaves = Vec::new();
    let golden = PI * (3.0 - 5f32.sqrt());
    for i in 0..k {
        let t = i as f32 / k as f32;
        let a = i as f32 * golden;
        let up = 0.15 + 0.8 * hash(i as i32, 1, seed);
        let dir = Vec3::new(a.cos() * (1.0 - up * 0.5), up, a.sin() * (1.0 - up * 0.5)).normalize();
        let base = c + Vec3::Y * (0.38 + 0.9 * t * t) + Vec3::new(a.cos(), 0.0, a.sin()) * 0.03;
        let len = 0.18 + 0.12 * hash(i as i32, 2, seed);
        leaves.push(leaf(base, dir, len, 0.06 + 0.03 * hash(i as i32, 3, seed)));
    }
    (pot, Mesh::merged(&leaves))
}

/// A book with a rounded spine: a box of size `d` (x thickness, y height, z depth) standing
/// at `lo`, its spine toward -z rounded by a half cylinder.
fn book(lo: Vec3, d: Vec3) -> Mesh {
    let body = cuboid(lo + Vec3::Z * (d.x * 0.5), lo + d, 0.0);
    // The spine: a vertical half cylinder along y at the -z face.
    let c = lo + Vec3::new(d.x * 0.5, 0.0, d.x * 0.5);
    let mut spine = cylinder(c, d.x * 0.5, d.x * 0.5, 0.0, d.y, 24, false);
    // Keep the half facing -z.
    let keep: Vec<u32> = spine
        .idx
        .chunks(3)
        .filter(|t| t.iter().all(|&i| spine.pos[i as usize].z <= c.z + 1e-6))
        .flatten()
        .copied()
        .collect();
    spine.idx = keep;
    Mesh::merged(&[body, spine])
}

/// Write `dir/large-interior/` (living room + clutter).
pub fn write(root: &Path) {
    let tmp = root.join("large-interior.tmp");
    let _ = std::fs::remove_dir_all(&tmp);
    living::write(&tmp);
    let dir = root.join("large-interior");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::rename(tmp.join("living-room"), &dir).unwrap();
    std::fs::remove_dir_all(&tmp).unwrap();

    let mut doc = Doc::default();
    let knot_m = doc.material(&Mat::new("knot_gold", [0.95, 0.77, 0.36], 0.18, 1.0));
    let mut leaf_m = Mat::new("leaf", [0.10, 0.32, 0.08], 0.45, 0.0);
    leaf_m.double_sided = true;
    leaf_m.specular = Some(0.6);
    let leaf_m = doc.material(&leaf_m);
    let pot_m = doc.material(&Mat::new("terracotta", [0.55, 0.25, 0.15], 0.8, 0.0));
    let shelf_m = doc.material(&Mat::new("oak", [0.45, 0.30, 0.17], 0.55, 0.0));
    let book_m: Vec<usize> = [
        [0.50, 0.08, 0.07],
        [0.08, 0.20, 0.42],
        [0.12, 0.35, 0.15],
        [0.75, 0.65, 0.45],
        [0.20, 0.18, 0.17],
        [0.60, 0.42, 0.10],
    ]
    .iter()
    .enumerate()
    .map(|(i, c)| doc.material(&Mat::new(&format!("book_{i}"), *c, 0.6, 0.0)))
    .collect();
    let mut cushion = Mat::new("cushion_velvet", [0.55, 0.32, 0.12], 0.9, 0.0);
    cushion.specular = Some(0.3);
    let cushion = doc.material(&cushion);
    let bead = doc.material(&Mat::glass("bead_glass", 0.0));
    let brass = doc.material(&Mat::new("chandelier_brass", [0.91, 0.78, 0.42], 0.2, 1.0));
    let mut wool = Mat::new("shag_wool", [0.78, 0.74, 0.66], 1.0, 0.0);
    wool.specular = Some(0.0);
    let wool = doc.material(&wool);

    // The torus knot on the glass coffee table (centre (0.5, 0, 0.3), top at 0.44).
    doc.object(
        "torus_knot",
        &torus_knot(Vec3::new(0.65, 0.44, 0.35), 0.22),
        knot_m,
        false,
    );

    // Plants: by the windows and the sofa.
    for (i, c) in [
        Vec3::new(2.55, 0.0, -1.95),
        Vec3::new(-2.45, 0.0, 1.9),
        Vec3::new(2.5, 0.0, 0.95),
    ]
    .into_iter()
    .enumerate()
    {
        let (pot, leaves) = plant(c, 560, 17 + i as u32);
        doc.object(&format!("plant_{i}_pot"), &pot, pot_m, false);
        doc.object(&format!("plant_{i}_leaves"), &leaves, leaf_m, false);
    }

    // A bookcase against the front wall (z = 2.5, behind the main camera's view of the room,
    // seen by the "windows" camera), five shelves of books.
    let (bx0, bx1, bz) = (-1.9, 1.3, 2.5);
    let mut shelves = vec![
        cuboid(
            Vec3::new(bx0 - 0.03, 0.0, bz - 0.32),
            Vec3::new(bx0, 2.1, bz),
            0.0,
        ),
        cuboid(
            Vec3::new(bx1, 0.0, bz - 0.32),
            Vec3::new(bx1 + 0.03, 2.1, bz),
            0.0,
        ),
    ];
    let mut books: Vec<Vec<Mesh>> = vec![Vec::new(); book_m.len()];
    for s in 0..5 {
        let y = 0.1 + s as f32 * 0.4;
        shelves.push(cuboid(
            Vec3::new(bx0, y - 0.03, bz - 0.32),
            Vec3::new(bx1, y, bz),
            0.0,
        ));
        let mut x = bx0 + 0.01;
        let mut k = 0;
        while x < bx1 - 0.06 {
            let h = hash(k, s, 5);
            let d = Vec3::new(
                0.025 + 0.02 * h,
                0.22 + 0.1 * hash(k, s, 6),
                0.18 + 0.08 * hash(k, s, 7),
            );
            // Spines face the room (-z): the book's local -z is the room side.
            books[(k as usize * 7 + s as usize) % book_m.len()]
                .push(book(Vec3::new(x, y, bz - 0.3), d));
            x += d.x + 0.003;
            k += 1;
        }
    }
    doc.object("bookcase", &Mesh::merged(&shelves), shelf_m, false);
    for (i, b) in books.iter().enumerate() {
        doc.object(&format!("books_{i}"), &Mesh::merged(b), book_m[i], false);
    }

    // Cushions on the sofa (x about -2.5, seat at y 0.45).
    let cushions: Vec<Mesh> = (0..4)
        .map(|i| {
            let mut s = sphere(Vec3::ZERO, 1.0, 64, 32);
            let c = Vec3::new(-2.62, 0.62, -0.78 + i as f32 * 0.52);
            for (p, n) in s.pos.iter_mut().zip(s.nrm.iter_mut()) {
                let scale = Vec3::new(0.08, 0.2, 0.22);
                *p = c + *p * scale;
                *n = (*n / scale).normalize();
            }
            s
        })
        .collect();
    doc.object("cushions", &Mesh::merged(&cushions), cushion, false);

    // A chandelier over the table: a brass ring and 40 strands of glass beads.
    let cc = Vec3::new(0.5, 2.2, 0.3);
    let ring = tube(
        |t| cc + Vec3::new((t * 2.0 * PI).cos(), 0.0, (t * 2.0 * PI).sin()) * 0.35,
        0.012,
        96,
        12,
    );
    doc.object("chandelier_ring", &ring, brass, false);
    let mut beads = Vec::new();
    for i in 0..40 {
        let a = i as f32 / 40.0 * 2.0 * PI;
        for j in 0..8 {
            let p = cc + Vec3::new(a.cos() * 0.35, -0.03 - j as f32 * 0.045, a.sin() * 0.35);
            beads.push(sphere(p, 0.018, 16, 8));
        }
    }
    doc.object("chandelier_beads", &Mesh::merged(&beads), bead, false);

    // A shag rug by the windows: 16k tufts, each a thin four-sided pyramid.
    let mut tufts = Mesh::default();
    let (rx0, rz0) = (1.2, -1.6);
    for i in 0..128 {
        for j in 0..128 {
            let jx = hash(i, j, 9) - 0.5;
            let jz = hash(i, j, 10) - 0.5;
            let p = Vec3::new(
                rx0 + (i as f32 + 0.5 + 0.6 * jx) * 0.01,
                0.0,
                rz0 + (j as f32 + 0.5 + 0.6 * jz) * 0.012,
            );
            let tip = p + Vec3::new(0.01 * jx, 0.025 + 0.01 * hash(i, j, 11), 0.01 * jz);
            let r = 0.006;
            let base = [Vec3::X, Vec3::Z, Vec3::NEG_X, Vec3::NEG_Z].map(|d| p + d * r);
            for k in 0..4 {
                let (mut a, mut b) = (base[k], base[(k + 1) % 4]);
                // Wind each face to look away from the tuft's axis.
                if (b - a).cross(tip - a).dot((a + b) * 0.5 - p) < 0.0 {
                    (a, b) = (b, a);
                }
                let n = (b - a).cross(tip - a).normalize();
                let i0 = tufts.pos.len() as u32;
                tufts.pos.extend([a, b, tip]);
                tufts.nrm.extend([n, n, n]);
                tufts.uv.extend([Vec2::ZERO, Vec2::X, Vec2::Y]);
                tufts.idx.extend([i0, i0 + 1, i0 + 2]);
            }
        }
    }
    doc.object("shag_rug", &tufts, wool, false);
    doc.write(&dir, "clutter").unwrap();

    // The scene file: the living room's, renamed, with the clutter as a second model.
    let toml = std::fs::read_to_string(dir.join("scene.toml")).unwrap();
    let toml = toml
        .replace("name = \"living-room\"", "name = \"large-interior\"")
        .replace(
            "[[model]]\npath = \"living-room.gltf\"\n",
            "[[model]]\npath = \"living-room.gltf\"\n\n[[model]]\npath = \"clutter.gltf\"\n",
        )
        .replace(
            "# Generated by `cargo run --release --example make_scenes`; do not edit by hand.",
            "# Generated by `cargo run --release --example make_scenes -- large-interior --out DIR`;\n# the living room plus about 290k triangles of clutter (examples/make_scenes/interior.rs).",
        );
    std::fs::write(dir.join("scene.toml"), toml).unwrap();
}
