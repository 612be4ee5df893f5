//! The lobe weights of `f = (1 - t)(1 - m) a f_d + k_s f_s + t f_t`, kept in this one place
//! (spec: an energy-conserving variant, e.g. diffuse scaled by 1 - F, changes only this file),
//! and the lobe-selection probabilities derived from them.

use super::fresnel::{f0_from_ior, schlick};
use super::kernels::Kernels;
use super::params::BsdfParams;
use crate::math::{lerp, luminance};
use glam::Vec3;

/// Lower bound of the Fresnel factor used in the selection estimates, so that a lobe with a
/// nonzero weight never gets probability zero (F(cos_o) is 0 at normal incidence for eta = 1,
/// 1 - F(cos_o) underflows at the horizon).
pub(super) const MIN_FRESNEL_ESTIMATE: f32 = 0.01;

/// The factors that multiply the kernels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LobeWeights {
    /// `(1 - t)(1 - m) a`, multiplies the diffuse kernel.
    pub diffuse: Vec3,
    /// Effective specular weight `lerp(k_s, 1, m)`, multiplies `F0 S1 + S2`.
    pub specular: f32,
    /// t, multiplies `(1 - F0) Q`.
    pub transmission: f32,
    /// `F0 = lerp(F0_eta, a, m)` per channel.
    pub f0: Vec3,
}

/// Lobe weights of a parameter set (the only place they are defined).
pub fn lobe_weights(p: &BsdfParams) -> LobeWeights {
    let (t, m) = (p.transparency, p.metallic);
    LobeWeights {
        diffuse: (1.0 - t) * (1.0 - m) * p.albedo,
        specular: lerp(p.specular, 1.0, m),
        transmission: t,
        f0: Vec3::splat(f0_from_ior(p.ior)).lerp(p.albedo, m),
    }
}

impl LobeWeights {
    /// `f` (or `f cos / pdf`) from kernels (or kernel weights): the sum of [`Self::split`].
    #[inline]
    pub fn combine(&self, k: &Kernels) -> Vec3 {
        let [d, s, t] = self.split(
            Vec3::splat(k.diffuse),
            Vec3::splat(k.s1),
            Vec3::splat(k.s2),
            Vec3::splat(k.q),
        );
        d + s + t
    }

    /// The three lobe terms `[(1-t)(1-m) a e, k_s (F0 s1 + s2), t (1 - F0) q]` for kernels
    /// (or their integrals, the buffers E, S1, S2, Q) given per colour channel: the diffuse,
    /// specular and transmitted layers of an image.
    #[inline]
    pub fn split(&self, e: Vec3, s1: Vec3, s2: Vec3, q: Vec3) -> [Vec3; 3] {
        [
            self.diffuse * e,
            self.specular * (self.f0 * s1 + s2),
            self.transmission * (Vec3::ONE - self.f0) * q,
        ]
    }
}

/// Selection probabilities of the three lobes (they sum to 1).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LobeProbabilities {
    pub diffuse: f32,
    pub specular: f32,
    pub transmission: f32,
}

impl LobeProbabilities {
    /// Probabilities proportional to the luminance of each lobe's weight at `cos_o`:
    /// `(1-t)(1-m) a`, `k_s F(cos_o)` and `t (1 - F(cos_o))`, then mixed with a uniform choice
    /// so that each eligible lobe (diffuse and specular always, transmission where t > 0) has
    /// at least `floor`: `p = floor + (1 - n floor) p_estimate`, floor clamped to [0, 1/n].
    /// If every estimate is zero the eligible lobes are chosen uniformly.
    ///
    /// A lone diffuse lobe (no specular or transmission weight, a floor of +0, a positive
    /// finite diffuse estimate) gets (1, 0, 0) whatever `cos_o`, without the Fresnel estimate:
    /// the same bits as the general rule (`est_d / est_d` = 1, then `+0 + 1 * (±0 / est_d)` =
    /// +0; a floor of -0 would keep a -0, hence its bits; test
    /// `lone_diffuse_shortcut_is_the_general_rule`). The Cornell box's materials are all such.
    #[inline]
    pub fn new(w: &LobeWeights, cos_o: f32, floor: f32) -> Self {
        let est_d = luminance(w.diffuse).max(0.0);
        if w.specular == 0.0
            && w.transmission == 0.0
            && floor.to_bits() == 0
            && est_d > 0.0
            && est_d.is_finite()
        {
            return LobeProbabilities {
                diffuse: 1.0,
                specular: 0.0,
                transmission: 0.0,
            };
        }
        Self::general(w, cos_o, floor, est_d)
    }

