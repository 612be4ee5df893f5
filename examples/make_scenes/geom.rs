//! Geometry helpers: triangle meshes with normals, UVs and tangents.
//!
//! Every shape winds its front faces counter-clockwise seen from the side its normals point to.
//! UV convention (glTF): v = 0 is the top row of an image. Tangents follow glTF: `xyz` points
//! along +u, and `cross(normal, tangent) * w` points toward the top of the image (-v), which is
//! where the green channel of an OpenGL-style normal map points.

use glam::{Vec2, Vec3, Vec4};
use std::f32::consts::PI;

#[derive(Clone, Default, Debug)]
pub struct Mesh {
    pub pos: Vec<Vec3>,
    pub nrm: Vec<Vec3>,
    pub uv: Vec<Vec2>,
    pub idx: Vec<u32>,
}

impl Mesh {
    pub fn append(&mut self, o: &Mesh) {
        let base = self.pos.len() as u32;
        self.pos.extend_from_slice(&o.pos);
        self.nrm.extend_from_slice(&o.nrm);
        self.uv.extend_from_slice(&o.uv);
        self.idx.extend(o.idx.iter().map(|i| i + base));
    }

    pub fn merged(parts: &[Mesh]) -> Mesh {
        let mut m = Mesh::default();
        for p in parts {
            m.append(p);
        }
        m
    }

    /// Per-vertex tangents from the UV parametrisation (accumulated per triangle, then
    /// Gram-Schmidt orthogonalised against the vertex normal).
    pub fn tangents(&self) -> Vec<Vec4> {
        let n = self.pos.len();
        let mut tu = vec![Vec3::ZERO; n];
        let mut tv = vec![Vec3::ZERO; n];
        for t in self.idx.chunks(3) {
            let (a, b, c) = (t[0] as usize, t[1] as usize, t[2] as usize);
            let (e1, e2) = (self.pos[b] - self.pos[a], self.pos[c] - self.pos[a]);
            let (d1, d2) = (self.uv[b] - self.uv[a], self.uv[c] - self.uv[a]);
            let det = d1.x * d2.y - d2.x * d1.y;
            if det.abs() < 1e-12 {
                continue;
            }
            let r = 1.0 / det;
            let dpdu = (e1 * d2.y - e2 * d1.y) * r;
            let dpdv = (e2 * d1.x - e1 * d2.x) * r;
            for &i in &[a, b, c] {
                tu[i] += dpdu;
                tv[i] += dpdv;
            }
        }
        (0..n)
            .map(|i| {
                let nn = self.nrm[i];
                let mut t = tu[i] - nn * nn.dot(tu[i]);
                if t.length_squared() < 1e-20 {
                    t = nn.any_orthonormal_vector();
                }
                let t = t.normalize();
                // The bitangent must point toward the image top, i.e. along -dP/dv.
                let w = if nn.cross(t).dot(-tv[i]) < 0.0 {
                    -1.0
                } else {
                    1.0
                };
                t.extend(w)
            })
            .collect()
    }
}

/// A parallelogram with corner `o` and edges `eu`, `ev`; its normal is `eu x ev`. The texture's
/// u runs along `eu` (0..uv_scale.x) and its top row lies along the far `ev` edge.
pub fn quad(o: Vec3, eu: Vec3, ev: Vec3, uv_scale: Vec2) -> Mesh {
    let n = eu.cross(ev).normalize();
    Mesh {
        pos: vec![o, o + eu, o + eu + ev, o + ev],
        nrm: vec![n; 4],
        uv: vec![
            Vec2::new(0.0, uv_scale.y),
            Vec2::new(uv_scale.x, uv_scale.y),
            Vec2::new(uv_scale.x, 0.0),
            Vec2::new(0.0, 0.0),
        ],
        idx: vec![0, 1, 2, 0, 2, 3],
    }
}

/// A quad whose UVs are world-scaled: one texture repeat every `tile` metres.
pub fn quad_tiled(o: Vec3, eu: Vec3, ev: Vec3, tile: f32) -> Mesh {
    quad(o, eu, ev, Vec2::new(eu.length() / tile, ev.length() / tile))
}

