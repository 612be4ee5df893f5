//! Schlick's Fresnel approximation, and its split into a part linear in F0 and a part
//! independent of it (which is what the S1/S2/Q buffers store).

use glam::Vec3;

/// Normal-incidence reflectance of a dielectric interface: `((eta - 1)/(eta + 1))^2`.
#[inline]
pub fn f0_from_ior(ior: f32) -> f32 {
    let r = (ior - 1.0) / (ior + 1.0);
    r * r
}

/// Schlick's weight `(1 - c)^5`, with c clamped to \[0,1\].
#[inline]
pub fn schlick_weight(cos: f32) -> f32 {
    let m = (1.0 - cos.clamp(0.0, 1.0)).clamp(0.0, 1.0);
    let m2 = m * m;
    m2 * m2 * m
}

/// Schlick's Fresnel `F(c) = F0 + (1 - F0)(1 - c)^5 = F0 (1 - w) + w`, per channel.
#[inline]
pub fn schlick(f0: Vec3, cos: f32) -> Vec3 {
    let w = schlick_weight(cos);
    f0 * (1.0 - w) + Vec3::splat(w)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_values() {
        assert!((f0_from_ior(1.5) - 0.04).abs() < 1e-6);
        assert_eq!(schlick(Vec3::splat(0.04), 1.0), Vec3::splat(0.04));
        assert_eq!(schlick(Vec3::splat(0.04), 0.0), Vec3::ONE);
    }
}
