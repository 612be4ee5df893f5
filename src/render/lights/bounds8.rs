//! The bounds of up to eight clusters side by side (structure of arrays, one lane per
//! cluster) and their eight importances in one SIMD pass ([`Bounds8::importance`]): a node's
//! (up to four) children in lanes 0..4 and, in lanes 4..8, the children of one of them, so
//! that the walk learns two levels' probabilities from one pass (see `tree/`).
//!
//! The lanes are [`F32x8`] (one AVX register where the CPU has AVX2, eight-element arrays
//! elsewhere). Every lane makes the floating-point operations of [`NodeBounds::importance`]
//! in the same order (IEEE add, multiply, divide and square root; maxima written as
//! `a > b ? a : b`, which is what `f32::max` gives for the values that occur), so a lane's
//! importance is the scalar function's to the last bit, on every instruction set. A test
//! holds it to that.
//!
//! Unused lanes have `phi = 0` and a zero radius at the origin: importance zero.

use super::LightCtx;
use super::bounds::NodeBounds;
use crate::math::simd::F32x8;

/// Eight clusters' bounds, lane k = cluster k.
#[derive(Clone, Copy, Debug, Default)]
#[repr(C, align(32))]
pub struct Bounds8 {
    cx: [f32; 8],
    cy: [f32; 8],
    cz: [f32; 8],
    radius2: [f32; 8],
    ax: [f32; 8],
    ay: [f32; 8],
    az: [f32; 8],
    cos_o: [f32; 8],
    sin_o: [f32; 8],
    cos_e: [f32; 8],
    phi: [f32; 8],
    /// 1 where the cluster emits on both sides, 0 otherwise.
    two_sided: [f32; 8],
}

/// cos(max(0, a - b)) from cosines and sines (see `bounds::cos_sub_clamped`).
#[inline(always)]
fn cos_sub_clamped<S: F32x8>(cos_a: S, sin_a: S, cos_b: S, sin_b: S) -> S {
    S::select(
        cos_a.ge(cos_b),
        S::splat(1.0),
        cos_a.mul(cos_b).add(sin_a.mul(sin_b)),
    )
}

/// sin(max(0, a - b)).
#[inline(always)]
fn sin_sub_clamped<S: F32x8>(cos_a: S, sin_a: S, cos_b: S, sin_b: S) -> S {
    S::select(
        cos_a.ge(cos_b),
        S::splat(0.0),
        sin_a.mul(cos_b).sub(cos_a.mul(sin_b)),
    )
}

#[inline(always)]
fn sin_from_cos<S: F32x8>(c: S) -> S {
    S::splat(1.0).sub(c.mul(c)).max(S::splat(0.0)).sqrt()
}

impl Bounds8 {
    /// Clusters `groups[g]` (at most four each) in lanes `4 g..`, the rest empty.
    pub fn new(groups: [&[NodeBounds]; 2]) -> Self {
        let mut b = Bounds8::default();
        for (g, group) in groups.iter().enumerate() {
            assert!(group.len() <= 4, "at most four clusters per group");
            for (k, n) in group.iter().enumerate() {
                let l = 4 * g + k;
                b.cx[l] = n.center.x;
                b.cy[l] = n.center.y;
                b.cz[l] = n.center.z;
                b.radius2[l] = n.radius2;
                b.ax[l] = n.axis.x;
                b.ay[l] = n.axis.y;
                b.az[l] = n.axis.z;
                b.cos_o[l] = n.cos_o;
                b.sin_o[l] = n.sin_o;
                b.cos_e[l] = n.cos_e;
                b.phi[l] = n.phi;
                b.two_sided[l] = if n.two_sided { 1.0 } else { 0.0 };
            }
        }
        b
    }

    /// Lanes 4..8 from `other`'s lanes 0..4.
    pub fn set_upper(&mut self, other: &Bounds8) {
        for (dst, src) in [
            (&mut self.cx, &other.cx),
            (&mut self.cy, &other.cy),
            (&mut self.cz, &other.cz),
            (&mut self.radius2, &other.radius2),
            (&mut self.ax, &other.ax),
            (&mut self.ay, &other.ay),
            (&mut self.az, &other.az),
            (&mut self.cos_o, &other.cos_o),
            (&mut self.sin_o, &other.sin_o),
            (&mut self.cos_e, &other.cos_e),
            (&mut self.phi, &other.phi),
            (&mut self.two_sided, &other.two_sided),
        ] {
            dst[4..].copy_from_slice(&src[..4]);
        }
    }

