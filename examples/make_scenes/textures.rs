//! Procedural, tileable textures (deterministic: integer hashing, no RNG state).
//!
//! Colour maps are written sRGB-encoded (glTF base colour and emissive are sRGB); data maps
//! (metallic-roughness, normal, transmission, specular) are linear. Normal maps are
//! OpenGL-style (green toward the image top), computed from a height field.

use glam::Vec3;
use image::{Rgb, RgbImage, Rgba, RgbaImage};
use std::path::Path;

pub fn hash(x: i32, y: i32, seed: u32) -> f32 {
    let mut h = (x as u32).wrapping_mul(0x8da6_b343)
        ^ (y as u32).wrapping_mul(0xd816_3841)
        ^ seed.wrapping_mul(0xcb1a_b31f);
    h ^= h >> 13;
    h = h.wrapping_mul(0x5bd1_e995);
    h ^= h >> 15;
    (h & 0x00ff_ffff) as f32 / 16_777_216.0
}

/// Tileable value noise with lattice period `p` (in lattice cells over [0,1)).
pub fn vnoise(u: f32, v: f32, p: i32, seed: u32) -> f32 {
    let (x, y) = (u * p as f32, v * p as f32);
    let (xi, yi) = (x.floor() as i32, y.floor() as i32);
    let (fx, fy) = (x - xi as f32, y - yi as f32);
    let s = |t: f32| t * t * (3.0 - 2.0 * t);
    let g = |i: i32, j: i32| hash(i.rem_euclid(p), j.rem_euclid(p), seed);
    let a = g(xi, yi) + (g(xi + 1, yi) - g(xi, yi)) * s(fx);
    let b = g(xi, yi + 1) + (g(xi + 1, yi + 1) - g(xi, yi + 1)) * s(fx);
    a + (b - a) * s(fy)
}

/// Fractal sum of `oct` octaves, roughly in [0,1].
pub fn fbm(u: f32, v: f32, p: i32, oct: u32, seed: u32) -> f32 {
    let (mut sum, mut amp, mut norm, mut per) = (0.0, 0.5, 0.0, p);
    for o in 0..oct {
        sum += amp * vnoise(u, v, per, seed + o * 7919);
        norm += amp;
        amp *= 0.5;
        per *= 2;
    }
    sum / norm
}

fn srgb(c: f32) -> u8 {
    let c = c.clamp(0.0, 1.0);
    let s = if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    };
    (s * 255.0 + 0.5) as u8
}

