//! One image against its reference: the per-pixel error maps and every metric over every mask.
//!
//! - on HDR values: relMSE `mean((x - r)^2 / (r^2 + 0.01))` (the project's ε), MAE
//!   `mean|x - r|`, RMSE `sqrt(mean (x - r)^2)`, means over pixels and channels;
//! - on tonemapped values (clamped to [0, 1] and sRGB-encoded as the previews, in f32, not
//!   quantised): PSNR `10 log10(1 / MSE)` (peak 1), SSIM ([`super::ssim`]), LDR-ꟻLIP;
//! - HDR-ꟻLIP on the HDR pair ([`super::flip::hdr`]).
//!
//! A masked number is the mean of the whole image's per-pixel map over the mask's pixels (for
//! SSIM, those inside the 5-pixel border the whole-image SSIM drops too).

use super::flip::{self, Exposures};
use super::input::{CompareError, Image};
use super::masks::{Classes, Mask};
use super::ssim;
use crate::math::color::linear_to_srgb;
use std::collections::BTreeMap;

/// The relMSE regulariser: `(x - r)^2 / (r^2 + EPS)`.
pub const RELMSE_EPS: f64 = 0.01;

/// Every metric over one mask. `None` where the mask is empty (or, for SSIM, has no pixel
/// inside the border); a PSNR of `None` on a non-empty mask means the images are identical
/// there (infinite PSNR).
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct MaskMetrics {
    pub pixels: usize,
    pub fraction: f64,
    #[serde(rename = "relMSE")]
    pub relmse: Option<f64>,
    #[serde(rename = "MAE")]
    pub mae: Option<f64>,
    #[serde(rename = "RMSE")]
    pub rmse: Option<f64>,
    #[serde(rename = "PSNR")]
    pub psnr: Option<f64>,
    #[serde(rename = "SSIM")]
    pub ssim: Option<f64>,
    #[serde(rename = "FLIP")]
    pub flip: Option<f64>,
    #[serde(rename = "HDR_FLIP")]
    pub hdr_flip: Option<f64>,
}

/// The per-pixel maps every number is a masked mean of.
pub struct Maps {
    pub relmse: Vec<f32>,
    pub abs: Vec<f32>,
    pub sq: Vec<f32>,
    pub ldr_sq: Vec<f32>,
    pub ssim: Vec<f64>,
    pub flip: Vec<f32>,
    pub hdr_flip: Vec<f32>,
}

/// A finished comparison.
pub struct Pair {
    pub width: usize,
    pub height: usize,
    /// The image (scaled when fitted) and the reference, tonemapped.
    pub image_ldr: Vec<[f32; 3]>,
    pub reference_ldr: Vec<[f32; 3]>,
    /// The image (scaled when fitted) and the reference, HDR.
    pub image: Image,
    pub reference: Image,
    pub maps: Maps,
    pub classes: Classes,
    /// The scale applied to the image (1 without --fit-scale).
    pub scale: f64,
    pub exposures: Exposures,
    pub metrics: BTreeMap<Mask, MaskMetrics>,
}

/// The tonemap of the previews and of the LDR metrics: clamp to [0, 1], sRGB-encode.
pub fn tonemap(px: &[[f32; 3]]) -> Vec<[f32; 3]> {
    px.iter().map(|c| c.map(linear_to_srgb)).collect()
}

/// The least-squares scale `s` minimising `sum (s x - r)^2` over all pixels and channels.
pub fn fit_scale(image: &Image, reference: &Image) -> Option<f64> {
    let (mut xr, mut xx) = (0.0f64, 0.0f64);
    for (x, r) in image.px.iter().zip(&reference.px) {
        for c in 0..3 {
            xr += x[c] as f64 * r[c] as f64;
            xx += x[c] as f64 * x[c] as f64;
        }
    }
    (xx > 0.0).then_some(xr / xx)
}

