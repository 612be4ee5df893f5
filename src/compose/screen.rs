//! Screen-space composition (the ePBR way): only what a decomposition network could predict
//! from one photo — N, D, A, R, M, T, ior, ks, E, B, the emission Le and the camera
//! intrinsics — and nothing else the tracer knows.
//!
//! Per surface pixel, with `wo` the direction to the camera, `c = N . wo`,
//! `F0 = lerp(F0_eta, A, M)`, `F(c) = F0 + (1 - F0)(1 - c)^5`:
//!
//! `I = Le + (1-T)(1-M) A E + T (1 - F(c)) B~ + ks (F0 DFG1(c, R) + DFG2(c, R)) L~r`
//!
//! - `B~` is B pre-filtered over the view directions within the transmission lobe
//!   (`sigma = SQRT_2 alpha_t`, see [`lobe_width`]); where B does not exist (a surface made
//!   transparent by an edit), the image around the edited region (the first three terms,
//!   filled inward from outside it) stands in for it.
//! - `L~r` is the radiance arriving along the mirror direction `wr`, pre-filtered over the
//!   mirror directions within the specular lobe (`sigma = SQRT_2 alpha`): found by marching
//!   `wr` against D in the *source* image (`--ssr-source composed`: the first three terms of
//!   this very composition; `beauty`: the traced image), or, with `--oracle`, the traced `Lm`.
//!   Where the march finds nothing: the environment at the ray's vanishing point if that is a
//!   background pixel, else the **fallback** `E` (the cosine-weighted mean radiance over the
//!   hemisphere, exact under uniform light); hits within 5 % of the screen border fade to the
//!   fallback.
//! - Background pixels (alpha = 0, or D = +inf) show Le (the environment).

use super::ComposeError;
use super::buffers::{Buffers, Ch};
use super::dfg::Dfg;
use super::exact::Factors;
use super::pyramid::DirPyramid;
use super::ssr::{Marcher, Trace};
use super::{Settings, SsrSource};
use crate::bsdf::fresnel::schlick_weight;
use crate::bsdf::{alpha_t, roughness_to_alpha};
use glam::Vec3;
use rayon::prelude::*;

/// How the mirror radiance of each pixel was found.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct ReflectionStats {
    /// Surface pixels with a specular weight.
    pub pixels: usize,
    /// Marched rays that met a visible surface.
    pub hits: usize,
    /// Rays whose direction shows the environment on screen.
    pub sky: usize,
    /// Rays that took the fallback (E).
    pub fallback: usize,
    /// Pixels that used the traced Lm (`--oracle`).
    pub oracle: usize,
    /// Rough pixels not traced themselves, filled by the filter from their traced neighbours.
    pub filled: usize,
}

/// Angular width (radians) of a GGX lobe of width alpha for the pre-filter: the reflected
/// directions of a Beckmann lobe of the same alpha spread by `sqrt(2) alpha` (twice its
/// per-axis slope deviation alpha / sqrt(2)); capped at 1 radian.
#[inline]
pub fn lobe_width(alpha: f32) -> f32 {
    (std::f32::consts::SQRT_2 * alpha).min(1.0)
}

/// A pixel whose filter footprint spans this many pixels or more is traced only on even rows
/// and columns (a quarter of them); the filter, which averages at least 2x2 pixels there
/// anyway, fills the others.
pub const SUBSAMPLE_PX: f32 = 4.0;

/// Where the background seen through glass is assumed to lie, as a fraction `d / (dist + d)`
/// (d: its distance behind the surface, dist: the surface's from the camera): 1/2, as far
/// behind as the surface is in front. It scales the blur footprint of B (B holds no distance).
pub const RHO_BEHIND: f32 = 0.5;

/// How fast the mirror direction turns from pixel i to its neighbours (radians per pixel): per
/// image axis the smaller change toward either neighbour (so a neighbour on another surface
/// does not count when the other one is on the same), the larger of the two axes; 1/f (a
/// plane) when no neighbour has a mirror direction.
fn mirror_gradient(i: usize, w: usize, h: usize, wr: &[Vec3], valid: &[bool], fpx: f32) -> f32 {
    let (x, y) = (i % w, i / w);
    let change = |q: Option<usize>| q.filter(|&q| valid[q]).map(|q| (wr[q] - wr[i]).length());
    let axis = |a: Option<usize>, b: Option<usize>| match (change(a), change(b)) {
        (Some(u), Some(v)) => Some(u.min(v)),
        (u, v) => u.or(v),
    };
    let gx = axis((x > 0).then(|| i - 1), (x + 1 < w).then(|| i + 1));
    let gy = axis((y > 0).then(|| i - w), (y + 1 < h).then(|| i + w));
    match (gx, gy) {
        (None, None) => 1.0 / fpx,
        (a, b) => a.unwrap_or(0.0).max(b.unwrap_or(0.0)).max(0.1 / fpx),
    }
}

