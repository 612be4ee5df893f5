//! The evaluated ePBR parameters at one shading point, and the named conversions from them to
//! GGX widths. Nothing here knows about textures or scenes.

use glam::Vec3;

/// Below this GGX width the specular lobes are Dirac deltas (spec: "Smooth limit").
pub const SMOOTH_ALPHA: f32 = 1e-3;

/// Smallest GGX width of the thin-surface transmission lobe (spec: `max(1e-4, ...)`).
pub const MIN_ALPHA_T: f32 = 1e-4;

/// Evaluated ePBR parameters at one shading point (after textures).
///
/// Build it with [`BsdfParams::new`], which clamps every value into its range and applies the
/// paper's rule t > 0 => m = 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BsdfParams {
    /// Base colour a, linear RGB in \[0,1\]^3.
    pub albedo: Vec3,
    /// Perceptual roughness r in \[0,1\].
    pub roughness: f32,
    /// Metallic m in \[0,1\] (0 whenever transparency > 0).
    pub metallic: f32,
    /// Transparency t in \[0,1\].
    pub transparency: f32,
    /// Index of refraction eta >= 1 (1.5 when not finite or below 1).
    pub ior: f32,
    /// Specular weight k_s in \[0,1\] (the effective weight is `lerp(k_s, 1, m)`).
    pub specular: f32,
}

impl BsdfParams {
    /// Clamp to the valid ranges and apply the rule t > 0 => m = 0.
    pub fn new(
        albedo: Vec3,
        roughness: f32,
        metallic: f32,
        transparency: f32,
        ior: f32,
        specular: f32,
    ) -> Self {
        let c = |x: f32| {
            if x.is_finite() {
                x.clamp(0.0, 1.0)
            } else {
                0.0
            }
        };
        let t = c(transparency);
        let m = if t > 0.0 { 0.0 } else { c(metallic) };
        BsdfParams {
            albedo: Vec3::new(c(albedo.x), c(albedo.y), c(albedo.z)),
            roughness: c(roughness),
            metallic: m,
            transparency: t,
            ior: if ior.is_finite() && ior >= 1.0 {
                ior
            } else {
                1.5
            },
            specular: c(specular),
        }
    }
}

/// GGX width from perceptual roughness: `alpha = r^2` (the paper's D is written with r^4).
#[inline]
pub fn roughness_to_alpha(roughness: f32) -> f32 {
    roughness * roughness
}

/// GGX width of the thin-surface transmission lobe (Burley 2015's thin scaling applied to
/// alpha): `alpha_t = max(1e-4, alpha (0.65 eta - 0.35))`.
#[inline]
pub fn alpha_t(alpha: f32, ior: f32) -> f32 {
    (alpha * (0.65 * ior - 0.35)).max(MIN_ALPHA_T)
}
