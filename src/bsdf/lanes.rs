//! Eight BSDFs side by side (structure of arrays, one lane per shading point): the lobe
//! probabilities, [`Bsdf::eval_with_pdf`] and [`Bsdf::sample_with`] for all eight in one
//! instruction stream, over the SIMD lanes of [`F32x8`]. The first piece of SIMD shading:
//! a stage that holds its paths' shading points in lanes shades eight per instruction.
//!
//! Every lane makes the scalar code's floating-point operations in the scalar code's order
//! (IEEE add, multiply, divide and square root; `clamp` and `max` as Rust's for all but
//! NaN, which the scalar code rejects before it matters; sines and cosines from the same
//! `f32::sin_cos`, lane by lane), so a lane's numbers are the scalar function's to the last
//! bit, zeros up to their sign. Where the scalar code branches, the lanes compute each side
//! that some lane takes (a GGX lobe, the transmission half of an evaluation only where a
//! lane needs it) and select. `tests` holds them to that on every instruction set.
//!
//! Depends only on [`crate::math`], as the rest of the BSDF does.

use super::params::SMOOTH_ALPHA;
use super::{Bsdf, Lobe};
use crate::math::simd::{F32x8, cross, dot};
use std::f32::consts::{FRAC_1_PI, PI};

/// Three lanes of vectors: x, y, z.
pub type V3<S> = [S; 3];

/// The selection probabilities of eight points ([`LobeProbabilities`] lane by lane).
#[derive(Clone, Copy)]
pub struct Probs<S> {
    pub diffuse: S,
    pub specular: S,
    pub transmission: S,
}

/// The four kernels of eight points ([`super::Kernels`] lane by lane).
#[derive(Clone, Copy)]
pub struct K4<S> {
    pub diffuse: S,
    pub s1: S,
    pub s2: S,
    pub q: S,
}

/// Eight BSDF samples ([`super::BsdfSample`] lane by lane); a lane's numbers mean something
/// only where `ok` is set (where [`Bsdf::sample_with`] gives `Some`).
#[derive(Clone, Copy)]
pub struct Samples<S: F32x8> {
    pub ok: u32,
    pub wi: V3<S>,
    pub pdf: S,
    /// Bit i: lane i's sample is a delta.
    pub delta: u32,
    pub lobe: [Lobe; 8],
    pub kernel_weights: K4<S>,
    pub weight: V3<S>,
}

/// Eight BSDFs, lane k = the k-th of [`BsdfLanes::new`]'s.
#[derive(Clone, Copy)]
pub struct BsdfLanes<S: F32x8> {
    alpha: S,
    alpha_t: S,
    floor: S,
    /// `params.transparency` (only its sign is used: whether the transmission kernel counts).
    transparency: S,
    diffuse: V3<S>,
    specular: S,
    transmission: S,
    f0: V3<S>,
}

#[inline(always)]
fn lanes<S: F32x8>(f: impl Fn(usize) -> f32) -> S {
    S::load(&std::array::from_fn(f))
}

/// Rust's `x.clamp(lo, hi)` (NaN stays NaN).
#[inline(always)]
fn clamp<S: F32x8>(x: S, lo: S, hi: S) -> S {
    let x = S::select(x.lt(lo), lo, x);
    S::select(x.gt(hi), hi, x)
}

/// `x.is_finite()` per lane.
#[inline(always)]
fn finite<S: F32x8>(x: S) -> S::Mask {
    x.abs().lt(S::splat(f32::INFINITY))
}

#[inline(always)]
fn finite3<S: F32x8>(v: V3<S>) -> S::Mask {
    S::and(S::and(finite(v[0]), finite(v[1])), finite(v[2]))
}

#[inline(always)]
fn select3<S: F32x8>(m: S::Mask, a: V3<S>, b: V3<S>) -> V3<S> {
    [0, 1, 2].map(|c| S::select(m, a[c], b[c]))
}

