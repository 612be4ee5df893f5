//! The split-sum table of the specular lobe, pre-integrated from the project's own f_s
//! (`crate::bsdf::specular`): for a view at `cos_o` and roughness `r`,
//!
//! `DFG1(cos_o, r) = ∫ s1(wo, wi) cos_i dwi`, `DFG2(cos_o, r) = ∫ s2(wo, wi) cos_i dwi`,
//!
//! with s1, s2 the S1/S2 kernels (`D G (1-(1-c)^5) / (4 cos_o cos_i)` and
//! `D G (1-c)^5 / (4 cos_o cos_i)`), so that under uniform incident radiance L the specular
//! reflection is exactly `ks (F0 DFG1 + DFG2) L`. The table is generated here (not copied from
//! a game engine): each entry is a quasi-Monte Carlo estimate with the BSDF's own
//! visible-normal sampling and density, on a Fibonacci lattice of [`SAMPLES`] points (the
//! estimator `kernel cos_i / pdf` is smooth, so the error is ~1e-4; a test compares entries
//! and interpolated values with brute-force quadrature). Below the BSDF's smooth limit
//! (alpha < 1e-3) the lobe is a mirror: `DFG1 = 1 - (1-cos_o)^5`, `DFG2 = (1-cos_o)^5`.
//! Look-ups interpolate bilinearly between nodes at `cos_o = i / (N_COS-1)` (cos_o = 0 is
//! evaluated at 1e-3) and `r = j / (N_R-1)`.

use crate::bsdf::fresnel::schlick_weight;
use crate::bsdf::params::SMOOTH_ALPHA;
use crate::bsdf::{roughness_to_alpha, specular};
use glam::{Vec2, Vec3};
use std::sync::OnceLock;

/// Nodes in cos_o and in roughness.
pub const N_COS: usize = 32;
pub const N_R: usize = 32;
/// Quasi-random samples per entry.
pub const SAMPLES: usize = 512;
/// Smallest cos_o evaluated (the kernels are undefined at grazing view).
pub const MIN_COS: f32 = 1e-3;

/// The table: `t[j * N_COS + i] = (DFG1, DFG2)` at node (cos_i, r_j).
pub struct Dfg {
    t: Vec<(f32, f32)>,
}

/// (DFG1, DFG2) at one (cos_o, r) by quasi-Monte Carlo with `n` lattice points.
pub fn integrate(cos_o: f32, roughness: f32, n: usize) -> (f32, f32) {
    let c = cos_o.clamp(MIN_COS, 1.0);
    let alpha = roughness_to_alpha(roughness.clamp(0.0, 1.0));
    if alpha < SMOOTH_ALPHA {
        let w = schlick_weight(c);
        return (1.0 - w, w);
    }
    let wo = Vec3::new((1.0 - c * c).max(0.0).sqrt(), 0.0, c);
    let (mut a, mut b) = (0.0f64, 0.0f64);
    // Fibonacci lattice: (i + 0.5) / n, frac(i * golden ratio).
    const PHI: f64 = 0.618_033_988_749_894_9;
    for i in 0..n {
        let u = Vec2::new(
            ((i as f64 + 0.5) / n as f64) as f32,
            ((i as f64 * PHI).fract()) as f32,
        );
        let Some(wi) = specular::sample(alpha, wo, u) else {
            continue;
        };
        let pdf = specular::pdf(alpha, wo, wi);
        if !(pdf > 0.0) {
            continue;
        }
        let (s1, s2) = specular::kernels(alpha, wo, wi);
        let k = (wi.z / pdf) as f64;
        a += s1 as f64 * k;
        b += s2 as f64 * k;
    }
    ((a / n as f64) as f32, (b / n as f64) as f32)
}

impl Dfg {
    /// Generate the table (N_COS x N_R entries; a few milliseconds on two cores).
    pub fn generate() -> Self {
        use rayon::prelude::*;
        let t = (0..N_COS * N_R)
            .into_par_iter()
            .map(|k| {
                let (i, j) = (k % N_COS, k / N_COS);
                integrate(
                    i as f32 / (N_COS - 1) as f32,
                    j as f32 / (N_R - 1) as f32,
                    SAMPLES,
                )
            })
            .collect();
        Dfg { t }
    }

    /// The table, generated once per process.
    pub fn shared() -> &'static Dfg {
        static TABLE: OnceLock<Dfg> = OnceLock::new();
        TABLE.get_or_init(Dfg::generate)
    }

    /// The node value (i in 0..N_COS, j in 0..N_R).
    pub fn node(&self, i: usize, j: usize) -> (f32, f32) {
        self.t[j * N_COS + i]
    }

    /// (DFG1, DFG2) at (cos_o, r), bilinear between nodes.
    #[inline]
    pub fn lookup(&self, cos_o: f32, roughness: f32) -> (f32, f32) {
        let x = cos_o.clamp(0.0, 1.0) * (N_COS - 1) as f32;
        let y = roughness.clamp(0.0, 1.0) * (N_R - 1) as f32;
        let (i, j) = ((x as usize).min(N_COS - 2), (y as usize).min(N_R - 2));
        let (fx, fy) = (x - i as f32, y - j as f32);
        let (a, b, c, d) = (
            self.node(i, j),
            self.node(i + 1, j),
            self.node(i, j + 1),
            self.node(i + 1, j + 1),
        );
        let lerp2 = |a: f32, b: f32, c: f32, d: f32| {
            (a * (1.0 - fx) + b * fx) * (1.0 - fy) + (c * (1.0 - fx) + d * fx) * fy
        };
        (lerp2(a.0, b.0, c.0, d.0), lerp2(a.1, b.1, c.1, d.1))
    }
}