    /// The eight clusters' importances at the receiving point: lane k is
    /// `NodeBounds::importance` of cluster k, bit for bit (0 in unused lanes).
    #[inline(always)]
    pub fn importance<S: F32x8>(&self, ctx: &LightCtx) -> [f32; 8] {
        let (zero, one) = (S::splat(0.0), S::splat(1.0));
        let dx = S::load(&self.cx).sub(S::splat(ctx.p.x));
        let dy = S::load(&self.cy).sub(S::splat(ctx.p.y));
        let dz = S::load(&self.cz).sub(S::splat(ctx.p.z));
        let dist2 = dx.mul(dx).add(dy.mul(dy)).add(dz.mul(dz));
        let radius2 = S::load(&self.radius2);
        // Directions from the point into the bounding sphere lie within theta_b of `wi`.
        let outside = dist2.gt(radius2);
        let sin2 = radius2.div(dist2);
        let cos_b = S::select(outside, one.sub(sin2).sqrt(), S::splat(-1.0));
        let sin_b = S::select(outside, sin2.sqrt(), zero);
        let dist = dist2.sqrt();
        let away = dist2.gt(zero);
        let (nx, ny, nz) = (S::splat(ctx.n.x), S::splat(ctx.n.y), S::splat(ctx.n.z));
        let wx = S::select(away, dx.div(dist), nx);
        let wy = S::select(away, dy.div(dist), ny);
        let wz = S::select(away, dz.div(dist), nz);
        // Receiver: the smallest angle any of those directions has to the normal.
        let mut cos_i = nx.mul(wx).add(ny.mul(wy)).add(nz.mul(wz));
        if ctx.transmits {
            cos_i = cos_i.abs();
        }
        let cos_ip = cos_sub_clamped(cos_i, sin_from_cos(cos_i), cos_b, sin_b);
        // Emitter: the smallest angle between an emitting normal and the point. (The
        // negation as a product with -1: exact, and it flips the sign of a zero as `-` does.)
        let (ax, ay, az) = (S::load(&self.ax), S::load(&self.ay), S::load(&self.az));
        let cos_w = ax
            .mul(wx)
            .add(ay.mul(wy))
            .add(az.mul(wz))
            .mul(S::splat(-1.0));
        let cos_w = S::select(S::load(&self.two_sided).gt(zero), cos_w.abs(), cos_w);
        let sin_w = sin_from_cos(cos_w);
        let (cos_o, sin_o) = (S::load(&self.cos_o), S::load(&self.sin_o));
        let cos_x = cos_sub_clamped(cos_w, sin_w, cos_o, sin_o);
        let sin_x = sin_sub_clamped(cos_w, sin_w, cos_o, sin_o);
        let cos_p = cos_sub_clamped(cos_x, sin_x, cos_b, sin_b);
        let lit = S::and(cos_ip.gt(zero), cos_p.gt(S::load(&self.cos_e)));
        // Inside the sphere the distance is clamped to half the radius (and away from zero).
        let d2 = dist2.max(S::splat(0.25).mul(radius2)).max(S::splat(1e-20));
        let imp = S::load(&self.phi).mul(cos_p).mul(cos_ip).div(d2);
        let finite = imp.abs().lt(S::splat(f32::INFINITY));
        let imp = S::select(finite, imp.max(zero), S::splat(f32::MAX));
        S::select(lit, imp, zero).to_array()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::sampler::Sampler;
    use crate::math::simd::{Isa, Portable};
    use crate::render::lights::bounds::LightBounds;
    use glam::Vec3;
    use std::f32::consts::PI;

    /// Random clusters and receivers from the project's independent sampler.
    struct Rng(Sampler);
    impl Rng {
        fn f(&mut self) -> f32 {
            self.0.next_1d()
        }
        fn v(&mut self, s: f32) -> Vec3 {
            Vec3::new(self.f() - 0.5, self.f() - 0.5, self.f() - 0.5) * s
        }
        fn dir(&mut self) -> Vec3 {
            self.v(2.0).try_normalize().unwrap_or(Vec3::Z)
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn importance_avx2(b: &Bounds8, ctx: &LightCtx) -> [f32; 8] {
        b.importance::<crate::math::simd::Avx2>(ctx)
    }

    #[test]
    fn lanes_equal_the_scalar_importance_bit_for_bit() {
        let avx2 = Isa::detect() == Isa::Avx2;
        if !avx2 {
            eprintln!("no AVX2 on this CPU: only the portable lanes are checked");
        }
        let mut r = Rng(Sampler::new(7, 0, 0));
        let mut lit = 0;
        for case in 0..20_000 {
            let n = [1 + case % 4, (case / 4) % 5];
            let mut cluster = || {
                let lo = r.v(4.0);
                // Points, flat boxes and boxes; narrow and wide cones, one or two sides.
                let hi = lo
                    + match case % 3 {
                        0 => Vec3::ZERO,
                        1 => r.v(1.0).abs() * Vec3::new(1.0, 0.0, 1.0),
                        _ => r.v(2.0).abs(),
                    };
                LightBounds {
                    lo,
                    hi,
                    axis: r.dir(),
                    theta_o: if r.f() < 0.5 { 0.0 } else { r.f() * PI },
                    theta_e: if r.f() < 0.5 {
                        0.5 * PI
                    } else {
                        r.f() * 0.5 * PI
                    },
                    phi: 0.1 + 10.0 * r.f(),
                    two_sided: r.f() < 0.3,
                }
                .compact()
            };
            let groups: [Vec<NodeBounds>; 2] = n.map(|n| (0..n).map(|_| cluster()).collect());
            let b8 = Bounds8::new([&groups[0], &groups[1]]);
            let ctx = LightCtx {
                // Now and then exactly at a cluster's centre.
                p: if case % 97 == 0 {
                    groups[0][0].center
                } else {
                    r.v(5.0)
                },
                n: r.dir(),
                transmits: r.f() < 0.3,
            };
            let imp = b8.importance::<Portable>(&ctx);
            #[cfg(target_arch = "x86_64")]
            if avx2 {
                // SAFETY: AVX2 and FMA were detected.
                let wide = unsafe { importance_avx2(&b8, &ctx) };
                assert_eq!(wide.map(f32::to_bits), imp.map(f32::to_bits), "case {case}");
            }
            for l in 0..8 {
                let want = groups[l / 4].get(l % 4).map_or(0.0, |b| b.importance(&ctx));
                // (A zero may differ in sign: `f32::max(-0.0, 0.0)` may give either.)
                assert!(
                    imp[l].to_bits() == want.to_bits() || (imp[l] == 0.0 && want == 0.0),
                    "case {case} lane {l}: {} vs {want}",
                    imp[l]
                );
                lit += (want > 0.0) as usize;
            }
        }
        assert!(lit > 15_000, "too few lit cases ({lit}) to mean much");
    }
}
