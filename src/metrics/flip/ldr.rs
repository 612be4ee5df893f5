//! LDR-ꟻLIP of two linear-RGB images in [0, 1]: the colour pipeline (contrast sensitivity
//! filters in YCxCz, back to linear RGB clamped to the gamut, HyAB distance in Hunt-adjusted
//! CIELAB, compressed and remapped) and the feature pipeline (edges and points of the
//! luminance from first and second Gaussian derivatives), combined per pixel as
//! `color_difference ^ (1 - feature_difference)`. Every filter is separable and clamps its
//! taps to the image border, as the reference implementation does.

use super::color::{
    Rgb, hyab, rgb_to_lab_hunt, rgb_to_xyz, xyz_to_rgb, xyz_to_ycxcz, ycxcz_to_xyz,
};
use rayon::prelude::*;

/// The paper's constants: colour compression q_c, the knee p_c of the remap and its target
/// p_t, the feature filter width w (degrees) and the feature compression q_f.
const QC: f32 = 0.7;
const PC: f32 = 0.4;
const PT: f32 = 0.95;
const GW: f32 = 0.082;
const QF: f32 = 0.5;

const PI: f32 = 3.14159265358979;

/// Contrast sensitivity functions: a sum of Gaussians `a sqrt(pi/b) exp(-pi^2 x^2 / b)` per
/// channel (Y, Cx: one each; Cz: two).
const A1: Rgb = [1.0, 1.0, 34.1];
const B1: Rgb = [0.0047, 0.0053, 0.04];
const A2Z: f32 = 13.5;
const B2: Rgb = [1.0e-5, 1.0e-5, 0.025];

fn csf(x2: f32, a: f32, b: f32) -> f32 {
    let pi_sq = PI * PI;
    a * (PI / b).sqrt() * (-pi_sq * x2 / b).exp()
}

/// The square root of the amplitude, so that the two Cz Gaussians separate into two passes
/// whose outer products sum to the 2-D filter.
fn csf_sqrt(x2: f32, a: f32, b: f32) -> f32 {
    let pi_sq = PI * PI;
    (a * (PI / b).sqrt()).sqrt() * (-pi_sq * x2 / b).exp()
}

/// 1-D taps of the colour filters: (Y, Cx) and the two Cz parts, normalised.
struct SpatialFilter {
    ycx: Vec<[f32; 2]>,
    cz: Vec<[f32; 2]>,
}

impl SpatialFilter {
    fn new(ppd: f32) -> Self {
        let max_b = B1.into_iter().chain(B2).fold(0.0f32, f32::max);
        let pi_sq = PI * PI;
        let radius = (3.0 * (max_b / (2.0 * pi_sq)).sqrt() * ppd).ceil() as i32;
        let dx = 1.0 / ppd;
        let (mut ycx, mut cz) = (Vec::new(), Vec::new());
        let (mut sum_ycx, mut sum_cz) = ([0.0f32; 2], [0.0f32; 2]);
        for i in 0..(2 * radius + 1) {
            let x = (i - radius) as f32 * dx;
            let x2 = x * x;
            let a = [csf(x2, A1[0], B1[0]), csf(x2, A1[1], B1[1])];
            let b = [csf_sqrt(x2, A1[2], B1[2]), csf_sqrt(x2, A2Z, B2[2])];
            for k in 0..2 {
                sum_ycx[k] += a[k];
                sum_cz[k] += b[k];
            }
            ycx.push(a);
            cz.push(b);
        }
        let n_ycx = [1.0 / sum_ycx[0], 1.0 / sum_ycx[1]];
        let n_cz = 1.0 / (sum_cz[0] * sum_cz[0] + sum_cz[1] * sum_cz[1]).sqrt();
        for w in &mut ycx {
            *w = [w[0] * n_ycx[0], w[1] * n_ycx[1]];
        }
        for w in &mut cz {
            *w = [w[0] * n_cz, w[1] * n_cz];
        }
        SpatialFilter { ycx, cz }
    }
}

/// 1-D taps of the feature filters: Gaussian, its first and its second derivative, each
/// normalised (the Gaussian to sum 1, the derivatives' positive and negative parts to +-1).
fn feature_filter(ppd: f32) -> Vec<[f32; 3]> {
    let sd = 0.5 * GW * ppd;
    let radius = (3.0 * sd).ceil() as i32;
    let mut taps = Vec::new();
    let (mut g_sum, mut dg_pos, mut dg_neg, mut ddg_pos, mut ddg_neg) =
        (0.0f32, 0.0, 0.0, 0.0, 0.0);
    for i in 0..(2 * radius + 1) {
        let x = (i - radius) as f32;
        let g = (-(x * x) / (2.0 * sd * sd)).exp();
        g_sum += g;
        let dg = -x * g;
        if dg > 0.0 {
            dg_pos += dg;
        } else {
            dg_neg -= dg;
        }
        let ddg = (x * x / (sd * sd) - 1.0) * g;
        if ddg > 0.0 {
            ddg_pos += ddg;
        } else {
            ddg_neg -= ddg;
        }
        taps.push([g, dg, ddg]);
    }
    for t in &mut taps {
        *t = [
            t[0] / g_sum,
            t[1] / if t[1] > 0.0 { dg_pos } else { dg_neg },
            t[2] / if t[2] > 0.0 { ddg_pos } else { ddg_neg },
        ];
    }
    taps
}

/// Index `i + d` clamped to `[0, n)`.
#[inline]
fn clamp_index(i: usize, d: i32, n: usize) -> usize {
    (i as i64 + d as i64).clamp(0, n as i64 - 1) as usize
}