/// A planar wall spanned by `eu` x `ev` (normal `eu x ev`) with rectangular holes given in
/// wall coordinates (s0, t0, s1, t1) in metres along `eu` and `ev`. The wall is cut into a grid
/// of cells at every hole edge (no T-junctions); UVs are world-scaled by `tile`.
pub fn wall_with_holes(o: Vec3, eu: Vec3, ev: Vec3, holes: &[[f32; 4]], tile: f32) -> Mesh {
    let (lu, lv) = (eu.length(), ev.length());
    let (du, dv) = (eu / lu, ev / lv);
    let mut ss = vec![0.0, lu];
    let mut ts = vec![0.0, lv];
    for h in holes {
        ss.extend([h[0], h[2]]);
        ts.extend([h[1], h[3]]);
    }
    ss.sort_by(f32::total_cmp);
    ss.dedup();
    ts.sort_by(f32::total_cmp);
    ts.dedup();
    let mut m = Mesh::default();
    for i in 0..ss.len() - 1 {
        for j in 0..ts.len() - 1 {
            let (cs, ct) = (0.5 * (ss[i] + ss[i + 1]), 0.5 * (ts[j] + ts[j + 1]));
            if holes
                .iter()
                .any(|h| cs > h[0] && cs < h[2] && ct > h[1] && ct < h[3])
            {
                continue;
            }
            let mut q = quad(
                o + du * ss[i] + dv * ts[j],
                du * (ss[i + 1] - ss[i]),
                dv * (ts[j + 1] - ts[j]),
                Vec2::ONE,
            );
            for (k, p) in q.pos.iter().enumerate() {
                let s = (*p - o).dot(du);
                let t = (*p - o).dot(dv);
                q.uv[k] = Vec2::new(s / tile, (lv - t) / tile);
            }
            m.append(&q);
        }
    }
    m
}

/// An axis-aligned box from `lo` to `hi` with outward faces; UVs world-scaled by `tile`
/// (or 0..1 per face when `tile` is 0).
pub fn cuboid(lo: Vec3, hi: Vec3, tile: f32) -> Mesh {
    let d = hi - lo;
    let q = |o: Vec3, eu: Vec3, ev: Vec3| {
        if tile > 0.0 {
            quad_tiled(o, eu, ev, tile)
        } else {
            quad(o, eu, ev, Vec2::ONE)
        }
    };
    let (x, y, z) = (Vec3::X * d.x, Vec3::Y * d.y, Vec3::Z * d.z);
    Mesh::merged(&[
        q(lo + z, x, y),      // +z
        q(lo + x, -x, y),     // -z
        q(lo + x + z, -z, y), // +x
        q(lo, z, y),          // -x
        q(lo + y + z, x, -z), // +y
        q(lo, x, z),          // -y
    ])
}

/// A box centred at `c` with half extents `h`.
pub fn cuboid_c(c: Vec3, h: Vec3, tile: f32) -> Mesh {
    cuboid(c - h, c + h, tile)
}

/// A UV sphere of radius `r` centred at `c` (u around +Y from -Z toward +X, v from the top).
pub fn sphere(c: Vec3, r: f32, seg_u: u32, seg_v: u32) -> Mesh {
    let mut m = Mesh::default();
    for j in 0..=seg_v {
        let v = j as f32 / seg_v as f32;
        let th = v * PI;
        for i in 0..=seg_u {
            let u = i as f32 / seg_u as f32;
            let ph = u * 2.0 * PI;
            let n = Vec3::new(th.sin() * ph.sin(), th.cos(), -th.sin() * ph.cos());
            m.pos.push(c + n * r);
            m.nrm.push(n);
            m.uv.push(Vec2::new(u, v));
        }
    }
    let row = seg_u + 1;
    for j in 0..seg_v {
        for i in 0..seg_u {
            let (a, b, c2, d) = (
                j * row + i,
                j * row + i + 1,
                (j + 1) * row + i + 1,
                (j + 1) * row + i,
            );
            if j != 0 {
                m.idx.extend([a, b, c2]);
            }
            if j != seg_v - 1 {
                m.idx.extend([a, c2, d]);
            }
        }
    }
    m
}

