//! Automatic exposure for the exposed LDR image (`ldr.png`): clamping radiance at 1, as the
//! plain previews do, clips daylit rooms and leaves dim ones black, so the exposed image is
//! scaled first. The scale puts the 90th percentile of the luminance of the pixels that see
//! geometry at the display value 0.8 after sRGB encoding (the rule Hypersim's tonemapped
//! images follow, with sRGB instead of a 2.2 gamma), so about a tenth of those pixels is
//! brighter and may clip. The scale is stored in meta.json, so `ldr = sRGB(clamp(scale *
//! beauty))` can be inverted where it does not clip.

use crate::math::color::srgb_to_linear;
use crate::math::luminance;
use glam::Vec3;

/// Percentile of the luminance that is mapped to [`TARGET_DISPLAY`].
pub const PERCENTILE: f64 = 90.0;
/// Display value (sRGB-encoded, in [0, 1]) the percentile is mapped to.
pub const TARGET_DISPLAY: f32 = 0.8;

/// The exposure chosen for one image.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Exposure {
    /// Linear factor applied to the radiance before sRGB encoding and clamping.
    pub scale: f32,
    /// The luminance at the percentile (before scaling).
    pub luminance_at_percentile: f32,
    pub percentile: f64,
    pub target_display_value: f32,
}

/// Exposure of an image from its R, G, B planes; `mask[i]` says whether pixel i counts
/// (pixels that see geometry; all pixels when none does). A black image gets scale 1.
pub fn auto_exposure(r: &[f32], g: &[f32], b: &[f32], mask: &[bool]) -> Exposure {
    let any = mask.iter().any(|&m| m);
    let mut lum: Vec<f32> = (0..r.len())
        .filter(|&i| !any || mask[i])
        .map(|i| luminance(Vec3::new(r[i], g[i], b[i])))
        .filter(|v| v.is_finite())
        .collect();
    let p = if lum.is_empty() {
        0.0
    } else {
        let k = (((lum.len() - 1) as f64) * PERCENTILE / 100.0).round() as usize;
        *lum.select_nth_unstable_by(k, |a, b| a.total_cmp(b)).1
    };
    let scale = if p > 1e-12 {
        srgb_to_linear(TARGET_DISPLAY) / p
    } else {
        1.0
    };
    Exposure {
        scale,
        luminance_at_percentile: p,
        percentile: PERCENTILE,
        target_display_value: TARGET_DISPLAY,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::color::linear_to_srgb;

    #[test]
    fn percentile_maps_to_target() {
        // Luminances 1..=100 (grey pixels): the 90th percentile is 90 (rounded rank 89).
        let v: Vec<f32> = (1..=100).map(|i| i as f32).collect();
        let mask = vec![true; 100];
        let e = auto_exposure(&v, &v, &v, &mask);
        assert!((e.luminance_at_percentile - 90.0).abs() < 1e-4);
        assert!((linear_to_srgb(90.0 * e.scale) - TARGET_DISPLAY).abs() < 1e-5);
        // Masked-out pixels do not count.
        let mut m = vec![false; 100];
        m[..10].iter_mut().for_each(|x| *x = true);
        let e = auto_exposure(&v, &v, &v, &m);
        assert!((e.luminance_at_percentile - 9.0).abs() < 1e-4);
        // Black: scale 1.
        let z = vec![0.0; 4];
        assert_eq!(auto_exposure(&z, &z, &z, &[true; 4]).scale, 1.0);
    }
}
