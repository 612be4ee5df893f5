//! A directional filter pyramid: the compositor's pre-filter by roughness.
//!
//! Each pixel carries a value (radiance), a unit direction (the mirror direction for
//! reflections, the view direction for what is seen through glass) and a weight (0 where the
//! value is undefined). Level 0 is the image; each coarser level averages 2x2 texels of the
//! one below, weighted (values, directions and weights are stored premultiplied by weight).
//!
//! A query at pixel p for direction `dir`, angular width `sigma` (radians) and a footprint of
//! `footprint` pixels reads the level whose texels span the footprint, bilinear over its 4
//! nearest texels and trilinear between two levels, and weights every texel by its coverage
//! times `exp((dir . d_t - 1) / sigma^2)` (≈ a Gaussian of width sigma in the angle between
//! `dir` and the texel's mean direction d_t), times the texel's directional coherence
//! |Σ w d| / Σ w. So the result is an average of the values over the directions within the
//! lobe and the footprint: the split-sum pre-filter, with the pixels of the image as samples
//! of the incident radiance. Where no texel of similar direction is found, coarser levels are
//! tried, then finer ones down to the pixel itself.

use glam::Vec3;
use rayon::prelude::*;

struct Level {
    w: usize,
    h: usize,
    /// Σ w v, Σ w d, Σ w (averaged over the 2^l x 2^l footprint).
    v: Vec<Vec3>,
    d: Vec<Vec3>,
    wt: Vec<f32>,
}

pub struct DirPyramid {
    levels: Vec<Level>,
}

impl DirPyramid {
    /// Build from per-pixel values, unit directions and weights (row-major, `w` x `h`).
    pub fn new(w: usize, h: usize, values: &[Vec3], dirs: &[Vec3], weights: &[f32]) -> Self {
        let base = Level {
            w,
            h,
            v: values
                .par_iter()
                .zip(weights)
                .map(|(&v, &k)| v * k)
                .collect(),
            d: dirs.par_iter().zip(weights).map(|(&d, &k)| d * k).collect(),
            wt: weights.to_vec(),
        };
        let mut levels = vec![base];
        while {
            let l = levels.last().unwrap();
            l.w > 1 || l.h > 1
        } {
            let next = downsample(levels.last().unwrap());
            levels.push(next);
        }
        DirPyramid { levels }
    }

    pub fn top_level(&self) -> usize {
        self.levels.len() - 1
    }

    /// Weighted average at one level around level-0 point (x, y) (pixel centres at i + 0.5);
    /// None when no texel contributes.
    fn at_level(&self, l: usize, x: f32, y: f32, dir: Vec3, inv_s2: f32) -> Option<(Vec3, f32)> {
        let lv = &self.levels[l];
        let s = (1u32 << l) as f32;
        let fx = (x / s - 0.5).clamp(0.0, (lv.w - 1) as f32);
        let fy = (y / s - 0.5).clamp(0.0, (lv.h - 1) as f32);
        let (x0, y0) = (fx as usize, fy as usize);
        let (x1, y1) = ((x0 + 1).min(lv.w - 1), (y0 + 1).min(lv.h - 1));
        let (tx, ty) = (fx - x0 as f32, fy - y0 as f32);
        let mut acc = Vec3::ZERO;
        let mut gsum = 0.0f32;
        for (xi, yi, b) in [
            (x0, y0, (1.0 - tx) * (1.0 - ty)),
            (x1, y0, tx * (1.0 - ty)),
            (x0, y1, (1.0 - tx) * ty),
            (x1, y1, tx * ty),
        ] {
            let k = yi * lv.w + xi;
            let wt = lv.wt[k];
            if !(wt > 0.0) || b <= 0.0 {
                continue;
            }
            let dsum = lv.d[k];
            let len = dsum.length();
            let coherence = len / wt;
            let cos = if len > 0.0 { dir.dot(dsum) / len } else { 0.0 };
            let g = b * wt * coherence * ((cos - 1.0) * inv_s2).exp();
            if g > 0.0 {
                acc += lv.v[k] * (g / wt);
                gsum += g;
            }
        }
        (gsum > 1e-12).then(|| (acc / gsum, gsum))
    }

    /// Pre-filtered value at level-0 point (x, y) for direction `dir`, lobe width `sigma`
    /// (radians) and a footprint of `footprint` pixels. None only when nothing contributes.
    pub fn query(&self, x: f32, y: f32, dir: Vec3, sigma: f32, footprint: f32) -> Option<Vec3> {
        let level = footprint
            .max(1.0)
            .log2()
            .clamp(0.0, self.top_level() as f32);
        let inv_s2 = 1.0 / (sigma * sigma).max(1e-8);
        let lo = level.floor() as usize;
        let t = level - lo as f32;
        let hi = (lo + 1).min(self.top_level());
        let a = self.at_level(lo, x, y, dir, inv_s2);
        let b = if t > 0.0 && hi != lo {
            self.at_level(hi, x, y, dir, inv_s2)
        } else {
            None
        };
        match (a, b) {
            (Some((va, _)), Some((vb, _))) => return Some(va * (1.0 - t) + vb * t),
            (Some((va, _)), None) => return Some(va),
            (None, Some((vb, _))) => return Some(vb),
            (None, None) => {}
        }
        // Nothing of similar direction here: coarser levels (pixels of this one's weight 0,
        // filled from around), then finer ones.
        (hi + 1..=self.top_level())
            .chain((0..lo).rev())
            .find_map(|l| self.at_level(l, x, y, dir, inv_s2).map(|(v, _)| v))
    }

    /// Average of the values at the coarsest level around (x, y) that has any weight, ignoring
    /// directions: a pull-push fill for pixels whose own weight is 0.
    pub fn fill(&self, x: f32, y: f32) -> Option<Vec3> {
        (0..=self.top_level()).find_map(|l| {
            let lv = &self.levels[l];
            let s = (1u32 << l) as f32;
            let xi = ((x / s) as usize).min(lv.w - 1);
            let yi = ((y / s) as usize).min(lv.h - 1);
            let k = yi * lv.w + xi;
            (lv.wt[k] > 0.0).then(|| lv.v[k] / lv.wt[k])
        })
    }
}

fn downsample(l: &Level) -> Level {
    let (w, h) = (l.w.div_ceil(2), l.h.div_ceil(2));
    let rows: Vec<(Vec<Vec3>, Vec<Vec3>, Vec<f32>)> = (0..h)
        .into_par_iter()
        .map(|y| {
            let mut v = Vec::with_capacity(w);
            let mut d = Vec::with_capacity(w);
            let mut wt = Vec::with_capacity(w);
            for x in 0..w {
                let (mut sv, mut sd, mut sw) = (Vec3::ZERO, Vec3::ZERO, 0.0f32);
                for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                    // Odd sizes: the last texel counts twice (clamped).
                    let (xx, yy) = ((2 * x + dx).min(l.w - 1), (2 * y + dy).min(l.h - 1));
                    let k = yy * l.w + xx;
                    sv += l.v[k];
                    sd += l.d[k];
                    sw += l.wt[k];
                }
                v.push(sv * 0.25);
                d.push(sd * 0.25);
                wt.push(sw * 0.25);
            }
            (v, d, wt)
        })
        .collect();
    let mut out = Level {
        w,
        h,
        v: Vec::with_capacity(w * h),
        d: Vec::with_capacity(w * h),
        wt: Vec::with_capacity(w * h),
    };
    for (v, d, wt) in rows {
        out.v.extend(v);
        out.d.extend(d);
        out.wt.extend(wt);
    }
    out
}
