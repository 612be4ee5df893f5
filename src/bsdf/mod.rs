//! The ePBR BSDF (Guo et al. 2025, "ePBR: Extended PBR Materials in Image Synthesis",
//! <https://arxiv.org/abs/2504.17062>, sections 3.2-3.4), with the thin-surface roughness of
//! Burley 2015. The contract is `shared/spec/epbr-bsdf.md`; this comment restates it.
//!
//! This module depends only on [`crate::math`]: it takes evaluated numbers
//! ([`BsdfParams`]), never textures or scene types.
//!
//! # Conventions (stated once)
//! - **Local shading frame**, n = +z; all directions are unit vectors in it.
//! - **`wo` points toward the viewer** and must have wo.z > 0: the surface is thin and
//!   two-sided, so the caller flips the frame. For wo.z <= 0 or non-finite input,
//!   [`Bsdf::eval_kernels`] returns zero kernels, [`Bsdf::pdf`] 0 and [`Bsdf::sample`] None.
//! - **f excludes the cosine** (pbrt's convention). wi.z > 0 is reflection, wi.z < 0
//!   transmission.
//! - **Shading-normal policy**: the *geometric* normal decides which side a direction is on;
//!   a direction whose shading-frame side disagrees with its geometric side contributes zero.
//!   The BSDF only sees the shading frame, so the integrator enforces this rule (for BSDF
//!   sampling, light sampling and evaluation alike).
//! - **`BsdfSample::weight` is `f |cos_i| / pdf`** for a non-delta sample (pdf = the one-sample
//!   MIS mixture density over the non-delta lobes, per unit solid angle), and
//!   `f_delta |cos_i| / p_lobe` for a delta sample, whose `pdf` is the discrete probability of
//!   choosing that lobe. In both cases `weight = combine(kernel_weights)`.
//! - **Kernels** ([`Kernels`]) are the parts of f independent of a, m, k_s and t, so that
//!   `f = (1-t)(1-m) a diffuse + k_s (F0 s1 + s2) + t (1 - F0) q` ([`Bsdf::combine`]); the
//!   intrinsic buffers E, S1, S2, Q are their integrals. `q` is 0 when t = 0 (Q is defined
//!   only where T > 0); delta lobes have zero kernels in evaluation.
//!
//! # Parameters
//! | field | symbol | range | default | meaning |
//! |---|---|---|---|---|
//! | `albedo` | a | \[0,1\]^3 | - | base colour, linear RGB |
//! | `roughness` | r | \[0,1\] | - | perceptual roughness, `alpha = r^2` ([`roughness_to_alpha`]) |
//! | `metallic` | m | \[0,1\] | - | forced to 0 when t > 0 |
//! | `transparency` | t | \[0,1\] | 0 | thin-surface transmission weight |
//! | `ior` | eta | >= 1 | 1.5 | gives `F0_eta = ((eta-1)/(eta+1))^2` and [`alpha_t`] |
//! | `specular` | k_s | \[0,1\] | 1 | effective weight `lerp(k_s, 1, m)` |
//!
//! # The model
//! - `F(c) = F0 + (1 - F0)(1 - c)^5`, `F0 = lerp(F0_eta, a, m)`.
//! - GGX `D(h) = alpha^2 / (pi (h.z^2 (alpha^2 - 1) + 1)^2)`; Smith-Schlick
//!   `G1(w) = |w.z| / (|w.z| (1 - k) + k)`, k = alpha/2, `G = G1(wo) G1(wi)`.
//! - Diffuse `a / pi`; specular reflection `D(h_r) F(wo.h_r) G / (4 cos_o cos_i)`; thin
//!   transmission `D_t(h_t) (1 - F(wo.h_t)) G_t / (4 cos_o cos_i)` with the mirrored
//!   `wi' = (wi.x, wi.y, -wi.z)`, `h_t = normalize(wo + wi')` and
//!   `alpha_t = max(1e-4, alpha (0.65 eta - 0.35))`.
//! - Full: `f = (1 - t)(1 - m) f_d + k_s f_s + t f_t` (weights in [`lobes::lobe_weights`],
//!   the one function to change for an energy-conserving variant).
//!
//! # Decisions of the spec
//! - The paper's Eq. 8 prints F for the transmitted part; we use **(1 - F)**, so a smooth pane
//!   reflects F and transmits 1 - F.
//! - **k_s scales the specular reflection only** (not the transmission, not the diffuse),
//!   through `lerp(k_s, 1, m)`, so metals are unaffected.
//! - **Smooth limit**: for `alpha < 1e-3` ([`params::SMOOTH_ALPHA`]) both specular lobes are
//!   Dirac deltas: mirror reflection with weight `k_s F(cos_o)` and straight-through
//!   transmission along -wo with weight `t (1 - F(cos_o))`. Evaluation of a delta lobe is zero;
//!   only sampling produces it. A smooth pane with t > 0 lets shadow rays through with
//!   `t (1 - F(|cos|))` ([`Bsdf::smooth_transmittance`]).
//! - Thin roughness: Burley's thin-surface factor is applied to alpha (not to r).
//!
//! # Sampling
//! A lobe is chosen with probability proportional to the luminance of `(1-t)(1-m) a`,
//! `k_s F(cos_o)` and `t (1 - F(cos_o))` ([`lobes::LobeProbabilities`]), optionally mixed with
//! a floor ([`Bsdf::with_lobe_floor`]). The GGX lobes are sampled by visible normals
//! (Heitz 2018) whose density uses the exact Smith G1 ([`ggx`]); f keeps Smith-Schlick. A
//! sampled reflection that falls below the horizon is lost (`sample` returns None), so the
//! density of the non-delta lobes integrates to their selected probability minus that loss.
//!
//! # Energy
//! The model as printed is not energy conserving: the diffuse lobe is not reduced by 1 - F.
//! Each lobe alone stays <= 1 (test `bsdf_albedo::glossy_lobes_alone_are_at_most_one`: worst
//! 1.000, the near-smooth transmission lobe at normal incidence), but a white dielectric
//! reflects more than it receives at grazing angles. Measured directional albedo of the full
//! mixture (test `bsdf_albedo::worst_mixture_albedo`, a = 1, k_s = 1, eta = 1.5):
//!
//! | r \ theta_o | 0 | 60 | 80 | 85 | 88 | 89 | 89.5 |
//! |---|---|---|---|---|---|---|---|
//! | 0 (delta) | 1.040 | 1.070 | 1.410 | 1.648 | 1.844 | 1.919 | 1.959 |
//! | 0.05 | 1.040 | 1.070 | 1.405 | 1.631 | 1.785 | 1.796 | 1.731 |
//! | 0.1 | 1.040 | 1.069 | 1.388 | 1.574 | 1.629 | **1.572** | 1.537 |
//! | 0.2 | 1.040 | 1.068 | 1.313 | 1.388 | 1.393 | 1.409 | 1.435 |
//! | 0.5 | 1.036 | 1.048 | 1.103 | 1.127 | 1.144 | 1.158 | 1.159 |
//! | 1 | 1.012 | 1.018 | 1.029 | 1.034 | 1.039 | 1.041 | 1.044 |
//!
//! At 89 degrees and r = 0.1 this is 1.572, agreeing with the 1.57 the spec quotes from an
//! independent implementation. The worst value measured over the whole grid
//! (r in [0, 1], eta in {1.2, 1.5, 2}, t in {0, 0.5, 1}, m in {0, 1}, theta_o <= 89.5) is
//! **1.962**, a smooth white dielectric at 89.5 degrees (eta = 2): 1 + F(cos_o), whose supremum
//! is 2 as theta_o -> 90 degrees. Half-transparent surfaces (t = 0.5) reach 1.481 (the same
//! diffuse excess, halved); glass (t = 1) and metals stay at 1.000 (within 1e-4).

