//! The bounds of up to four sibling clusters side by side (structure of arrays, one lane per
//! sibling) and their four importances in one SIMD pass ([`Bounds4::importance`]).
//!
//! The lanes are glam's `Vec4` (SSE2 on x86-64, NEON or plain Rust elsewhere). Every lane
//! makes the floating-point operations of [`NodeBounds::importance`] in the same order (IEEE
//! add, multiply, divide and square root; maxima written as `a > b ? a : b`, which is what
//! `f32::max` gives for the values that occur), so a lane's importance is the scalar
//! function's to the last bit, on every instruction set. A test holds it to that.
//!
//! Unused lanes have `phi = 0` and a zero radius at the origin: importance zero.

use super::LightCtx;
use super::bounds::NodeBounds;
use glam::{BVec4A, Vec4};

/// Four clusters' bounds, lane k = cluster k.
#[derive(Clone, Copy, Debug)]
pub struct Bounds4 {
    cx: Vec4,
    cy: Vec4,
    cz: Vec4,
    radius2: Vec4,
    ax: Vec4,
    ay: Vec4,
    az: Vec4,
    cos_o: Vec4,
    sin_o: Vec4,
    cos_e: Vec4,
    phi: Vec4,
    /// 1 where the cluster emits on both sides, 0 otherwise.
    two_sided: Vec4,
}

/// `a > b ? a : b` per lane (`f32::max` for every value but NaN in `a`, where both give `b`).
#[inline(always)]
fn max(a: Vec4, b: Vec4) -> Vec4 {
    Vec4::select(a.cmpgt(b), a, b)
}

/// cos(max(0, a - b)) from cosines and sines (see `bounds::cos_sub_clamped`).
#[inline(always)]
fn cos_sub_clamped(cos_a: Vec4, sin_a: Vec4, cos_b: Vec4, sin_b: Vec4) -> Vec4 {
    Vec4::select(cos_a.cmpge(cos_b), Vec4::ONE, cos_a * cos_b + sin_a * sin_b)
}

/// sin(max(0, a - b)).
#[inline(always)]
fn sin_sub_clamped(cos_a: Vec4, sin_a: Vec4, cos_b: Vec4, sin_b: Vec4) -> Vec4 {
    Vec4::select(
        cos_a.cmpge(cos_b),
        Vec4::ZERO,
        sin_a * cos_b - cos_a * sin_b,
    )
}

#[inline(always)]
fn sin_from_cos(c: Vec4) -> Vec4 {
    max(Vec4::ONE - c * c, Vec4::ZERO).sqrt()
}

impl Bounds4 {
    /// Up to four clusters' bounds in lanes 0.. (the rest empty).
    pub fn new(b: &[NodeBounds]) -> Self {
        assert!(b.len() <= 4, "at most four clusters per node");
        let lane = |f: &dyn Fn(&NodeBounds) -> f32| {
            let mut a = [0.0f32; 4];
            for (k, n) in b.iter().enumerate() {
                a[k] = f(n);
            }
            Vec4::from_array(a)
        };
        Bounds4 {
            cx: lane(&|n| n.center.x),
            cy: lane(&|n| n.center.y),
            cz: lane(&|n| n.center.z),
            radius2: lane(&|n| n.radius2),
            ax: lane(&|n| n.axis.x),
            ay: lane(&|n| n.axis.y),
            az: lane(&|n| n.axis.z),
            cos_o: lane(&|n| n.cos_o),
            sin_o: lane(&|n| n.sin_o),
            cos_e: lane(&|n| n.cos_e),
            phi: lane(&|n| n.phi),
            two_sided: lane(&|n| if n.two_sided { 1.0 } else { 0.0 }),
        }
    }