/// Compare `image` with `reference` (same size, checked by the caller) over `classes`.
/// `fit` first scales the image by the least-squares fit.
pub fn compare(
    mut image: Image,
    reference: Image,
    classes: Classes,
    fit: bool,
    ppd: f32,
) -> Result<Pair, CompareError> {
    let (w, h) = (reference.width, reference.height);
    let mut scale = 1.0;
    if fit {
        scale = fit_scale(&image, &reference).ok_or_else(|| {
            CompareError::Usage("--fit-scale: the image is black everywhere, no scale fits".into())
        })?;
        for p in &mut image.px {
            *p = p.map(|v| (v as f64 * scale) as f32);
        }
    }
    let (il, rl) = (tonemap(&image.px), tonemap(&reference.px));
    let n = w * h;
    let mut maps = Maps {
        relmse: Vec::with_capacity(n),
        abs: Vec::with_capacity(n),
        sq: Vec::with_capacity(n),
        ldr_sq: Vec::with_capacity(n),
        ssim: ssim::ssim_map(&il, &rl, w, h),
        flip: flip::ldr(&rl, &il, w, h, ppd),
        hdr_flip: Vec::new(),
    };
    let (hdr_flip, exposures) = flip::hdr(&reference.px, &image.px, w, h, ppd);
    maps.hdr_flip = hdr_flip;
    for i in 0..n {
        let (x, r) = (image.px[i], reference.px[i]);
        let (mut rel, mut abs, mut sq, mut lsq) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        for c in 0..3 {
            let d = x[c] as f64 - r[c] as f64;
            rel += d * d / (r[c] as f64 * r[c] as f64 + RELMSE_EPS);
            abs += d.abs();
            sq += d * d;
            let dl = il[i][c] as f64 - rl[i][c] as f64;
            lsq += dl * dl;
        }
        maps.relmse.push((rel / 3.0) as f32);
        maps.abs.push((abs / 3.0) as f32);
        maps.sq.push((sq / 3.0) as f32);
        maps.ldr_sq.push((lsq / 3.0) as f32);
    }
    let metrics = classes
        .masks()
        .iter()
        .map(|&m| (m, mask_metrics(&maps, &classes, m, w, h)))
        .collect();
    Ok(Pair {
        width: w,
        height: h,
        image_ldr: il,
        reference_ldr: rl,
        image,
        reference,
        maps,
        classes,
        scale,
        exposures,
        metrics,
    })
}

/// Masked means of the maps (accumulated in f64; the per-pixel maps are f32 except SSIM).
fn mask_metrics(maps: &Maps, classes: &Classes, mask: Mask, w: usize, h: usize) -> MaskMetrics {
    let (mut k, mut ks) = (0usize, 0usize);
    let mut s = [0.0f64; 6];
    let mut s_ssim = 0.0f64;
    for i in 0..w * h {
        if !classes.contains(mask, i) {
            continue;
        }
        k += 1;
        let v = [
            maps.relmse[i],
            maps.abs[i],
            maps.sq[i],
            maps.ldr_sq[i],
            maps.flip[i],
            maps.hdr_flip[i],
        ];
        for (a, b) in s.iter_mut().zip(v) {
            *a += b as f64;
        }
        if ssim::inside(i, w, h) {
            ks += 1;
            s_ssim += maps.ssim[i];
        }
    }
    if k == 0 {
        return MaskMetrics::default();
    }
    let mean = |v: f64| Some(v / k as f64);
    let mse_ldr = s[3] / k as f64;
    MaskMetrics {
        pixels: k,
        fraction: k as f64 / (w * h) as f64,
        relmse: mean(s[0]),
        mae: mean(s[1]),
        rmse: Some((s[2] / k as f64).sqrt()),
        psnr: (mse_ldr > 0.0).then(|| 10.0 * (1.0 / mse_ldr).log10()),
        ssim: (ks > 0).then(|| s_ssim / ks as f64),
        flip: mean(s[4]),
        hdr_flip: mean(s[5]),
    }
}
