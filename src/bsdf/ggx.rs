//! The GGX (Trowbridge-Reitz) microfacet distribution as pure functions of a width `alpha`
//! and unit vectors in the local frame (n = +z): the NDF, both masking functions the model
//! needs, and visible-normal sampling with its density.
//!
//! Two masking functions on purpose: f uses Smith-Schlick (k = alpha/2) as the paper says,
//! while the sampling density uses the exact Smith G1 of GGX, because that is the density
//! Heitz's visible-normal sampler actually produces. sample and pdf here agree exactly.

use glam::{Vec2, Vec3};
use std::f32::consts::PI;

/// GGX normal distribution `D(h) = alpha^2 / (pi (h.z^2 (alpha^2 - 1) + 1)^2)` for a unit h,
/// zero for h.z <= 0.
#[inline]
pub fn d(alpha: f32, h: Vec3) -> f32 {
    if !(h.z > 0.0) {
        return 0.0;
    }
    let a2 = alpha * alpha;
    // h.z^2 (a2 - 1) + 1 rewritten as sin^2 + cos^2 a2: no cancellation for tiny alpha.
    let t = (h.x * h.x + h.y * h.y) + h.z * h.z * a2;
    a2 / (PI * t * t)
}

/// Smith-Schlick masking `G1 = |cos| / (|cos| (1 - k) + k)`, k = alpha/2 (used by f).
#[inline]
pub fn g1_smith_schlick(alpha: f32, cos: f32) -> f32 {
    let c = cos.abs();
    c / schlick_denominator(alpha, c)
}

/// `|cos| (1 - k) + k`, so that `G1 / |cos|` can be formed without dividing by a small cosine.
#[inline]
pub fn schlick_denominator(alpha: f32, cos: f32) -> f32 {
    let k = 0.5 * alpha;
    cos.abs() * (1.0 - k) + k
}

/// Exact Smith masking of GGX, `2 |z| / (|z| + sqrt(z^2 + alpha^2 (x^2 + y^2)))` for a unit w.
#[inline]
pub fn g1_smith_exact(alpha: f32, w: Vec3) -> f32 {
    let z = w.z.abs();
    let root = (z * z + alpha * alpha * (w.x * w.x + w.y * w.y)).sqrt();
    if !(root > 0.0) {
        0.0
    } else {
        2.0 * z / (z + root)
    }
}

/// Mirror `w` about the unit normal `h`: `2 (w.h) h - w`.
#[inline]
pub fn reflect(w: Vec3, h: Vec3) -> Vec3 {
    2.0 * w.dot(h) * h - w
}

/// Sample a visible normal for the view direction `wo` (wo.z > 0) from two uniform numbers
/// (Heitz 2018, "Sampling the GGX Distribution of Visible Normals", JCGT 7(4)).
/// The density is [`pdf_vndf`].
#[inline]
pub fn sample_vndf(alpha: f32, wo: Vec3, u: Vec2) -> Vec3 {
    // Stretch the view direction to the configuration of a hemisphere of unit roughness.
    let vh = Vec3::new(alpha * wo.x, alpha * wo.y, wo.z).normalize();
    let len2 = vh.x * vh.x + vh.y * vh.y;
    let t1 = if len2 > 0.0 {
        Vec3::new(-vh.y, vh.x, 0.0) / len2.sqrt()
    } else {
        Vec3::X
    };
    let t2 = vh.cross(t1);

    // Uniform point on the projected hemisphere: a disk whose lower half is squashed.
    let r = u.x.sqrt();
    let (sin_phi, cos_phi) = (2.0 * PI * u.y).sin_cos();
    let p1 = r * cos_phi;
    let s = 0.5 * (1.0 + vh.z);
    let p2 = (1.0 - s) * (1.0 - p1 * p1).max(0.0).sqrt() + s * r * sin_phi;
    let nh = p1 * t1 + p2 * t2 + (1.0 - p1 * p1 - p2 * p2).max(0.0).sqrt() * vh;

    // Unstretch back to the ellipsoid of width alpha.
    Vec3::new(alpha * nh.x, alpha * nh.y, nh.z.max(0.0)).normalize()
}

/// Density per unit solid angle of h under [`sample_vndf`]:
/// `G1_exact(wo) max(0, wo.h) D(h) / wo.z`, zero for wo.z <= 0.
#[inline]
pub fn pdf_vndf(alpha: f32, wo: Vec3, h: Vec3) -> f32 {
    pdf_vndf_with_d(alpha, wo, h, d(alpha, h))
}

/// [`pdf_vndf`] with `d_h = d(alpha, h)` already at hand.
#[inline]
pub fn pdf_vndf_with_d(alpha: f32, wo: Vec3, h: Vec3, d_h: f32) -> f32 {
    let cos_oh = wo.dot(h);
    if !(wo.z > 0.0) || !(cos_oh > 0.0) {
        return 0.0;
    }
    // G1_exact(wo) / wo.z written without dividing by a small cosine.
    let z = wo.z;
    let root = (z * z + alpha * alpha * (wo.x * wo.x + wo.y * wo.y)).sqrt();
    2.0 * cos_oh * d_h / (z + root)
}

/// Density per unit solid angle of `reflect(wo, h)` when h is drawn by [`sample_vndf`]:
/// `pdf_vndf(h) / (4 wo.h)` (the Jacobian of the reflection map). Zero for wo.h <= 0.
#[inline]
pub fn pdf_reflected(alpha: f32, wo: Vec3, h: Vec3) -> f32 {
    pdf_reflected_with_d(alpha, wo, h, d(alpha, h))
}

/// [`pdf_reflected`] with `d_h = d(alpha, h)` already at hand.
#[inline]
pub fn pdf_reflected_with_d(alpha: f32, wo: Vec3, h: Vec3, d_h: f32) -> f32 {
    let cos_oh = wo.dot(h);
    if !(cos_oh > 0.0) {
        return 0.0;
    }
    pdf_vndf_with_d(alpha, wo, h, d_h) / (4.0 * cos_oh)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ndf_peak_and_masking_limits() {
        let a = 0.3;
        assert!((d(a, Vec3::Z) - 1.0 / (PI * a * a)).abs() < 1e-3);
        assert!((g1_smith_exact(a, Vec3::Z) - 1.0).abs() < 1e-6);
        assert!((g1_smith_schlick(a, 1.0) - 1.0).abs() < 1e-6);
        assert_eq!(g1_smith_exact(a, Vec3::X), 0.0);
    }
}