#[inline(always)]
fn scale3<S: F32x8>(v: V3<S>, s: S) -> V3<S> {
    v.map(|c| c.mul(s))
}

/// glam's `normalize` lane by lane: `v * (1 / |v|)`.
#[inline(always)]
pub fn normalize<S: F32x8>(v: V3<S>) -> V3<S> {
    scale3(v, S::splat(1.0).div(dot(v, v).sqrt()))
}

/// [`super::fresnel::schlick_weight`].
#[inline(always)]
fn schlick_weight<S: F32x8>(cos: S) -> S {
    let (zero, one) = (S::splat(0.0), S::splat(1.0));
    let m = clamp(one.sub(clamp(cos, zero, one)), zero, one);
    let m2 = m.mul(m);
    m2.mul(m2).mul(m)
}

/// [`crate::math::luminance`].
#[inline(always)]
fn luminance<S: F32x8>(c: V3<S>) -> S {
    S::splat(0.2126)
        .mul(c[0])
        .add(S::splat(0.7152).mul(c[1]))
        .add(S::splat(0.0722).mul(c[2]))
}

/// A specular half vector and its GGX density ([`super::specular::half`]); `ok` where it
/// exists.
struct Half<S: F32x8> {
    ok: S::Mask,
    h: V3<S>,
    d: S,
}

/// [`super::specular::half`] of (wo, wi) for the widths `alpha`.
#[inline(always)]
fn half<S: F32x8>(alpha: S, wo: V3<S>, wi: V3<S>) -> Half<S> {
    let h = [0, 1, 2].map(|c| wo[c].add(wi[c]));
    let len2 = dot(h, h);
    let ok = len2.gt(S::splat(1e-20));
    let len = len2.sqrt();
    let h = h.map(|c| c.div(len));
    // ggx::d
    let a2 = alpha.mul(alpha);
    let t = h[0]
        .mul(h[0])
        .add(h[1].mul(h[1]))
        .add(h[2].mul(h[2]).mul(a2));
    let d = S::select(
        h[2].gt(S::splat(0.0)),
        a2.div(S::splat(PI).mul(t).mul(t)),
        S::splat(0.0),
    );
    Half { ok, h, d }
}

/// `|cos| (1 - k) + k`, k = alpha / 2 ([`super::ggx::schlick_denominator`]).
#[inline(always)]
fn schlick_denominator<S: F32x8>(alpha: S, cos: S) -> S {
    let k = S::splat(0.5).mul(alpha);
    cos.abs().mul(S::splat(1.0).sub(k)).add(k)
}

/// (S1, S2) at a half vector ([`super::specular::kernels_at`]).
#[inline(always)]
fn kernels_at<S: F32x8>(alpha: S, wo: V3<S>, wi: V3<S>, hf: &Half<S>) -> (S, S) {
    let dg = hf.d.div(
        S::splat(4.0)
            .mul(schlick_denominator(alpha, wo[2]))
            .mul(schlick_denominator(alpha, wi[2])),
    );
    let w = schlick_weight(dot(wo, hf.h).abs());
    (dg.mul(S::splat(1.0).sub(w)), dg.mul(w))
}

/// The density of a reflection at a half vector ([`super::specular::pdf_at`]).
#[inline(always)]
fn pdf_at<S: F32x8>(alpha: S, wo: V3<S>, hf: &Half<S>) -> S {
    let zero = S::splat(0.0);
    let cos_oh = dot(wo, hf.h);
    let z = wo[2];
    let root = z
        .mul(z)
        .add(alpha.mul(alpha).mul(wo[0].mul(wo[0]).add(wo[1].mul(wo[1]))))
        .sqrt();
    let vndf = S::splat(2.0).mul(cos_oh).mul(hf.d).div(z.add(root));
    let vndf = S::select(S::and(z.gt(zero), cos_oh.gt(zero)), vndf, zero);
    S::select(cos_oh.gt(zero), vndf.div(S::splat(4.0).mul(cos_oh)), zero)
}

