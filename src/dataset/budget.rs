//! The sample budget of a view: a fixed count, or samples until the image's noise falls
//! below a target, with a cap. The noise is `sqrt(mean(var / (mean^2 + 0.01)))` over every
//! pixel and colour channel, var being the variance of the pixel's mean estimate (the same
//! epsilon as relMSE, so black pixels are defined): the expected relMSE of the image against
//! the converged one, were the samples independent (under Sobol it over-estimates it).
//! The view's meta.json says which rule stopped it. The noise is summed in a fixed order,
//! so the stopping point does not depend on the thread count.

use super::job::{Budget, Overrides};
use crate::render::film::Film;
use rayon::prelude::*;
use serde::Serialize;

/// What decides when a view is done.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Rule {
    Spp(u32),
    TargetNoise {
        target: f32,
        min_spp: u32,
        max_spp: u32,
    },
}

/// Why a view stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stop {
    /// It reached its fixed sample count.
    Spp,
    /// Its noise fell below the target.
    TargetNoise,
    /// It reached the cap before the target.
    MaxSpp,
}

impl Rule {
    /// The rule of the job; `--spp N` makes it a fixed count.
    pub fn of(b: &Budget, o: &Overrides) -> Rule {
        match (o.spp, b.target_noise) {
            (Some(n), _) => Rule::Spp(n),
            (None, Some(target)) => Rule::TargetNoise {
                target,
                min_spp: b.min_spp.max(2),
                max_spp: b.max_spp,
            },
            (None, None) => Rule::Spp(b.spp),
        }
    }

    /// The most samples the view may take.
    pub fn max_spp(&self) -> u32 {
        match *self {
            Rule::Spp(n) => n,
            Rule::TargetNoise { max_spp, .. } => max_spp,
        }
    }

    /// Is the film done, and why? `noise` is computed only when the rule needs it.
    pub fn done(&self, film: &Film) -> Option<(Stop, Option<f64>)> {
        match *self {
            Rule::Spp(n) => (film.spp_done >= n).then_some((Stop::Spp, None)),
            Rule::TargetNoise {
                target,
                min_spp,
                max_spp,
            } => {
                if film.spp_done < min_spp.min(max_spp) {
                    return None;
                }
                let e = noise(film);
                if e <= target as f64 {
                    Some((Stop::TargetNoise, Some(e)))
                } else if film.spp_done >= max_spp {
                    Some((Stop::MaxSpp, Some(e)))
                } else {
                    None
                }
            }
        }
    }
}

/// `sqrt(mean(var / (mean^2 + 0.01)))` over pixels and channels (module docs).
pub fn noise(film: &Film) -> f64 {
    let w = film.width as usize;
    let rows: Vec<f64> = film
        .pixels
        .par_chunks(w)
        .map(|row| {
            row.iter()
                .map(|p| {
                    let (m, v) = (p.mean(), p.var_of_mean());
                    (0..3)
                        .map(|c| v[c] as f64 / ((m[c] as f64).powi(2) + 0.01))
                        .sum::<f64>()
                })
                .sum()
        })
        .collect();
    (rows.iter().sum::<f64>() / (3 * film.pixels.len()).max(1) as f64).sqrt()
}
