//! SSIM (Wang, Bovik, Sheikh and Simoncelli 2004): local means, variances and covariance under
//! a Gaussian window of σ = 1.5 (11 taps: truncated at 3.5 σ), population covariances,
//! `C1 = (0.01 L)^2`, `C2 = (0.03 L)^2` with data range L = 1, per channel, in f64.
//!
//! This is scikit-image's `structural_similarity(gaussian_weights=True, sigma=1.5,
//! use_sample_covariance=False, data_range=1)`: the window is applied as a separable filter
//! with the image mirrored at its border (`d c b a | a b c d`); the mean SSIM drops a border of
//! 5 pixels (the window radius) where the window leaves the image. The map returned here keeps
//! every pixel and says which are inside that border.

use rayon::prelude::*;

/// The window radius in pixels (`int(3.5 σ + 0.5)` for σ = 1.5).
pub const RADIUS: usize = 5;
const SIGMA: f64 = 1.5;
const C1: f64 = 0.01 * 0.01;
const C2: f64 = 0.03 * 0.03;

/// Normalised 1-D Gaussian taps, `2 RADIUS + 1` of them.
fn taps() -> Vec<f64> {
    let r = RADIUS as i64;
    let w: Vec<f64> = (-r..=r)
        .map(|x| (-0.5 / (SIGMA * SIGMA) * (x * x) as f64).exp())
        .collect();
    let s: f64 = w.iter().sum();
    w.into_iter().map(|v| v / s).collect()
}

/// Mirror `i` (possibly out of range by up to the radius) into `[0, n)`: half-sample symmetric.
fn reflect(i: i64, n: usize) -> usize {
    let n = n as i64;
    let period = 2 * n;
    let mut j = i.rem_euclid(period);
    if j >= n {
        j = period - 1 - j;
    }
    j as usize
}

/// Separable Gaussian filter of a single-channel row-major image.
fn blur(img: &[f64], w: usize, h: usize, k: &[f64]) -> Vec<f64> {
    let r = (k.len() / 2) as i64;
    // Along the columns first (axis 0, as scipy.ndimage does), then the rows.
    let mut tmp = vec![0.0; w * h];
    tmp.par_chunks_mut(w).enumerate().for_each(|(y, row)| {
        for (x, out) in row.iter_mut().enumerate() {
            let mut s = 0.0;
            for (j, kv) in k.iter().enumerate() {
                s += kv * img[reflect(y as i64 + j as i64 - r, h) * w + x];
            }
            *out = s;
        }
    });
    let mut out = vec![0.0; w * h];
    out.par_chunks_mut(w).enumerate().for_each(|(y, row)| {
        let src = &tmp[y * w..(y + 1) * w];
        for (x, o) in row.iter_mut().enumerate() {
            let mut s = 0.0;
            for (j, kv) in k.iter().enumerate() {
                s += kv * src[reflect(x as i64 + j as i64 - r, w)];
            }
            *o = s;
        }
    });
    out
}

/// The SSIM map of one channel.
fn ssim_channel(x: &[f64], y: &[f64], w: usize, h: usize, k: &[f64]) -> Vec<f64> {
    let prod = |a: &[f64], b: &[f64]| -> Vec<f64> { a.iter().zip(b).map(|(p, q)| p * q).collect() };
    let ux = blur(x, w, h, k);
    let uy = blur(y, w, h, k);
    let uxx = blur(&prod(x, x), w, h, k);
    let uyy = blur(&prod(y, y), w, h, k);
    let uxy = blur(&prod(x, y), w, h, k);
    (0..w * h)
        .map(|i| {
            let (mx, my) = (ux[i], uy[i]);
            let vx = uxx[i] - mx * mx;
            let vy = uyy[i] - my * my;
            let vxy = uxy[i] - mx * my;
            let a1 = 2.0 * mx * my + C1;
            let a2 = 2.0 * vxy + C2;
            let b1 = mx * mx + my * my + C1;
            let b2 = vx + vy + C2;
            (a1 * a2) / (b1 * b2)
        })
        .collect()
}

/// Per-pixel SSIM, averaged over the three channels, of two display-referred images
/// (values in [0, 1]), row-major `w` x `h`.
pub fn ssim_map(a: &[[f32; 3]], b: &[[f32; 3]], w: usize, h: usize) -> Vec<f64> {
    let k = taps();
    let mut sum = vec![0.0; w * h];
    for c in 0..3 {
        let x: Vec<f64> = a.iter().map(|p| p[c] as f64).collect();
        let y: Vec<f64> = b.iter().map(|p| p[c] as f64).collect();
        for (s, v) in sum.iter_mut().zip(ssim_channel(&x, &y, w, h, &k)) {
            *s += v / 3.0;
        }
    }
    sum
}

/// Whether pixel `i` of a `w` x `h` image lies inside the border the mean SSIM drops.
pub fn inside(i: usize, w: usize, h: usize) -> bool {
    let (x, y) = (i % w, i / w);
    x >= RADIUS && y >= RADIUS && x + RADIUS < w && y + RADIUS < h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reflect_is_half_sample_symmetric() {
        let got: Vec<usize> = (-3..8).map(|i| reflect(i, 5)).collect();
        assert_eq!(got, [2, 1, 0, 0, 1, 2, 3, 4, 4, 3, 2]);
    }

    #[test]
    fn identical_is_one_and_taps_are_eleven() {
        assert_eq!(taps().len(), 11);
        let img: Vec<[f32; 3]> = (0..20 * 16)
            .map(|i| [(i % 7) as f32 / 7.0, 0.5, 0.1])
            .collect();
        assert!(
            ssim_map(&img, &img, 20, 16)
                .iter()
                .all(|&s| (s - 1.0).abs() < 1e-12)
        );
    }
}
