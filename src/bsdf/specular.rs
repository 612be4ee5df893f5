//! The GGX specular reflection lobe, split by Schlick's linearity in F0 into the S1 and S2
//! kernels: `f_s = k_s (F0 S1 + S2)` with
//! `S1 = D G (1 - (1-c)^5) / (4 cos_o cos_i)`, `S2 = D G (1-c)^5 / (4 cos_o cos_i)`,
//! c = |wo.h_r|, G = Smith-Schlick. Sampled by visible normals (exact Smith density).

use super::fresnel::schlick_weight;
use super::ggx;
use glam::{Vec2, Vec3};

/// Half vector of a reflection pair, None when degenerate.
#[inline]
pub fn half_vector(wo: Vec3, wi: Vec3) -> Option<Vec3> {
    let h = wo + wi;
    let len2 = h.length_squared();
    if len2 > 1e-20 {
        Some(h / len2.sqrt())
    } else {
        None
    }
}

/// (S1, S2) for wo.z > 0, wi.z > 0 (zero otherwise).
#[inline]
pub fn kernels(alpha: f32, wo: Vec3, wi: Vec3) -> (f32, f32) {
    if !(wo.z > 0.0) || !(wi.z > 0.0) {
        return (0.0, 0.0);
    }
    let Some(h) = half_vector(wo, wi) else {
        return (0.0, 0.0);
    };
    // D G / (4 cos_o cos_i) with each G1/cos formed without dividing by a small cosine.
    let dg = ggx::d(alpha, h)
        / (4.0 * ggx::schlick_denominator(alpha, wo.z) * ggx::schlick_denominator(alpha, wi.z));
    let w = schlick_weight(wo.dot(h).abs());
    (dg * (1.0 - w), dg * w)
}

/// Reflected direction from a visible normal; None when it falls below the horizon (that
/// probability mass is lost, so this lobe's density integrates to less than 1).
#[inline]
pub fn sample(alpha: f32, wo: Vec3, u: Vec2) -> Option<Vec3> {
    let h = ggx::sample_vndf(alpha, wo, u);
    let wi = ggx::reflect(wo, h);
    if wi.z > 0.0 { Some(wi) } else { None }
}

/// Density per unit solid angle of [`sample`].
#[inline]
pub fn pdf(alpha: f32, wo: Vec3, wi: Vec3) -> f32 {
    if !(wo.z > 0.0) || !(wi.z > 0.0) {
        return 0.0;
    }
    match half_vector(wo, wi) {
        Some(h) => ggx::pdf_reflected(alpha, wo, h),
        None => 0.0,
    }
}
