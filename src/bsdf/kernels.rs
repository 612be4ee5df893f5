//! The lobe kernels: the parts of f that do not depend on albedo, metallic, k_s or t, so that
//! `f = combine(kernels)` and the intrinsic buffers E, S1, S2, Q are their integrals.

/// Lobe kernels at one pair of directions (cosine excluded), or, in a [`super::BsdfSample`],
/// kernel x |cos| / pdf at the sampled direction.
///
/// - `diffuse = 1/pi` for wi.z > 0;
/// - `s1 = D G (1 - (1-c)^5) / (4 cos_o cos_i)`, `s2 = D G (1-c)^5 / (4 cos_o cos_i)` for
///   reflection, c = |wo.h_r|;
/// - `q = D_t G_t (1 - (1-c)^5) / (4 cos_o cos_i)` for transmission (mirrored argument,
///   c = |wo.h_t|); zero when t = 0, since Q is defined only where T > 0.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Kernels {
    pub diffuse: f32,
    pub s1: f32,
    pub s2: f32,
    pub q: f32,
}

impl Kernels {
    /// Every kernel multiplied by `s`.
    #[inline]
    pub fn scaled(&self, s: f32) -> Kernels {
        Kernels {
            diffuse: self.diffuse * s,
            s1: self.s1 * s,
            s2: self.s2 * s,
            q: self.q * s,
        }
    }

    /// True when every kernel is finite.
    #[inline]
    pub fn is_finite(&self) -> bool {
        self.diffuse.is_finite() && self.s1.is_finite() && self.s2.is_finite() && self.q.is_finite()
    }
}
