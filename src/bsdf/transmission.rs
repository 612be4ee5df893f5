//! Thin-surface GGX transmission: two parallel interfaces of zero thickness, so refraction
//! cancels and the lobe is the reflection lobe mirrored through the surface. With
//! `wi' = (wi.x, wi.y, -wi.z)` and `h_t = normalize(wo + wi')`, the Q kernel is
//! `D_t G_t (1 - (1-c)^5) / (4 cos_o cos_i)`, c = |wo.h_t|, with D_t and G_t of width alpha_t.
//! The transmitted f is `t (1 - F0) Q`, i.e. `t (1 - F)` (spec Decision: (1 - F), not F).

use super::specular;
use glam::{Vec2, Vec3};

/// Mirror a direction through the surface plane (z -> -z).
#[inline]
pub fn mirror(w: Vec3) -> Vec3 {
    Vec3::new(w.x, w.y, -w.z)
}

/// The half vector of the mirrored pair (wo, wi') and its D_t, which Q and the density share
/// (for wi.z < 0).
#[inline]
pub fn half(alpha_t: f32, wo: Vec3, wi: Vec3) -> Option<specular::Half> {
    specular::half(alpha_t, wo, mirror(wi))
}

/// Q for wo.z > 0, wi.z < 0 at the mirrored pair's half vector `hf` ([`half`]).
#[inline]
pub fn kernel_at(alpha_t: f32, wo: Vec3, wi: Vec3, hf: &specular::Half) -> f32 {
    // S1 of the mirrored pair is exactly D_t G_t (1 - (1-c)^5) / (4 cos_o cos_i).
    specular::kernels_at(alpha_t, wo, mirror(wi), hf).0
}

/// Transmitted direction: a GGX reflection of width alpha_t, mirrored below the surface.
#[inline]
pub fn sample(alpha_t: f32, wo: Vec3, u: Vec2) -> Option<Vec3> {
    specular::sample(alpha_t, wo, u).map(mirror)
}

/// Density per unit solid angle of [`sample`] at the mirrored pair's half vector `hf`.
#[inline]
pub fn pdf_at(alpha_t: f32, wo: Vec3, hf: &specular::Half) -> f32 {
    specular::pdf_at(alpha_t, wo, hf)
}