// `!(x > 0.0)` is how this module rejects NaN together with non-positive values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod diffuse;
pub mod fresnel;
pub mod ggx;
pub mod kernels;
pub mod lanes;
pub mod lobes;
pub mod params;
pub mod specular;
pub mod transmission;

pub use kernels::Kernels;
pub use lobes::{LobeProbabilities, LobeWeights};
pub use params::{BsdfParams, alpha_t, roughness_to_alpha};

use fresnel::{schlick, schlick_weight};
use glam::{Vec2, Vec3};

/// The lobe a sample came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Lobe {
    Diffuse,
    Specular,
    Transmission,
}

/// A sampled direction and its weights (see the module docs for the measure).
#[derive(Clone, Copy, Debug)]
pub struct BsdfSample {
    /// Sampled direction, local frame.
    pub wi: Vec3,
    /// Mixture density per unit solid angle (non-delta), or the lobe's discrete selection
    /// probability (delta).
    pub pdf: f32,
    /// True for a mirror or straight-through sample of a smooth surface.
    pub delta: bool,
    /// The lobe that produced the direction.
    pub lobe: Lobe,
    /// All four kernels at wi times |wi.z| / pdf (non-delta), or the delta coefficients over
    /// the selection probability.
    pub kernel_weights: Kernels,
    /// `combine(kernel_weights)` = f |cos| / pdf.
    pub weight: Vec3,
}