/// `f32::sin_cos` lane by lane.
#[inline(always)]
fn sin_cos<S: F32x8>(x: S) -> (S, S) {
    let sc = x.to_array().map(f32::sin_cos);
    (lanes(|i| sc[i].0), lanes(|i| sc[i].1))
}

/// The numbers of eight BSDFs that [`BsdfLanes`] loads, filled one lane at a time
/// ([`BsdfSlots::put`]) by a stage that shades its paths one by one.
#[derive(Clone, Copy, Debug, Default)]
pub struct BsdfSlots {
    alpha: [f32; 8],
    alpha_t: [f32; 8],
    floor: [f32; 8],
    transparency: [f32; 8],
    diffuse: [[f32; 8]; 3],
    specular: [f32; 8],
    transmission: [f32; 8],
    f0: [[f32; 8]; 3],
}

impl BsdfSlots {
    /// Lane `l` becomes `b`.
    #[inline(always)]
    pub fn put(&mut self, l: usize, b: &Bsdf) {
        let w = &b.weights;
        self.alpha[l] = b.alpha;
        self.alpha_t[l] = b.alpha_t;
        self.floor[l] = b.floor;
        self.transparency[l] = b.params.transparency;
        for c in 0..3 {
            self.diffuse[c][l] = w.diffuse[c];
            self.f0[c][l] = w.f0[c];
        }
        self.specular[l] = w.specular;
        self.transmission[l] = w.transmission;
    }
}

impl<S: F32x8> BsdfLanes<S> {
    /// The lanes of eight BSDFs.
    #[inline(always)]
    pub fn new(b: [&Bsdf; 8]) -> Self {
        let mut slots = BsdfSlots::default();
        for (l, b) in b.iter().enumerate() {
            slots.put(l, b);
        }
        Self::load(&slots)
    }

    /// The lanes of the BSDFs in `s`.
    #[inline(always)]
    pub fn load(s: &BsdfSlots) -> Self {
        BsdfLanes {
            alpha: S::load(&s.alpha),
            alpha_t: S::load(&s.alpha_t),
            floor: S::load(&s.floor),
            transparency: S::load(&s.transparency),
            diffuse: s.diffuse.each_ref().map(S::load),
            specular: S::load(&s.specular),
            transmission: S::load(&s.transmission),
            f0: s.f0.each_ref().map(S::load),
        }
    }

    /// [`Bsdf::lobe_probabilities`] for the local view directions `wo`.
    #[inline(always)]
    pub fn probabilities(&self, wo: V3<S>) -> Probs<S> {
        // LobeProbabilities::general (its lone-diffuse shortcut gives the same bits).
        let (zero, one) = (S::splat(0.0), S::splat(1.0));
        let est_d = luminance(self.diffuse).max(zero);
        let cos_o = clamp(wo[2], zero, one);
        let w = schlick_weight(cos_o);
        let fresnel = luminance(self.f0.map(|f| f.mul(one.sub(w)).add(w)));
        let min = S::splat(super::lobes::MIN_FRESNEL_ESTIMATE);
        let est_s = self.specular.mul(fresnel.max(min));
        let est_t = self.transmission.mul(one.sub(fresnel).max(min));
        let has_t = self.transmission.gt(zero);
        let n = S::select(has_t, S::splat(3.0), S::splat(2.0));
        let floor = S::select(
            finite(self.floor),
            clamp(self.floor, zero, one.div(n)),
            zero,
        );
        let sum = est_d.add(est_s).add(est_t);
        let pos = sum.gt(zero);
        let third = one.div(n);
        let d = S::select(pos, est_d.div(sum), third);
        let s = S::select(pos, est_s.div(sum), third);
        let t = S::select(pos, est_t.div(sum), S::select(has_t, third, zero));
        let scale = one.sub(n.mul(floor));
        Probs {
            diffuse: floor.add(scale.mul(d)),
            specular: floor.add(scale.mul(s)),
            transmission: S::select(has_t, floor.add(scale.mul(t)), zero),
        }
    }

