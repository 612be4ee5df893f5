//! ꟻLIP, NVIDIA's perceptual difference metric (Andersson et al., HPG 2020; HDR-ꟻLIP,
//! Eurographics 2021), written for this project from the papers and checked against PyPI
//! `flip-evaluator` (tests/metrics_reference.rs).
//!
//! - [`ldr`]: LDR-ꟻLIP of two sRGB-encoded images in [0, 1] (our tonemapped pair), in floating
//!   point. (The `nv-flip` crate takes 8-bit images only, so it cannot score unquantised
//!   values or the exposures of the HDR sweep; it is not used.)
//! - [`hdr`]: HDR-ꟻLIP of two linear HDR images: the reference fixes an exposure range, each
//!   exposure is tonemapped with ACES (Narkowicz's fit, as the reference implementation) and
//!   clamped, and the error map is the per-pixel maximum of the LDR-ꟻLIP maps over the
//!   exposures.
//!
//! Depends only on `math` (the sRGB transfer function); knows nothing of files.

mod color;
mod ldr;

use crate::math::color::srgb_to_linear;
use color::{Rgb, luminance};
pub use ldr::ldr_flip_linear;

/// Pixels per degree of the reference's default viewing condition: a 0.7 m wide 3840-pixel
/// monitor seen from 0.7 m (67.0206..., which `flip-evaluator` uses by default).
pub const PPD: f32 = pixels_per_degree(0.7, 3840.0, 0.7);

/// Pixels per degree of visual angle for a monitor `monitor_width` metres wide with
/// `resolution_x` pixels, seen from `distance` metres.
pub const fn pixels_per_degree(distance: f32, resolution_x: f32, monitor_width: f32) -> f32 {
    distance * (resolution_x / monitor_width) * (3.14159265358979f32 / 180.0)
}

/// LDR-ꟻLIP error map of `test` against `reference`, both sRGB-encoded in [0, 1] (values
/// outside are clamped after decoding), row-major `w` x `h`.
pub fn ldr(reference: &[Rgb], test: &[Rgb], w: usize, h: usize, ppd: f32) -> Vec<f32> {
    let decode = |img: &[Rgb]| -> Vec<Rgb> { img.iter().map(|c| c.map(srgb_to_linear)).collect() };
    ldr_flip_linear(&decode(reference), &decode(test), w, h, ppd)
}

/// The exposures an HDR-ꟻLIP evaluation swept (stops, log2 of the scale).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Exposures {
    pub start: f32,
    pub stop: f32,
    pub count: usize,
}

/// ACES filmic curve (Narkowicz's fit with the 0.6 pre-exposure folded in): the coefficients
/// of `(a x^2 + b x + c) / (d x^2 + e x + f)`.
const ACES: [f32; 6] = [
    0.6 * 0.6 * 2.51,
    0.6 * 0.03,
    0.0,
    0.6 * 0.6 * 2.43,
    0.6 * 0.59,
    0.14,
];

fn aces(x: f32) -> f32 {
    let t = ACES;
    ((x * x) * t[0] + x * t[1] + t[2]) / (x * x * t[3] + x * t[4] + t[5])
}

/// The exposure range HDR-ꟻLIP takes from the reference: from the exposure that maps the
/// largest luminance to the point where ACES reaches 0.85 to the one that maps the median
/// there; at least two exposures, about one per stop. Where the median luminance is 0 (more
/// than half the pixels black, where the reference implementation's range is infinite) the
/// median of the non-black pixels is used; an all-black reference is evaluated at exposure 0
/// alone.
pub fn exposures(reference: &[Rgb]) -> Exposures {
    let t = 0.85f32;
    let (a, b, c) = (
        ACES[0] - t * ACES[3],
        ACES[1] - t * ACES[4],
        ACES[2] - t * ACES[5],
    );
    // The larger root of a x^2 + b x + c = 0.
    let x_max = if a == 0.0 {
        -c / b
    } else {
        let d1 = -0.5 * (b / a);
        let d2 = ((d1 * d1) - (c / a)).sqrt();
        d1 + d2
    };
    let mut lum: Vec<f32> = reference.iter().map(|&p| luminance(p)).collect();
    let y_max = lum.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    if lum.is_empty() || y_max <= 0.0 {
        return Exposures {
            start: 0.0,
            stop: 0.0,
            count: 1,
        };
    }
    let mid = lum.len() / 2;
    let mut y_median = *lum.select_nth_unstable_by(mid, f32::total_cmp).1;
    if y_median <= 0.0 {
        let mut positive: Vec<f32> = lum.into_iter().filter(|&y| y > 0.0).collect();
        let m = positive.len() / 2;
        y_median = *positive.select_nth_unstable_by(m, f32::total_cmp).1;
    }
    let start = (x_max / y_max).log2();
    let stop = (x_max / y_median).log2();
    let count = 2.0f32.max((stop - start).ceil()) as usize;
    Exposures { start, stop, count }
}

/// HDR-ꟻLIP error map of `test` against `reference`, both linear HDR RGB, and the exposures
/// it swept.
pub fn hdr(reference: &[Rgb], test: &[Rgb], w: usize, h: usize, ppd: f32) -> (Vec<f32>, Exposures) {
    let e = exposures(reference);
    let mut map = vec![0.0f32; w * h];
    let step = if e.count > 1 {
        (e.stop - e.start) / (e.count - 1) as f32
    } else {
        0.0
    };
    for i in 0..e.count {
        let m = 2.0f32.powf(e.start + i as f32 * step);
        let tonemap = |img: &[Rgb]| -> Vec<Rgb> {
            img.iter()
                .map(|p| p.map(|v| aces(v * m).clamp(0.0, 1.0)))
                .collect()
        };
        let err = ldr_flip_linear(&tonemap(reference), &tonemap(test), w, h, ppd);
        for (d, s) in map.iter_mut().zip(err) {
            if s > *d {
                *d = s;
            }
        }
    }
    (map, e)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_viewing_condition() {
        assert!((PPD - 67.0206).abs() < 1e-3, "{PPD}");
    }

    #[test]
    fn identical_images_have_no_error() {
        let img: Vec<Rgb> = (0..64 * 48)
            .map(|i| [(i % 64) as f32 / 64.0, (i / 64) as f32 / 48.0, 0.3])
            .collect();
        assert!(ldr(&img, &img, 64, 48, PPD).iter().all(|&e| e == 0.0));
        let (m, e) = hdr(&img, &img, 64, 48, PPD);
        assert!(m.iter().all(|&v| v == 0.0));
        assert!(e.count >= 2 && e.start < e.stop);
    }

    #[test]
    fn black_against_white_is_large() {
        let (b, wh) = (vec![[0.0f32; 3]; 32 * 32], vec![[1.0f32; 3]; 32 * 32]);
        let m = ldr(&b, &wh, 32, 32, PPD);
        let mean = m.iter().sum::<f32>() / m.len() as f32;
        assert!(mean > 0.9 && mean <= 1.0, "{mean}");
    }

    #[test]
    fn mostly_black_reference_has_a_finite_range() {
        let mut img = vec![[0.0f32; 3]; 100];
        img[3] = [2.0, 2.0, 2.0];
        img[7] = [0.5, 0.5, 0.5];
        let e = exposures(&img);
        assert!(
            e.start.is_finite() && e.stop.is_finite() && e.count >= 2,
            "{e:?}"
        );
        assert_eq!(exposures(&vec![[0.0; 3]; 10]).count, 1);
    }
}