/// Compose in screen space. `edited` marks pixels changed by edits (for the B stand-in).
pub fn compose(
    buf: &Buffers,
    settings: &Settings,
    edited: &[bool],
) -> Result<(Vec<Vec3>, ReflectionStats), ComposeError> {
    let what = "--mode screen-space";
    let (w, h) = (buf.width, buf.height);
    let cam = buf.camera.ok_or_else(|| {
        ComposeError::Input(format!(
            "{}: --mode screen-space needs the camera intrinsics (meta.json's camera, or [camera] in the mapping file)",
            buf.source
        ))
    })?;
    let f = Factors::of(buf, what)?;
    let n = buf.rgb(Ch::N, what)?;
    let r = buf.scalar(Ch::R, what)?;
    let e = buf.rgb(Ch::E, what)?;
    let le = buf.rgb(Ch::Le, what)?;
    let b = buf.rgb(Ch::B, what)?;
    let depth = buf.scalar_opt(Ch::D);
    let lm = if settings.oracle {
        Some(buf.rgb(Ch::Lm, "--oracle (render with --x-extra mirror)")?)
    } else {
        None
    };
    let beauty = match (settings.ssr_source, settings.oracle) {
        (SsrSource::Beauty, false) => Some(buf.rgb(Ch::Beauty, "--ssr-source beauty")?),
        _ => None,
    };
    let bg = buf.background();
    let dfg = Dfg::shared();
    let fpx = cam.focal_px;

    // Geometry per pixel: view direction v (camera to pixel), cos_o, mirror direction.
    let geo: Vec<(Vec3, f32, Vec3)> = (0..w * h)
        .into_par_iter()
        .map(|i| {
            let v = cam
                .dir((i % w) as f32 + 0.5, (i / w) as f32 + 0.5)
                .normalize();
            let wo = -v;
            let c = n[i].dot(wo);
            let wr = (2.0 * c * n[i] - wo).normalize_or_zero();
            (v, c.clamp(1e-4, 1.0), wr)
        })
        .collect();

    // B pre-filtered over view directions, where it exists (T > 0 in the render). Pixels made
    // transparent by an edit (B = 0 there) take the image around them (below).
    let has_b: Vec<f32> = (0..w * h)
        .map(|i| (f.t[i] > 0.0 && !bg[i] && b[i] != Vec3::ZERO) as u8 as f32)
        .collect();
    let views: Vec<Vec3> = geo.iter().map(|g| g.0).collect();
    let b_pyr =
        f.t.iter()
            .any(|&t| t > 0.0)
            .then(|| DirPyramid::new(w, h, b, &views, &has_b));
    let b_f: Vec<Vec3> = (0..w * h)
        .into_par_iter()
        .map(|i| {
            let Some(p) = &b_pyr else { return Vec3::ZERO };
            if !(f.t[i] > 0.0) || has_b[i] == 0.0 {
                return Vec3::ZERO;
            }
            let sigma = lobe_width(alpha_t(roughness_to_alpha(r[i]), f.ior[i]));
            let (x, y) = ((i % w) as f32 + 0.5, (i / w) as f32 + 0.5);
            p.query(x, y, views[i], sigma, RHO_BEHIND * sigma * fpx)
                .unwrap_or(b[i])
        })
        .collect();

    // The diffuse, emission and transmission terms (the marched source by default).
    let fresnel = |i: usize| {
        let wt = schlick_weight(geo[i].1);
        f.weights(i).f0 * (1.0 - wt) + Vec3::splat(wt)
    };
    let mut base: Vec<Vec3> = (0..w * h)
        .into_par_iter()
        .map(|i| {
            if bg[i] {
                return le[i];
            }
            let wts = f.weights(i);
            le[i] + wts.diffuse * e[i] + wts.transmission * (Vec3::ONE - fresnel(i)) * b_f[i]
        })
        .collect();
    // Surfaces made transparent where the render has no B: the image around them.
    let needs_fill: Vec<usize> = (0..w * h)
        .filter(|&i| f.t[i] > 0.0 && has_b[i] == 0.0 && edited[i] && !bg[i])
        .collect();
    if !needs_fill.is_empty() {
        let outside: Vec<f32> = edited.iter().map(|&m| (!m) as u8 as f32).collect();
        let fill = DirPyramid::new(w, h, &base, &views, &outside);
        for &i in &needs_fill {
            let (x, y) = ((i % w) as f32 + 0.5, (i / w) as f32 + 0.5);
            let bi = fill.fill(x, y).unwrap_or(Vec3::ZERO);
            base[i] += f.weights(i).transmission * (Vec3::ONE - fresnel(i)) * bi;
        }
    }

    // Mirror radiance per pixel: oracle, or marched in the source image.
    let specular: Vec<bool> = (0..w * h)
        .map(|i| !bg[i] && f.ks[i] > 0.0 && geo[i].2 != Vec3::ZERO)
        .collect();
    let source: &[Vec3] = beauty.unwrap_or(&base);
    let max_depth = depth
        .map(|d| {
            d.iter()
                .filter(|v| v.is_finite())
                .fold(0.0f32, |a, &b| a.max(b))
        })
        .unwrap_or(0.0);
    let marcher = depth.map(|d| Marcher {
        w,
        h,
        cam,
        depth: d,
        normal: n,
        max_depth,
    });
    let mirrors: Vec<Vec3> = geo.iter().map(|g| g.2).collect();
    // Lobe widths and how fast the mirror direction turns: the filter footprint at rho = 1.
    let lobe: Vec<(f32, f32)> = (0..w * h)
        .into_par_iter()
        .map(|i| {
            if !specular[i] {
                return (0.0, 0.0);
            }
            let sigma = lobe_width(roughness_to_alpha(r[i]));
            (
                sigma,
                sigma / mirror_gradient(i, w, h, &mirrors, &specular, fpx),
            )
        })
        .collect();
    // Pixels whose footprint spans SUBSAMPLE_PX pixels or more are traced on even rows and
    // columns only; the filter fills the others from them.
    let traced: Vec<bool> = (0..w * h)
        .map(|i| {
            specular[i] && (lobe[i].1 < SUBSAMPLE_PX || ((i % w) % 2 == 0 && (i / w) % 2 == 0))
        })
        .collect();
    // (radiance, how it was found, rho = d / (dist + d) of the marched hit, 1 if none).
    let mut found: Vec<(Vec3, u8, f32)> = (0..w * h)
        .into_par_iter()
        .map(|i| {
            if !traced[i] {
                return (Vec3::ZERO, 0, 1.0);
            }
            let hit = marcher.as_ref().map(|m| {
                let p = geo[i].0 * (depth.unwrap()[i] / -geo[i].0.z);
                (m.trace(i, p, n[i], geo[i].2), p.length())
            });
            let rho = match hit {
                Some((Trace::Hit { dist, .. }, to_camera)) => dist / (to_camera + dist),
                _ => 1.0,
            };
            if let Some(lm) = lm {
                return (lm[i], 4, rho);
            }
            match hit {
                Some((Trace::Hit { x, y, fade, .. }, _)) => {
                    let k = (y as usize).min(h - 1) * w + (x as usize).min(w - 1);
                    (source[k] * fade + e[i] * (1.0 - fade), 1, rho)
                }
                Some((Trace::Sky { index }, _)) => (source[index], 2, rho),
                _ => (e[i], 3, rho),
            }
        })
        .collect();
    let mut stats = ReflectionStats::default();
    for i in 0..w * h {
        if !specular[i] {
            continue;
        }
        stats.pixels += 1;
        match found[i].1 {
            0 => {
                // Not traced: rho of the traced pixel of its 2x2 block.
                stats.filled += 1;
                let k = (i / w) / 2 * 2 * w + (i % w) / 2 * 2;
                found[i].2 = if traced[k] { found[k].2 } else { 1.0 };
            }
            1 => stats.hits += 1,
            2 => stats.sky += 1,
            3 => stats.fallback += 1,
            _ => stats.oracle += 1,
        }
    }
    let radiance: Vec<Vec3> = found.iter().map(|f| f.0).collect();
    let weights: Vec<f32> = traced.iter().map(|&s| s as u8 as f32).collect();
    let pyr = DirPyramid::new(w, h, &radiance, &mirrors, &weights);
    let out = (0..w * h)
        .into_par_iter()
        .map(|i| {
            if !specular[i] {
                return base[i];
            }
            let (x, y) = ((i % w) as f32 + 0.5, (i / w) as f32 + 0.5);
            let (sigma, reach) = lobe[i];
            let floor = if traced[i] { 1.0 } else { 2.0 };
            let footprint = (found[i].2 * reach).clamp(floor, w.max(h) as f32);
            let lr = pyr
                .query(x, y, mirrors[i], sigma, footprint)
                .unwrap_or(radiance[i]);
            let (d1, d2) = dfg.lookup(geo[i].1, r[i]);
            let wts = f.weights(i);
            base[i] + wts.specular * (wts.f0 * d1 + Vec3::splat(d2)) * lr
        })
        .collect();
    Ok((out, stats))
}
