//! The exact compositions, from what the renderer traced:
//!
//! - **exact**: the identity from the factor buffers,
//!   `I = Le + (1-T)(1-M) A E + ks (F0 S1 + S2) + T (1-F0) Q`, `F0 = lerp(F0_eta, A, M)`,
//!   through the BSDF's own lobe weighting (`LobeWeights::split`). With the emission layer
//!   `Lem` at hand (renders of this project) the emission term is `Lem` and the lobes are
//!   weighted by coverage alpha, `I = Lem + alpha (...)`: the same where alpha is 0 or 1 (every
//!   pixel in pixel-centre mode), and exact at silhouettes against the sky too (Lem holds the
//!   sky's share there; Le holds only the surface's).
//! - **layers**: `I = Lem + Ld + Ls + Lt`; with edits, the edited pixels add
//!   `alpha (lobes(edited X) - lobes(X))`, the change the edit makes, to their layers.

use super::ComposeError;
use super::buffers::{Buffers, Ch};
use crate::bsdf::LobeWeights;
use crate::bsdf::fresnel::f0_from_ior;
use glam::Vec3;
use rayon::prelude::*;

/// The factor planes of the identity.
pub struct Factors<'a> {
    pub a: &'a [Vec3],
    pub m: &'a [f32],
    pub t: &'a [f32],
    pub ior: &'a [f32],
    pub ks: &'a [f32],
}

impl<'a> Factors<'a> {
    pub fn of(buf: &'a Buffers, what: &str) -> Result<Self, ComposeError> {
        Ok(Factors {
            a: buf.rgb(Ch::A, what)?,
            m: buf.scalar(Ch::M, what)?,
            t: buf.scalar(Ch::T, what)?,
            ior: buf.scalar(Ch::Ior, what)?,
            ks: buf.scalar(Ch::Ks, what)?,
        })
    }

    /// The lobe weights at pixel i (as the BSDF forms them from its parameters).
    #[inline]
    pub fn weights(&self, i: usize) -> LobeWeights {
        let (a, m, t) = (self.a[i], self.m[i], self.t[i]);
        LobeWeights {
            diffuse: (1.0 - t) * (1.0 - m) * a,
            specular: self.ks[i],
            transmission: t,
            f0: Vec3::splat(f0_from_ior(self.ior[i])).lerp(a, m),
        }
    }
}

/// The light integrals the exact modes need.
struct Light<'a> {
    e: &'a [Vec3],
    s1: &'a [Vec3],
    s2: &'a [Vec3],
    q: &'a [Vec3],
}

impl<'a> Light<'a> {
    fn of(buf: &'a Buffers, what: &str) -> Result<Self, ComposeError> {
        Ok(Light {
            e: buf.rgb(Ch::E, what)?,
            s1: buf.rgb(Ch::S1, what)?,
            s2: buf.rgb(Ch::S2, what)?,
            q: buf.rgb(Ch::Q, what)?,
        })
    }

    #[inline]
    fn lobes(&self, f: &Factors, i: usize) -> Vec3 {
        let [d, s, t] = f
            .weights(i)
            .split(self.e[i], self.s1[i], self.s2[i], self.q[i]);
        d + s + t
    }
}

/// Exact mode on `buf` (already edited).
pub fn exact(buf: &Buffers) -> Result<Vec<Vec3>, ComposeError> {
    let what = "--mode exact";
    let f = Factors::of(buf, what)?;
    let light = Light::of(buf, what)?;
    let le = buf.rgb(Ch::Le, what)?;
    let lem = buf.rgb_opt(Ch::Lem);
    let alpha = buf.scalar_opt(Ch::Alpha);
    Ok((0..buf.len())
        .into_par_iter()
        .map(|i| match (lem, alpha) {
            (Some(lem), Some(al)) => lem[i] + al[i] * light.lobes(&f, i),
            _ => le[i] + light.lobes(&f, i),
        })
        .collect())
}

/// Layers mode: `orig` as rendered, `edited` after the edits, `mask` the edited pixels.
pub fn layers(orig: &Buffers, edited: &Buffers, mask: &[bool]) -> Result<Vec<Vec3>, ComposeError> {
    let what = "--mode layers";
    let [lem, ld, ls, lt] = [Ch::Lem, Ch::Ld, Ch::Ls, Ch::Lt].map(|c| orig.rgb(c, what));
    let (lem, ld, ls, lt) = (lem?, ld?, ls?, lt?);
    let any = mask.iter().any(|&m| m);
    let delta = if any {
        let why = "--mode layers with --edit";
        Some((
            Factors::of(orig, why)?,
            Factors::of(edited, why)?,
            Light::of(orig, why)?,
            orig.scalar(Ch::Alpha, why)?,
        ))
    } else {
        None
    };
    Ok((0..orig.len())
        .into_par_iter()
        .map(|i| {
            let base = lem[i] + ld[i] + ls[i] + lt[i];
            match &delta {
                Some((f0, f1, light, alpha)) if mask[i] => {
                    base + alpha[i] * (light.lobes(f1, i) - light.lobes(f0, i))
                }
                _ => base,
            }
        })
        .collect())
}