    /// `wo.z > 0` and finite: where the scalar functions work at all.
    #[inline(always)]
    fn valid_wo(wo: V3<S>) -> S::Mask {
        S::and(wo[2].gt(S::splat(0.0)), finite3(wo))
    }

    /// [`Bsdf::eval_with_pdf`] lane by lane.
    #[inline(always)]
    pub fn eval_with_pdf(&self, p: &Probs<S>, wo: V3<S>, wi: V3<S>) -> (K4<S>, S) {
        let valid = S::and(Self::valid_wo(wo), finite3(wi));
        let (k, pdf) = self.eval_parts(p, wo, wi);
        let zero = S::splat(0.0);
        let k = K4 {
            diffuse: S::select(valid, k.diffuse, zero),
            s1: S::select(valid, k.s1, zero),
            s2: S::select(valid, k.s2, zero),
            q: S::select(valid, k.q, zero),
        };
        (k, S::select(valid, pdf, zero))
    }

    /// `Bsdf::eval_parts` with probabilities and kernels, for valid input.
    #[inline(always)]
    fn eval_parts(&self, p: &Probs<S>, wo: V3<S>, wi: V3<S>) -> (K4<S>, S) {
        let zero = S::splat(0.0);
        let rough = self.alpha.ge(S::splat(SMOOTH_ALPHA));
        let up = wi[2].gt(zero);
        let down = S::and(wi[2].lt(zero), rough);
        // Reflection: the diffuse lobe, then the specular one where it counts.
        let pdf_d = p.diffuse.mul(wi[2].mul(S::splat(FRAC_1_PI)));
        let spec_k = S::and(rough, S::or(self.specular.gt(zero), self.floor.gt(zero)));
        let spec_p = S::and(rough, p.specular.gt(zero));
        // Each GGX lobe only where some lane needs it (the others' values are dropped).
        let (mut s1, mut s2, mut pdf_r) = (zero, zero, pdf_d);
        let spec_any = S::and(up, S::or(spec_k, spec_p));
        if S::bits(spec_any) != 0 {
            let hr = half(self.alpha, wo, wi);
            let spec = S::and(S::and(up, spec_k), hr.ok);
            let (k1, k2) = kernels_at(self.alpha, wo, wi, &hr);
            (s1, s2) = (S::select(spec, k1, zero), S::select(spec, k2, zero));
            let ps = S::select(hr.ok, pdf_at(self.alpha, wo, &hr), zero);
            pdf_r = S::select(spec_p, pdf_d.add(p.specular.mul(ps)), pdf_d);
        }
        // Transmission, with the mirrored wi.
        let tran_p = p.transmission.gt(zero);
        let (mut q, mut pdf_t) = (zero, zero);
        let tran_any = S::and(down, S::or(self.transparency.gt(zero), tran_p));
        if S::bits(tran_any) != 0 {
            let wm = [wi[0], wi[1], wi[2].mul(S::splat(-1.0))];
            let ht = half(self.alpha_t, wo, wm);
            let tran_k = S::and(S::and(down, self.transparency.gt(zero)), ht.ok);
            q = S::select(tran_k, kernels_at(self.alpha_t, wo, wm, &ht).0, zero);
            let pt = S::select(ht.ok, pdf_at(self.alpha_t, wo, &ht), zero);
            pdf_t = S::select(tran_p, p.transmission.mul(pt), zero);
        }
        let k = K4 {
            diffuse: S::select(up, S::splat(FRAC_1_PI), zero),
            s1,
            s2,
            q,
        };
        let pdf = S::select(up, pdf_r, S::select(down, pdf_t, zero));
        (k, pdf)
    }