/// Per-pixel colour difference in [0, 1] (before the feature term).
fn color_difference(r: &[Rgb], t: &[Rgb], w: usize, h: usize, f: &SpatialFilter) -> Vec<f32> {
    let half = (f.ycx.len() / 2) as i32;
    // Horizontal pass: (Y, Cx) through their filters, Cz through both Cz parts.
    let horizontal = |img: &[Rgb]| -> Vec<[f32; 4]> {
        (0..h)
            .into_par_iter()
            .flat_map_iter(|y| {
                (0..w).map(move |x| {
                    let mut acc = [0.0f32; 4];
                    for d in -half..=half {
                        let c = img[y * w + clamp_index(x, d, w)];
                        let (a, b) = (f.ycx[(d + half) as usize], f.cz[(d + half) as usize]);
                        acc[0] += a[0] * c[0];
                        acc[1] += a[1] * c[1];
                        acc[2] += b[0] * c[2];
                        acc[3] += b[1] * c[2];
                    }
                    acc
                })
            })
            .collect()
    };
    let (hr, ht) = (horizontal(r), horizontal(t));
    let cmax = hyab(
        rgb_to_lab_hunt([0.0, 1.0, 0.0]),
        rgb_to_lab_hunt([0.0, 0.0, 1.0]),
    )
    .powf(QC);
    let pccmax = PC * cmax;
    (0..h)
        .into_par_iter()
        .flat_map_iter(|y| {
            let (hr, ht) = (&hr, &ht);
            (0..w).map(move |x| {
                let mut ar = [0.0f32; 4];
                let mut at = [0.0f32; 4];
                for d in -half..=half {
                    let i = clamp_index(y, d, h) * w + x;
                    let (a, b) = (f.ycx[(d + half) as usize], f.cz[(d + half) as usize]);
                    for (acc, src) in [(&mut ar, hr[i]), (&mut at, ht[i])] {
                        acc[0] += a[0] * src[0];
                        acc[1] += a[1] * src[1];
                        acc[2] += b[0] * src[2];
                        acc[3] += b[1] * src[3];
                    }
                }
                let to_lab = |v: [f32; 4]| {
                    let rgb = xyz_to_rgb(ycxcz_to_xyz([v[0], v[1], v[2] + v[3]]));
                    rgb_to_lab_hunt(rgb.map(|c| c.clamp(0.0, 1.0)))
                };
                let cd = hyab(to_lab(ar), to_lab(at)).powf(QC);
                if cd < pccmax {
                    cd * (PT / pccmax)
                } else {
                    PT + ((cd - pccmax) / (cmax - pccmax)) * (1.0 - PT)
                }
            })
        })
        .collect()
}

/// The FLIP error map of `test` against `reference`, both linear RGB (clamped to [0, 1]
/// here), row-major `w` x `h`, at `ppd` pixels per degree.
pub fn ldr_flip_linear(reference: &[Rgb], test: &[Rgb], w: usize, h: usize, ppd: f32) -> Vec<f32> {
    let to_ycxcz = |img: &[Rgb]| -> Vec<Rgb> {
        img.par_iter()
            .map(|c| xyz_to_ycxcz(rgb_to_xyz(c.map(|v| v.clamp(0.0, 1.0)))))
            .collect()
    };
    let (r, t) = (to_ycxcz(reference), to_ycxcz(test));
    let color = color_difference(&r, &t, w, h, &SpatialFilter::new(ppd));

    let taps = feature_filter(ppd);
    let half = (taps.len() / 2) as i32;
    let (one_116, sixteen_116) = (1.0f32 / 116.0, 16.0f32 / 116.0);
    // Horizontal pass on the normalised luminance: (d/dx, d2/dx2, Gaussian).
    let horizontal = |img: &[Rgb]| -> Vec<[f32; 3]> {
        (0..h)
            .into_par_iter()
            .flat_map_iter(|y| {
                let taps = &taps;
                (0..w).map(move |x| {
                    let mut acc = [0.0f32; 3];
                    for d in -half..=half {
                        let v = img[y * w + clamp_index(x, d, w)][0] * one_116 + sixteen_116;
                        let k = taps[(d + half) as usize];
                        acc[0] += k[1] * v;
                        acc[1] += k[2] * v;
                        acc[2] += k[0] * v;
                    }
                    acc
                })
            })
            .collect()
    };
    let (hr, ht) = (horizontal(&r), horizontal(&t));
    let norm = 1.0 / 2.0f32.sqrt();
    (0..h)
        .into_par_iter()
        .flat_map_iter(|y| {
            let (hr, ht, taps, color) = (&hr, &ht, &taps, &color);
            (0..w).map(move |x| {
                // (dx, ddx, dy, ddy) for reference and test.
                let mut ar = [0.0f32; 4];
                let mut at = [0.0f32; 4];
                for d in -half..=half {
                    let i = clamp_index(y, d, h) * w + x;
                    let k = taps[(d + half) as usize];
                    for (acc, s) in [(&mut ar, hr[i]), (&mut at, ht[i])] {
                        acc[0] += k[0] * s[0];
                        acc[1] += k[0] * s[1];
                        acc[2] += k[1] * s[2];
                        acc[3] += k[2] * s[2];
                    }
                }
                let edge = |a: [f32; 4]| (a[0] * a[0] + a[2] * a[2]).sqrt();
                let point = |a: [f32; 4]| (a[1] * a[1] + a[3] * a[3]).sqrt();
                let de = (edge(ar) - edge(at)).abs();
                let dp = (point(ar) - point(at)).abs();
                let feature = (norm * de.max(dp)).powf(QF);
                color[y * w + x].powf(1.0 - feature)
            })
        })
        .collect()
}