/// A vertical open-or-capped cylinder (or cone frustum) around +Y from `y0` (radius `r0`) to
/// `y1` (radius `r1`), centred on `c` in x/z. Caps face down and up.
pub fn cylinder(c: Vec3, r0: f32, r1: f32, y0: f32, y1: f32, seg: u32, caps: bool) -> Mesh {
    let mut m = Mesh::default();
    let slope = (r0 - r1) / (y1 - y0);
    for i in 0..=seg {
        let u = i as f32 / seg as f32;
        let ph = u * 2.0 * PI;
        let dir = Vec3::new(ph.sin(), 0.0, -ph.cos());
        let n = (dir + Vec3::Y * slope).normalize();
        m.pos.push(c + dir * r0 + Vec3::Y * y0);
        m.pos.push(c + dir * r1 + Vec3::Y * y1);
        m.nrm.extend([n, n]);
        m.uv.extend([Vec2::new(u, 1.0), Vec2::new(u, 0.0)]);
    }
    for i in 0..seg {
        let (a, b, c2, d) = (2 * i, 2 * i + 2, 2 * i + 3, 2 * i + 1);
        m.idx.extend([a, c2, b, a, d, c2]);
    }
    if caps {
        for (y, r, up) in [(y0, r0, false), (y1, r1, true)] {
            let base = m.pos.len() as u32;
            let n = if up { Vec3::Y } else { -Vec3::Y };
            m.pos.push(c + Vec3::Y * y);
            m.nrm.push(n);
            m.uv.push(Vec2::splat(0.5));
            for i in 0..=seg {
                let ph = i as f32 / seg as f32 * 2.0 * PI;
                let (s, co) = ph.sin_cos();
                m.pos.push(c + Vec3::new(s * r, y, -co * r));
                m.nrm.push(n);
                m.uv.push(Vec2::new(0.5 + 0.5 * s, 0.5 + 0.5 * co));
            }
            for i in 0..seg {
                let (a, b) = (base + 1 + i, base + 2 + i);
                if up {
                    m.idx.extend([base, b, a])
                } else {
                    m.idx.extend([base, a, b])
                }
            }
        }
    }
    m
}

/// A horizontal disk of radius `r` centred at `c`, facing up (+Y) or down.
pub fn disk(c: Vec3, r: f32, seg: u32, up: bool) -> Mesh {
    let n = if up { Vec3::Y } else { -Vec3::Y };
    let mut m = Mesh {
        pos: vec![c],
        nrm: vec![n],
        uv: vec![Vec2::splat(0.5)],
        idx: vec![],
    };
    for i in 0..=seg {
        let (s, co) = (i as f32 / seg as f32 * 2.0 * PI).sin_cos();
        m.pos.push(c + Vec3::new(s * r, 0.0, -co * r));
        m.nrm.push(n);
        m.uv.push(Vec2::new(0.5 + 0.5 * s, 0.5 + 0.5 * co));
    }
    for i in 0..seg {
        let (a, b) = (1 + i, 2 + i);
        if up {
            m.idx.extend([0, b, a])
        } else {
            m.idx.extend([0, a, b])
        }
    }
    m
}

/// Check that every triangle's winding agrees with its vertex normals (used by self-tests).
pub fn winding_agrees(m: &Mesh) -> bool {
    m.idx.chunks(3).all(|t| {
        let (a, b, c) = (
            m.pos[t[0] as usize],
            m.pos[t[1] as usize],
            m.pos[t[2] as usize],
        );
        let g = (b - a).cross(c - a);
        g.length_squared() < 1e-14
            || g.dot(m.nrm[t[0] as usize] + m.nrm[t[1] as usize] + m.nrm[t[2] as usize]) > 0.0
    })
}