    /// The four clusters' importances at the receiving point: lane k is
    /// `NodeBounds::importance` of cluster k, bit for bit (0 in unused lanes).
    #[inline(always)]
    pub fn importance(&self, ctx: &LightCtx) -> Vec4 {
        let dx = self.cx - Vec4::splat(ctx.p.x);
        let dy = self.cy - Vec4::splat(ctx.p.y);
        let dz = self.cz - Vec4::splat(ctx.p.z);
        let dist2 = dx * dx + dy * dy + dz * dz;
        // Directions from the point into the bounding sphere lie within theta_b of `wi`.
        let outside = dist2.cmpgt(self.radius2);
        let sin2 = self.radius2 / dist2;
        let cos_b = Vec4::select(outside, (Vec4::ONE - sin2).sqrt(), Vec4::NEG_ONE);
        let sin_b = Vec4::select(outside, sin2.sqrt(), Vec4::ZERO);
        let dist = dist2.sqrt();
        let away = dist2.cmpgt(Vec4::ZERO);
        let (nx, ny, nz) = (
            Vec4::splat(ctx.n.x),
            Vec4::splat(ctx.n.y),
            Vec4::splat(ctx.n.z),
        );
        let wx = Vec4::select(away, dx / dist, nx);
        let wy = Vec4::select(away, dy / dist, ny);
        let wz = Vec4::select(away, dz / dist, nz);
        // Receiver: the smallest angle any of those directions has to the normal.
        let mut cos_i = nx * wx + ny * wy + nz * wz;
        if ctx.transmits {
            cos_i = cos_i.abs();
        }
        let cos_ip = cos_sub_clamped(cos_i, sin_from_cos(cos_i), cos_b, sin_b);
        // Emitter: the smallest angle between an emitting normal and the point.
        let cos_w = -(self.ax * wx + self.ay * wy + self.az * wz);
        let cos_w = Vec4::select(self.two_sided.cmpgt(Vec4::ZERO), cos_w.abs(), cos_w);
        let sin_w = sin_from_cos(cos_w);
        let cos_x = cos_sub_clamped(cos_w, sin_w, self.cos_o, self.sin_o);
        let sin_x = sin_sub_clamped(cos_w, sin_w, self.cos_o, self.sin_o);
        let cos_p = cos_sub_clamped(cos_x, sin_x, cos_b, sin_b);
        let lit: BVec4A = cos_ip.cmpgt(Vec4::ZERO) & cos_p.cmpgt(self.cos_e);
        // Inside the sphere the distance is clamped to half the radius (and away from zero).
        let d2 = max(
            max(dist2, Vec4::splat(0.25) * self.radius2),
            Vec4::splat(1e-20),
        );
        let imp = self.phi * cos_p * cos_ip / d2;
        let imp = Vec4::select(imp.is_finite_mask(), max(imp, Vec4::ZERO), Vec4::MAX);
        Vec4::select(lit, imp, Vec4::ZERO)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::lights::bounds::LightBounds;
    use glam::Vec3;
    use std::f32::consts::PI;

    /// A small deterministic generator (no dependency for a test).
    struct Lcg(u64);
    impl Lcg {
        fn f(&mut self) -> f32 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 40) as f32 / (1u64 << 24) as f32
        }
        fn v(&mut self, s: f32) -> Vec3 {
            Vec3::new(self.f() - 0.5, self.f() - 0.5, self.f() - 0.5) * s
        }
        fn dir(&mut self) -> Vec3 {
            self.v(2.0).try_normalize().unwrap_or(Vec3::Z)
        }
    }

    #[test]
    fn lanes_equal_the_scalar_importance_bit_for_bit() {
        let mut r = Lcg(7);
        let mut lit = 0;
        for case in 0..20_000 {
            let n = 1 + case % 4;
            let nodes: Vec<NodeBounds> = (0..n)
                .map(|_| {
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
                })
                .collect();
            let b4 = Bounds4::new(&nodes);
            let ctx = LightCtx {
                // Now and then exactly at a cluster's centre.
                p: if case % 97 == 0 {
                    nodes[0].center
                } else {
                    r.v(5.0)
                },
                n: r.dir(),
                transmits: r.f() < 0.3,
            };
            let imp = b4.importance(&ctx).to_array();
            for k in 0..4 {
                let want = nodes.get(k).map_or(0.0, |b| b.importance(&ctx));
                // (A zero may differ in sign: `f32::max(-0.0, 0.0)` may give either.)
                assert!(
                    imp[k].to_bits() == want.to_bits() || (imp[k] == 0.0 && want == 0.0),
                    "case {case} lane {k}: {} vs {want}",
                    imp[k]
                );
                lit += (want > 0.0) as usize;
            }
        }
        assert!(lit > 10_000, "too few lit cases ({lit}) to mean much");
    }
}