    /// [`Bsdf::combine`] lane by lane.
    #[inline(always)]
    pub fn combine(&self, k: &K4<S>) -> V3<S> {
        let one = S::splat(1.0);
        [0, 1, 2].map(|c| {
            let d = self.diffuse[c].mul(k.diffuse);
            let s = self.specular.mul(self.f0[c].mul(k.s1).add(k.s2));
            let t = self.transmission.mul(one.sub(self.f0[c])).mul(k.q);
            d.add(s).add(t)
        })
    }

    /// [`Bsdf::sample_with`] lane by lane: `u_lobe` chooses the lobe, `u` the direction.
    #[inline(always)]
    pub fn sample_with(&self, p: &Probs<S>, wo: V3<S>, u_lobe: S, u: [S; 2]) -> Samples<S> {
        let (zero, one) = (S::splat(0.0), S::splat(1.0));
        // choose_lobe
        let no_s = p.specular.le(zero);
        let no_t = p.transmission.le(zero);
        let is_d = S::or(u_lobe.lt(p.diffuse), S::and(no_s, no_t));
        let is_s = S::and_not(S::or(u_lobe.lt(p.diffuse.add(p.specular)), no_t), is_d);
        let (bd, bs) = (S::bits(is_d), S::bits(is_s));
        let lobe = std::array::from_fn(|i| {
            if bd >> i & 1 != 0 {
                Lobe::Diffuse
            } else if bs >> i & 1 != 0 {
                Lobe::Specular
            } else {
                Lobe::Transmission
            }
        });
        let is_t = S::and_not(S::and_not(zero.le(zero), is_d), is_s);
        let smooth = self.alpha.lt(S::splat(SMOOTH_ALPHA));

        // Delta lobes.
        let w = schlick_weight(wo[2]);
        let pdf_delta = S::select(is_s, p.specular, p.transmission);
        let inv = one.div(pdf_delta);
        let dk = K4 {
            diffuse: zero.mul(inv),
            s1: S::select(is_s, one.sub(w), zero).mul(inv),
            s2: S::select(is_s, w, zero).mul(inv),
            q: S::select(is_s, zero, one.sub(w)).mul(inv),
        };
        let neg = S::splat(-1.0);
        let wi_delta = [
            wo[0].mul(neg),
            wo[1].mul(neg),
            S::select(is_s, wo[2], wo[2].mul(neg)),
        ];

        // Non-delta lobes: the disk of the diffuse lobe, or the visible normal of the chosen
        // GGX lobe (its width per lane), with one sine and cosine per lane.
        let o = [u[0], u[1]].map(|c| S::splat(2.0).mul(c).sub(one));
        let wide = o[0].abs().gt(o[1].abs());
        let quarter = S::splat(PI / 4.0);
        let theta = S::select(
            wide,
            quarter.mul(o[1].div(o[0])),
            S::splat(PI / 2.0).sub(quarter.mul(o[0].div(o[1]))),
        );
        let r_disk = S::select(wide, o[0], o[1]);
        let phi = S::splat(2.0 * PI).mul(u[1]);
        let (sin, cos) = sin_cos(S::select(is_d, theta, phi));
        // The concentric disk's point (0 at the centre) and the cosine-weighted direction.
        let off = S::or(o[0].ne(zero), o[1].ne(zero));
        let dx = S::select(off, r_disk.mul(cos), zero);
        let dy = S::select(off, r_disk.mul(sin), zero);
        let dz = one.sub(dx.mul(dx).add(dy.mul(dy))).max(zero).sqrt();
        let wi_diffuse = [dx, dy, dz];
        // ggx::sample_vndf with the lane's width, then the reflection about it (only where
        // some lane drew a GGX lobe).
        let delta = S::and_not(smooth, is_d);
        let ggx = S::and_not(S::and_not(zero.le(zero), is_d), delta);
        let (wi_ggx, above) = if S::bits(ggx) != 0 {
            let a = S::select(is_t, self.alpha_t, self.alpha);
            let vh = normalize([a.mul(wo[0]), a.mul(wo[1]), wo[2]]);
            let len2 = vh[0].mul(vh[0]).add(vh[1].mul(vh[1]));
            let has_len = len2.gt(zero);
            let len = len2.sqrt();
            let t1 = [
                S::select(has_len, vh[1].mul(neg).div(len), one),
                S::select(has_len, vh[0].div(len), zero),
                S::select(has_len, zero.div(len), zero),
            ];
            let t2 = cross(vh, t1);
            let r = u[0].sqrt();
            let p1 = r.mul(cos);
            let sv = S::splat(0.5).mul(one.add(vh[2]));
            let p2 = one
                .sub(sv)
                .mul(one.sub(p1.mul(p1)).max(zero).sqrt())
                .add(sv.mul(r).mul(sin));
            let c = one.sub(p1.mul(p1)).sub(p2.mul(p2)).max(zero).sqrt();
            let nh = [0, 1, 2].map(|k| p1.mul(t1[k]).add(p2.mul(t2[k])).add(c.mul(vh[k])));
            let h = normalize([a.mul(nh[0]), a.mul(nh[1]), nh[2].max(zero)]);
            let two_dot = S::splat(2.0).mul(dot(wo, h));
            let refl = [0, 1, 2].map(|k| two_dot.mul(h[k]).sub(wo[k]));
            let above = refl[2].gt(zero);
            let wi_ggx = [refl[0], refl[1], S::select(is_t, refl[2].mul(neg), refl[2])];
            (wi_ggx, above)
        } else {
            ([zero; 3], zero.lt(zero))
        };
        let wi_rough = select3(is_d, wi_diffuse, wi_ggx);
        let drawn = S::and(S::or(is_d, above), finite3(wi_rough));
        let (k, pdf) = self.eval_parts(p, wo, wi_rough);
        let pdf_ok = S::and(pdf.gt(zero), finite(pdf));
        let kscale = wi_rough[2].abs().div(pdf);
        let rk = K4 {
            diffuse: k.diffuse.mul(kscale),
            s1: k.s1.mul(kscale),
            s2: k.s2.mul(kscale),
            q: k.q.mul(kscale),
        };
        let rk_ok = S::and(
            S::and(finite(rk.diffuse), finite(rk.s1)),
            S::and(finite(rk.s2), finite(rk.q)),
        );
        // Put together: the delta sample where the surface is smooth and a specular lobe was
        // chosen (`delta`), the rough one elsewhere.
        let ok_delta = pdf_delta.gt(zero);
        let ok_rough = S::and(S::and(drawn, pdf_ok), rk_ok);
        let ok = S::and(
            Self::valid_wo(wo),
            S::or(S::and(delta, ok_delta), S::and_not(ok_rough, delta)),
        );
        let kernel_weights = K4 {
            diffuse: S::select(delta, dk.diffuse, rk.diffuse),
            s1: S::select(delta, dk.s1, rk.s1),
            s2: S::select(delta, dk.s2, rk.s2),
            q: S::select(delta, dk.q, rk.q),
        };
        Samples {
            ok: S::bits(ok),
            wi: select3(delta, wi_delta, wi_rough),
            pdf: S::select(delta, pdf_delta, pdf),
            delta: S::bits(delta),
            lobe,
            weight: self.combine(&kernel_weights),
            kernel_weights,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bsdf::{BsdfParams, Kernels};
    use crate::math::sampler::Sampler;
    use crate::math::simd::{Isa, Portable};
    use glam::{Vec2, Vec3};

    /// The same number: equal bits, zeros of either sign, or both NaN.
    fn same(a: f32, b: f32) -> bool {
        a.to_bits() == b.to_bits() || (a == 0.0 && b == 0.0) || (a.is_nan() && b.is_nan())
    }

    fn same_k(a: &Kernels, b: [f32; 4]) -> bool {
        [a.diffuse, a.s1, a.s2, a.q]
            .iter()
            .zip(b)
            .all(|(&x, y)| same(x, y))
    }

    /// What the lanes gave for one group of eight, as arrays.
    struct Got {
        probs: [[f32; 3]; 8],
        eval: [([f32; 4], f32); 8],
        ok: u32,
        delta: u32,
        lobe: [Lobe; 8],
        wi: [[f32; 3]; 8],
        pdf: [f32; 8],
        kw: [[f32; 4]; 8],
        weight: [[f32; 3]; 8],
    }

    #[inline(always)]
    fn run<S: F32x8>(
        b: [&Bsdf; 8],
        wo: [Vec3; 8],
        wi: [Vec3; 8],
        ul: [f32; 8],
        u: [Vec2; 8],
    ) -> Got {
        let v3 = |v: &[Vec3; 8]| [0, 1, 2].map(|c| lanes::<S>(|i| v[i][c]));
        let arr = |x: S| x.to_array();
        let t3 = |v: V3<S>| {
            let a = v.map(arr);
            std::array::from_fn(|i| [a[0][i], a[1][i], a[2][i]])
        };
        let t4 = |k: &K4<S>| {
            let a = [k.diffuse, k.s1, k.s2, k.q].map(arr);
            std::array::from_fn(|i| [a[0][i], a[1][i], a[2][i], a[3][i]])
        };
        let l = BsdfLanes::<S>::new(b);
        let (wo, wi) = (v3(&wo), v3(&wi));
        let p = l.probabilities(wo);
        let probs = {
            let a = [p.diffuse, p.specular, p.transmission].map(arr);
            std::array::from_fn(|i| [a[0][i], a[1][i], a[2][i]])
        };
        let (k, pdf) = l.eval_with_pdf(&p, wo, wi);
        let (k, pdf): ([[f32; 4]; 8], _) = (t4(&k), arr(pdf));
        let s = l.sample_with(&p, wo, S::load(&ul), [lanes(|i| u[i].x), lanes(|i| u[i].y)]);
        Got {
            probs,
            eval: std::array::from_fn(|i| (k[i], pdf[i])),
            ok: s.ok,
            delta: s.delta,
            lobe: s.lobe,
            wi: t3(s.wi),
            pdf: arr(s.pdf),
            kw: t4(&s.kernel_weights),
            weight: t3(s.weight),
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn run_avx2(b: [&Bsdf; 8], wo: [Vec3; 8], wi: [Vec3; 8], ul: [f32; 8], u: [Vec2; 8]) -> Got {
        run::<crate::math::simd::Avx2>(b, wo, wi, ul, u)
    }

    /// Random materials (smooth, rough, metallic, transparent, with and without a lobe
    /// floor), view and light directions (grazing and below the horizon too) and numbers:
    /// every lane gives what the scalar BSDF gives, bit for bit, with the AVX2 and the
    /// portable lanes.
    #[test]
    fn lanes_give_the_scalar_bsdf_bit_for_bit() {
        let mut rng = Sampler::new(11, 0, 0);
        let mut f = || rng.next_1d();
        let pick = |f: &mut dyn FnMut() -> f32, xs: &[f32]| {
            let r = f();
            if r < 0.5 {
                xs[((r * 2.0) * xs.len() as f32) as usize % xs.len()]
            } else {
                f()
            }
        };
        let isas: Vec<Isa> = [Isa::detect(), Isa::Portable].into_iter().collect();
        let (mut sampled, mut deltas, mut lobes) = (0, 0, [0; 3]);
        for case in 0..4000 {
            let bsdfs: Vec<Bsdf> = (0..8)
                .map(|_| {
                    let p = BsdfParams::new(
                        Vec3::new(f(), f(), f()),
                        pick(&mut f, &[0.0, 0.01, 0.03, 1.0]),
                        pick(&mut f, &[0.0, 1.0]),
                        pick(&mut f, &[0.0, 0.0, 1.0]),
                        1.0 + 1.5 * f(),
                        pick(&mut f, &[0.0, 1.0]),
                    );
                    let floor = if f() < 0.5 { 0.0 } else { 0.2 * f() };
                    Bsdf::new(&p).with_lobe_floor(floor)
                })
                .collect();
            let dir = |f: &mut dyn FnMut() -> f32, up: bool| {
                let z = if up { f() } else { 2.0 * f() - 1.0 };
                let z = if f() < 0.05 { 1e-4 * z } else { z };
                let r = (1.0 - z * z).max(0.0).sqrt();
                let phi = 2.0 * PI * f();
                Vec3::new(r * phi.cos(), r * phi.sin(), z).normalize()
            };
            let wo: [Vec3; 8] = std::array::from_fn(|_| {
                let up = f() < 0.95;
                dir(&mut f, up)
            });
            let wi: [Vec3; 8] = std::array::from_fn(|_| dir(&mut f, false));
            let ul: [f32; 8] = std::array::from_fn(|_| pick(&mut f, &[0.0, 0.999_999_94]));
            let u: [Vec2; 8] = std::array::from_fn(|_| {
                Vec2::new(pick(&mut f, &[0.0, 0.5]), pick(&mut f, &[0.0, 0.5]))
            });
            let b: [&Bsdf; 8] = std::array::from_fn(|i| &bsdfs[i]);
            for &isa in &isas {
                let got = match isa {
                    #[cfg(target_arch = "x86_64")]
                    // SAFETY: detected.
                    Isa::Avx2 => unsafe { run_avx2(b, wo, wi, ul, u) },
                    _ => run::<Portable>(b, wo, wi, ul, u),
                };
                for i in 0..8 {
                    let at = format!(
                        "{isa:?} case {case} lane {i}: {:?} wo {} wi {}",
                        b[i], wo[i], wi[i]
                    );
                    let p = b[i].lobe_probabilities(wo[i]);
                    let want = [p.diffuse, p.specular, p.transmission];
                    assert!(
                        want.iter().zip(got.probs[i]).all(|(&a, b)| same(a, b)),
                        "{at}: probs {want:?} vs {:?}",
                        got.probs[i]
                    );
                    let (k, pdf) = b[i].eval_with_pdf(&p, wo[i], wi[i]);
                    assert!(
                        same_k(&k, got.eval[i].0) && same(pdf, got.eval[i].1),
                        "{at}: eval {k:?} {pdf} vs {:?}",
                        got.eval[i]
                    );
                    let s = b[i].sample_with(&p, wo[i], ul[i], u[i]);
                    assert_eq!(s.is_some(), got.ok >> i & 1 != 0, "{at}: sample {s:?}");
                    let Some(s) = s else { continue };
                    assert_eq!(s.delta, got.delta >> i & 1 != 0, "{at}");
                    assert_eq!(s.lobe, got.lobe[i], "{at}");
                    let wi_ok =
                        s.wi.to_array()
                            .iter()
                            .zip(got.wi[i])
                            .all(|(&a, b)| same(a, b));
                    let w_ok = s
                        .weight
                        .to_array()
                        .iter()
                        .zip(got.weight[i])
                        .all(|(&a, b)| same(a, b));
                    assert!(
                        wi_ok
                            && w_ok
                            && same(s.pdf, got.pdf[i])
                            && same_k(&s.kernel_weights, got.kw[i]),
                        "{at}: sample {s:?} vs wi {:?} pdf {} kw {:?} weight {:?}",
                        got.wi[i],
                        got.pdf[i],
                        got.kw[i],
                        got.weight[i]
                    );
                    if isa == Isa::Portable {
                        sampled += 1;
                        deltas += s.delta as usize;
                        lobes[s.lobe as usize] += 1;
                    }
                }
            }
        }
        // Enough of every kind of sample for the comparison to mean something.
        assert!(
            sampled > 20_000 && deltas > 1000 && lobes.iter().all(|&n| n > 1000),
            "{sampled} {deltas} {lobes:?}"
        );
    }
}
