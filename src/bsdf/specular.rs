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

/// The half vector of a reflection pair and its GGX density: what the kernels and the
/// density at that pair share, computed once when both are wanted ([`super::Bsdf`]).
#[derive(Clone, Copy, Debug)]
pub struct Half {
    pub h: Vec3,
    /// `ggx::d(alpha, h)`.
    pub d: f32,
}

/// [`Half`] of (wo, wi) for the width alpha, None when degenerate.
#[inline]
pub fn half(alpha: f32, wo: Vec3, wi: Vec3) -> Option<Half> {
    half_vector(wo, wi).map(|h| Half {
        h,
        d: ggx::d(alpha, h),
    })
}

/// (S1, S2) for wo.z > 0, wi.z > 0 (zero otherwise).
#[inline]
pub fn kernels(alpha: f32, wo: Vec3, wi: Vec3) -> (f32, f32) {
    if !(wo.z > 0.0) || !(wi.z > 0.0) {
        return (0.0, 0.0);
    }
    match half(alpha, wo, wi) {
        Some(hf) => kernels_at(alpha, wo, wi, &hf),
        None => (0.0, 0.0),
    }
}

/// (S1, S2) for wo.z > 0, wi.z > 0 and their [`Half`].
#[inline]
pub fn kernels_at(alpha: f32, wo: Vec3, wi: Vec3, hf: &Half) -> (f32, f32) {
    // D G / (4 cos_o cos_i) with each G1/cos formed without dividing by a small cosine.
    let dg = hf.d
        / (4.0 * ggx::schlick_denominator(alpha, wo.z) * ggx::schlick_denominator(alpha, wi.z));
    let w = schlick_weight(wo.dot(hf.h).abs());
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
    match half(alpha, wo, wi) {
        Some(hf) => pdf_at(alpha, wo, &hf),
        None => 0.0,
    }
}

/// [`pdf`] for wo.z > 0, wi.z > 0 from their [`Half`].
#[inline]
pub fn pdf_at(alpha: f32, wo: Vec3, hf: &Half) -> f32 {
    ggx::pdf_reflected_with_d(alpha, wo, hf.h, hf.d)
}