/// The ePBR BSDF at one shading point.
#[derive(Clone, Copy, Debug)]
pub struct Bsdf {
    pub params: BsdfParams,
    weights: LobeWeights,
    alpha: f32,
    alpha_t: f32,
    floor: f32,
}

impl Bsdf {
    pub fn new(params: &BsdfParams) -> Self {
        let alpha = roughness_to_alpha(params.roughness);
        Bsdf {
            params: *params,
            weights: lobes::lobe_weights(params),
            alpha,
            alpha_t: alpha_t(alpha, params.ior),
            floor: 0.0,
        }
    }

    /// Give the diffuse and specular lobes (and the transmission lobe where t > 0) at least
    /// this selection probability, e.g. at the camera ray's first hit so that every intrinsic
    /// buffer is estimated even where its lobe weight is 0. Clamped to [0, 1/number of lobes].
    pub fn with_lobe_floor(self, floor: f32) -> Self {
        Bsdf { floor, ..self }
    }

    /// `F0 = lerp(F0_eta, a, m)`.
    pub fn f0(&self) -> Vec3 {
        self.weights.f0
    }

    /// GGX width of the reflection lobe.
    pub fn alpha(&self) -> f32 {
        self.alpha
    }

    /// GGX width of the thin transmission lobe.
    pub fn alpha_t(&self) -> f32 {
        self.alpha_t
    }

    /// The lobe weights that [`Bsdf::combine`] applies.
    pub fn lobe_weights(&self) -> &LobeWeights {
        &self.weights
    }

    /// Selection probabilities in use for this `wo` (floor included).
    #[inline]
    pub fn lobe_probabilities(&self, wo: Vec3) -> LobeProbabilities {
        LobeProbabilities::new(&self.weights, wo.z, self.floor)
    }

    /// Specular lobes are Dirac deltas (alpha < 1e-3).
    pub fn is_smooth(&self) -> bool {
        self.alpha < params::SMOOTH_ALPHA
    }

    fn valid_wo(wo: Vec3) -> bool {
        wo.z > 0.0 && wo.is_finite()
    }

    /// The kernels at (wo, wi), cosine excluded; zero for delta lobes and invalid input.
    /// Without a lobe floor, the specular kernels of a surface whose specular weight is 0
    /// (k_s = 0) are not computed (they are 0 then): nothing could use them. With a floor
    /// (the buffers' first hit) every kernel is computed.
    pub fn eval_kernels(&self, wo: Vec3, wi: Vec3) -> Kernels {
        if !Self::valid_wo(wo) || !wi.is_finite() {
            return Kernels::default();
        }
        self.eval_parts(None, true, wo, wi).0
    }

    /// `(1-t)(1-m) a k.diffuse + k_s_eff (F0 k.s1 + k.s2) + t (1 - F0) k.q`.
    pub fn combine(&self, k: &Kernels) -> Vec3 {
        self.weights.combine(k)
    }