fn lin(c: f32) -> u8 {
    (c.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
}

/// A float field sampled at texel centres, (u, v) in [0,1).
pub fn field(n: u32, f: impl Fn(f32, f32) -> Vec3) -> Vec<Vec3> {
    let mut out = Vec::with_capacity((n * n) as usize);
    for y in 0..n {
        for x in 0..n {
            out.push(f((x as f32 + 0.5) / n as f32, (y as f32 + 0.5) / n as f32));
        }
    }
    out
}

pub fn save_srgb(path: &Path, n: u32, px: &[Vec3]) {
    let img = RgbImage::from_fn(n, n, |x, y| {
        let c = px[(y * n + x) as usize];
        Rgb([srgb(c.x), srgb(c.y), srgb(c.z)])
    });
    img.save(path).unwrap();
}

pub fn save_linear(path: &Path, n: u32, px: &[Vec3]) {
    let img = RgbImage::from_fn(n, n, |x, y| {
        let c = px[(y * n + x) as usize];
        Rgb([lin(c.x), lin(c.y), lin(c.z)])
    });
    img.save(path).unwrap();
}

/// RGBA data map: `rgb` linear, `a` linear (the specular texture's A channel).
pub fn save_linear_rgba(path: &Path, n: u32, px: &[Vec3], a: &[f32]) {
    let img = RgbaImage::from_fn(n, n, |x, y| {
        let i = (y * n + x) as usize;
        let c = px[i];
        Rgba([lin(c.x), lin(c.y), lin(c.z), lin(a[i])])
    });
    img.save(path).unwrap();
}

/// Tangent-space normal map from a tileable height field `h` (metres of relief per texture
/// width `extent` metres).
pub fn normal_map(n: u32, h: &[f32], extent: f32, strength: f32) -> Vec<Vec3> {
    let at =
        |x: i32, y: i32| h[(y.rem_euclid(n as i32) * n as i32 + x.rem_euclid(n as i32)) as usize];
    let d = extent / n as f32;
    let mut out = Vec::with_capacity(h.len());
    for y in 0..n as i32 {
        for x in 0..n as i32 {
            let dhdx = (at(x + 1, y) - at(x - 1, y)) / (2.0 * d) * strength;
            // Image rows grow downward; the normal map's +Y is toward the image top.
            let dhdup = (at(x, y - 1) - at(x, y + 1)) / (2.0 * d) * strength;
            let nn = Vec3::new(-dhdx, -dhdup, 1.0).normalize();
            out.push(nn * 0.5 + Vec3::splat(0.5));
        }
    }
    out
}

/// Rounded-grout tile pattern: returns (distance into the tile from its nearest edge in tile
/// units, tile id) for a `k x k` grid.
pub fn tile_cell(u: f32, v: f32, k: u32) -> (f32, (i32, i32)) {
    let (x, y) = (u * k as f32, v * k as f32);
    let (fx, fy) = (x.fract(), y.fract());
    let e = fx.min(1.0 - fx).min(fy).min(1.0 - fy);
    (e, (x.floor() as i32, y.floor() as i32))
}

pub fn smoothstep(a: f32, b: f32, x: f32) -> f32 {
    let t = ((x - a) / (b - a)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// Wood planks (`rows` planks across v, staggered joints): base colour, roughness, height.
pub fn planks(n: u32, rows: u32, seed: u32) -> (Vec<Vec3>, Vec<f32>, Vec<f32>) {
    let (mut col, mut rough, mut height) = (vec![], vec![], vec![]);
    for p in field(n, |u, v| Vec3::new(u, v, 0.0)) {
        let (u, v) = (p.x, p.y);
        let row = (v * rows as f32).floor() as i32;
        let fv = (v * rows as f32).fract();
        // Two plank lengths per texture, staggered per row.
        let shift = hash(row, 0, seed) * 0.5;
        let su = (u + shift).rem_euclid(1.0) * 2.0;
        let plank = su.floor() as i32;
        let fu = su.fract();
        let id = hash(row, plank, seed + 1);
        let grain = fbm(u * 1.0, v, 4 * rows as i32, 3, seed + 2);
        let rings = ((fv * 9.0 + grain * 6.0 + id * 20.0).sin() * 0.5 + 0.5).powf(3.0);
        let base = Vec3::new(0.43, 0.25, 0.12) * (0.75 + 0.5 * id);
        let c = base.lerp(Vec3::new(0.23, 0.12, 0.05), rings * 0.6 + grain * 0.2);
        // Distance to the nearest joint in texture units (planks are 1/rows wide, 1/2 long).
        let e = (fv.min(1.0 - fv) / rows as f32).min(fu.min(1.0 - fu) * 0.5);
        let groove = smoothstep(0.0, 0.004, e);
        col.push(c * (0.35 + 0.65 * groove));
        rough.push(0.3 + 0.25 * grain + 0.4 * (1.0 - groove));
        height.push(0.0015 * groove + 0.0002 * grain);
    }
    (col, rough, height)
}

/// Plaster: base colour with slight mottling, height for a subtle normal map.
pub fn plaster(n: u32, tint: Vec3, seed: u32) -> (Vec<Vec3>, Vec<f32>) {
    let (mut col, mut h) = (vec![], vec![]);
    for p in field(n, |u, v| Vec3::new(u, v, 0.0)) {
        let a = fbm(p.x, p.y, 6, 4, seed);
        let b = fbm(p.x, p.y, 24, 3, seed + 5);
        col.push(tint * (0.92 + 0.12 * a));
        h.push(0.0006 * b + 0.0004 * a);
    }
    (col, h)
}

/// Square ceramic tiles `k x k`: colour (per-tile variation), grout mask (1 = tile).
pub fn tiles(
    n: u32,
    k: u32,
    tint: Vec3,
    grout: Vec3,
    seed: u32,
) -> (Vec<Vec3>, Vec<f32>, Vec<f32>) {
    let (mut col, mut mask, mut h) = (vec![], vec![], vec![]);
    for p in field(n, |u, v| Vec3::new(u, v, 0.0)) {
        let (e, (i, j)) = tile_cell(p.x, p.y, k);
        let m = smoothstep(0.02, 0.06, e);
        let var = 0.9 + 0.2 * hash(i, j, seed) + 0.05 * fbm(p.x, p.y, 8, 2, seed + 3);
        col.push(grout.lerp(tint * var, m));
        mask.push(m);
        // Bevelled edge plus a faint waviness of the glaze.
        h.push(0.002 * smoothstep(0.0, 0.1, e) + 0.0002 * fbm(p.x, p.y, 4 * k as i32, 2, seed + 9));
    }
    (col, mask, h)
}

/// Brushed-metal roughness streaks along u around `r0`.
pub fn brushed(n: u32, r0: f32, seed: u32) -> Vec<f32> {
    field(n, |u, v| {
        let s = vnoise(u * 0.05, v, 128, seed) * 0.6 + vnoise(u, v, 32, seed + 1) * 0.4;
        Vec3::splat(r0 * (0.8 + 0.4 * s))
    })
    .iter()
    .map(|c| c.x)
    .collect()
}
