//! The Lambertian lobe: kernel 1/pi on the viewer's hemisphere, cosine-weighted sampling.

use crate::math::warp::{cosine_hemisphere_pdf, square_to_cosine_hemisphere};
use glam::{Vec2, Vec3};
use std::f32::consts::FRAC_1_PI;

/// Diffuse kernel (f_d without the albedo): 1/pi for wi.z > 0, else 0.
#[inline]
pub fn kernel(wi: Vec3) -> f32 {
    if wi.z > 0.0 { FRAC_1_PI } else { 0.0 }
}

/// Cosine-weighted direction on the viewer's hemisphere; density [`pdf`].
#[inline]
pub fn sample(u: Vec2) -> Vec3 {
    square_to_cosine_hemisphere(u)
}

/// Density per unit solid angle of [`sample`]: `wi.z / pi` above the horizon.
#[inline]
pub fn pdf(wi: Vec3) -> f32 {
    cosine_hemisphere_pdf(wi)
}