    /// f(wo, wi), cosine excluded.
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        self.combine(&self.eval_kernels(wo, wi))
    }

    /// One-sample MIS mixture density of [`Bsdf::sample`] per unit solid angle over the
    /// non-delta lobes, with the selection probabilities in use (floor included).
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        if !Self::valid_wo(wo) || !wi.is_finite() {
            return 0.0;
        }
        self.pdf_with(&self.lobe_probabilities(wo), wo, wi)
    }

    /// [`Bsdf::eval_kernels`] and [`Bsdf::pdf`] together, with the selection probabilities
    /// `p` of this `wo` ([`Bsdf::lobe_probabilities`]) at hand: the half vector and its GGX
    /// density are computed once for both. The same numbers as the two calls.
    ///
    /// Inlined (as is [`Bsdf::sample_with`]): returned through memory, the kernels were
    /// written as four floats and read back as one vector, a store-forwarding stall at every
    /// light sample (perf).
    #[inline(always)]
    pub fn eval_with_pdf(&self, p: &LobeProbabilities, wo: Vec3, wi: Vec3) -> (Kernels, f32) {
        if !Self::valid_wo(wo) || !wi.is_finite() {
            return (Kernels::default(), 0.0);
        }
        self.eval_parts(Some(p), true, wo, wi)
    }

    /// [`Bsdf::pdf`] with the selection probabilities for this `wo` already at hand.
    fn pdf_with(&self, p: &LobeProbabilities, wo: Vec3, wi: Vec3) -> f32 {
        self.eval_parts(Some(p), false, wo, wi).1
    }

    /// The one copy of evaluation: the kernels when `want_k`, the mixture density under `p`
    /// when given, for a valid wo and a finite wi. Each specular lobe's half vector and D
    /// serve both.
    #[inline(always)]
    fn eval_parts(
        &self,
        p: Option<&LobeProbabilities>,
        want_k: bool,
        wo: Vec3,
        wi: Vec3,
    ) -> (Kernels, f32) {
        let smooth = self.is_smooth();
        let mut k = Kernels::default();
        let mut pdf = 0.0;
        if wi.z > 0.0 {
            if want_k {
                k.diffuse = diffuse::kernel(wi);
            }
            if let Some(p) = p {
                pdf = p.diffuse * diffuse::pdf(wi);
            }
            let spec_k = want_k && !smooth && (self.weights.specular > 0.0 || self.floor > 0.0);
            let spec_p = p.filter(|p| !smooth && p.specular > 0.0);
            if spec_k || spec_p.is_some() {
                let hf = specular::half(self.alpha, wo, wi);
                if spec_k {
                    (k.s1, k.s2) = hf.map_or((0.0, 0.0), |hf| {
                        specular::kernels_at(self.alpha, wo, wi, &hf)
                    });
                }
                if let Some(p) = spec_p {
                    let ps = hf.map_or(0.0, |hf| specular::pdf_at(self.alpha, wo, &hf));
                    pdf += p.specular * ps;
                }
            }
        } else if wi.z < 0.0 && !smooth {
            let tran_k = want_k && self.params.transparency > 0.0;
            let tran_p = p.filter(|p| p.transmission > 0.0);
            if tran_k || tran_p.is_some() {
                let hf = transmission::half(self.alpha_t, wo, wi);
                if tran_k {
                    k.q = hf.map_or(0.0, |hf| transmission::kernel_at(self.alpha_t, wo, wi, &hf));
                }
                if let Some(p) = tran_p {
                    let pt = hf.map_or(0.0, |hf| transmission::pdf_at(self.alpha_t, wo, &hf));
                    pdf = p.transmission * pt;
                }
            }
        }
        (k, pdf)
    }

    /// Sample a direction from uniform numbers: `u_lobe` chooses the lobe, `u` the direction.
    /// None when the sample does not exist (invalid wo, or a microfacet reflection below the
    /// horizon).
    pub fn sample(&self, wo: Vec3, u_lobe: f32, u: Vec2) -> Option<BsdfSample> {
        if !Self::valid_wo(wo) {
            return None;
        }
        self.sample_with(&self.lobe_probabilities(wo), wo, u_lobe, u)
    }

    /// [`Bsdf::sample`] with the selection probabilities `p` of this `wo` at hand.
    #[inline(always)]
    pub fn sample_with(
        &self,
        p: &LobeProbabilities,
        wo: Vec3,
        u_lobe: f32,
        u: Vec2,
    ) -> Option<BsdfSample> {
        if !Self::valid_wo(wo) {
            return None;
        }
        let lobe = choose_lobe(p, u_lobe);
        let smooth = self.is_smooth();

        // Delta lobes: discrete probability, coefficients split like the kernels.
        if smooth && lobe != Lobe::Diffuse {
            let w = schlick_weight(wo.z);
            let (wi, pdf, kernels) = match lobe {
                Lobe::Specular => {
                    let k = Kernels {
                        s1: 1.0 - w,
                        s2: w,
                        ..Kernels::default()
                    };
                    (Vec3::new(-wo.x, -wo.y, wo.z), p.specular, k)
                }
                _ => (
                    -wo,
                    p.transmission,
                    Kernels {
                        q: 1.0 - w,
                        ..Kernels::default()
                    },
                ),
            };
            if !(pdf > 0.0) {
                return None;
            }
            let kernel_weights = kernels.scaled(1.0 / pdf);
            let weight = self.combine(&kernel_weights);
            return Some(BsdfSample {
                wi,
                pdf,
                delta: true,
                lobe,
                kernel_weights,
                weight,
            });
        }

        // Non-delta lobes: draw from the chosen lobe, weight with the mixture density.
        let wi = match lobe {
            Lobe::Diffuse => diffuse::sample(u),
            Lobe::Specular => specular::sample(self.alpha, wo, u)?,
            Lobe::Transmission => transmission::sample(self.alpha_t, wo, u)?,
        };
        if !wi.is_finite() {
            return None;
        }
        let (kernels, pdf) = self.eval_parts(Some(p), true, wo, wi);
        if !(pdf > 0.0) || !pdf.is_finite() {
            return None;
        }
        let kernel_weights = kernels.scaled(wi.z.abs() / pdf);
        if !kernel_weights.is_finite() {
            return None;
        }
        let weight = self.combine(&kernel_weights);
        Some(BsdfSample {
            wi,
            pdf,
            delta: false,
            lobe,
            kernel_weights,
            weight,
        })
    }

    /// For a smooth surface with t > 0, the fraction `t (1 - F(|cos|))` of radiance a shadow
    /// ray carries straight through it (F with F0_eta, since m = 0 when t > 0). None when the
    /// surface blocks shadow rays (rough, or opaque).
    pub fn smooth_transmittance(&self, cos: f32) -> Option<Vec3> {
        if !self.is_smooth() || !(self.params.transparency > 0.0) {
            return None;
        }
        let f = schlick(self.weights.f0, cos.abs().min(1.0));
        Some(self.weights.transmission * (Vec3::ONE - f))
    }

    /// Selection probability of the delta transmission lobe for this wo (floor included; |wo.z|
    /// is used, so either side of a thin pane gives the same number). 0 when the surface has
    /// no delta transmission lobe (rough, or t = 0).
    pub fn transmission_probability(&self, wo: Vec3) -> f32 {
        if !self.is_smooth() || !(self.params.transparency > 0.0) {
            return 0.0;
        }
        LobeProbabilities::new(&self.weights, wo.z.abs(), self.floor).transmission
    }
}

/// The lobe selected by `u` in [0,1); rounding never selects a lobe of probability zero.
fn choose_lobe(p: &LobeProbabilities, u: f32) -> Lobe {
    if u < p.diffuse || (p.specular <= 0.0 && p.transmission <= 0.0) {
        Lobe::Diffuse
    } else if u < p.diffuse + p.specular || p.transmission <= 0.0 {
        Lobe::Specular
    } else {
        Lobe::Transmission
    }
}