    /// The rule of [`LobeProbabilities::new`], `est_d` = the diffuse estimate.
    #[inline]
    fn general(w: &LobeWeights, cos_o: f32, floor: f32, est_d: f32) -> Self {
        let fresnel = luminance(schlick(w.f0, cos_o.clamp(0.0, 1.0)));
        let est_s = w.specular * fresnel.max(MIN_FRESNEL_ESTIMATE);
        let est_t = w.transmission * (1.0 - fresnel).max(MIN_FRESNEL_ESTIMATE);
        let has_t = w.transmission > 0.0;
        let n = if has_t { 3.0 } else { 2.0 };
        let floor = if floor.is_finite() {
            floor.clamp(0.0, 1.0 / n)
        } else {
            0.0
        };

        let sum = est_d + est_s + est_t;
        let (d, s, t) = if sum > 0.0 {
            (est_d / sum, est_s / sum, est_t / sum)
        } else {
            (1.0 / n, 1.0 / n, if has_t { 1.0 / n } else { 0.0 })
        };
        let scale = 1.0 - n * floor;
        LobeProbabilities {
            diffuse: floor + scale * d,
            specular: floor + scale * s,
            transmission: if has_t { floor + scale * t } else { 0.0 },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The shortcut of `new` gives the general rule's bits, on and around its conditions.
    #[test]
    fn lone_diffuse_shortcut_is_the_general_rule() {
        let mut rng = crate::math::sampler::Sampler::new(0x2545_f491, 0, 0);
        let mut next = || rng.next_1d();
        let specials = [
            0.0,
            -0.0,
            1e-38,
            1e-45,
            0.5,
            1.0,
            3e38,
            f32::INFINITY,
            f32::NAN,
        ];
        let bits =
            |p: LobeProbabilities| [p.diffuse, p.specular, p.transmission].map(|x| x.to_bits());
        let mut shortcuts = 0;
        for i in 0..20_000 {
            let pick = |r: f32| specials[(r * specials.len() as f32) as usize % specials.len()];
            let (a, b, c) = (next(), next(), next());
            let diffuse = if i % 3 == 0 {
                Vec3::new(pick(a), pick(b), pick(c))
            } else {
                Vec3::new(a, b, c)
            };
            let zero_or = |r: f32, x: f32| {
                if r < 0.6 {
                    if r < 0.3 { 0.0 } else { -0.0 }
                } else {
                    x
                }
            };
            let w = LobeWeights {
                diffuse,
                specular: zero_or(next(), next()),
                transmission: zero_or(next(), next()),
                f0: Vec3::new(next(), next(), next()),
            };
            let cos_o = if i % 7 == 0 {
                pick(next())
            } else {
                next() * 1.2 - 0.1
            };
            let floor = zero_or(next(), next() * 0.5);
            let est_d = luminance(w.diffuse).max(0.0);
            let fast = LobeProbabilities::new(&w, cos_o, floor);
            let slow = LobeProbabilities::general(&w, cos_o, floor, est_d);
            assert_eq!(bits(fast), bits(slow), "{w:?} cos_o {cos_o} floor {floor}");
            let lone = w.specular == 0.0 && w.transmission == 0.0 && floor.to_bits() == 0;
            if lone && est_d > 0.0 && est_d.is_finite() {
                shortcuts += 1;
            }
        }
        assert!(shortcuts > 1000, "the shortcut was taken {shortcuts} times");
    }
}
