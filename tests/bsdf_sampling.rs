//! Sampling of the full BSDF against its pdf: chi-square goodness of fit for each lobe alone
//! and for the mixture over a grid of (r, m, t, eta, theta_o), the normalisation of the pdf,
//! and the agreement of `sample` with `eval` and `pdf` at the sampled direction.

#[path = "common/chi2.rs"]
mod chi2;

use chi2::{Chart, FitReport, HalfMode, Resolution, assert_all_pass, fit, integrate_chart};
use epbr::bsdf::{Bsdf, BsdfParams, Lobe};
use epbr::math::sampler::Sampler;
use glam::{DVec3, Vec3};
use rayon::prelude::*;

const R: [f32; 8] = [0.0, 0.05, 0.1, 0.2, 0.35, 0.5, 0.75, 1.0];
const THETA: [f64; 5] = [0.0, 30.0, 60.0, 85.0, 89.0];
const ETA: [f32; 3] = [1.2, 1.5, 2.0];
const N: usize = 60_000;

#[derive(Clone, Debug)]
struct Config {
    name: String,
    bsdf: Bsdf,
    theta: f64,
}

fn wo_at(theta_deg: f64) -> DVec3 {
    let t = theta_deg.to_radians();
    let phi = -0.4f64;
    DVec3::new(t.sin() * phi.cos(), t.sin() * phi.sin(), t.cos())
}

fn config(what: &str, p: BsdfParams, floor: f32, theta: f64) -> Config {
    let name = format!(
        "{what} r={} m={} t={} eta={} ks={} floor={floor} theta_o={theta}",
        p.roughness, p.metallic, p.transparency, p.ior, p.specular
    );
    Config {
        name,
        bsdf: Bsdf::new(&p).with_lobe_floor(floor),
        theta,
    }
}

/// Half-vector charts for the reflection hemisphere and (where t > 0) the transmission one,
/// each scaled to its lobe's width.
fn half_charts(c: &Config, wo: DVec3) -> Vec<Chart> {
    let b = &c.bsdf;
    let mut charts = vec![Chart::HalfVector {
        wo,
        alpha: b.alpha().max(1e-3) as f64,
        mode: HalfMode::Reflect,
    }];
    if b.params.transparency > 0.0 {
        let alpha = b.alpha_t().max(1e-3) as f64;
        charts.push(Chart::HalfVector {
            wo,
            alpha,
            mode: HalfMode::Transmit,
        });
    }
    charts
}

/// Draw the samples once (delta samples count as lost: their mass is 1 - integral of pdf) and
/// test them over the half-vector charts, and for wide lobes also over the plain sphere.
fn run(c: &Config, seed: u32) -> Vec<FitReport> {
    let wo = wo_at(c.theta);
    let wo32 = wo.as_vec3();
    let samples: Vec<Option<DVec3>> = (0..N)
        .map(|i| {
            let mut s = Sampler::new(seed, 0, i as u32);
            let u_lobe = s.next_1d();
            let u = s.next_2d();
            c.bsdf
                .sample(wo32, u_lobe, u)
                .filter(|s| !s.delta)
                .map(|s| s.wi.as_dvec3())
        })
        .collect();
    let pdf = |w: DVec3| c.bsdf.pdf(wo32, w.as_vec3()) as f64;
    let res = Resolution::default();
    let mut reports = vec![fit(
        &c.name,
        &half_charts(c, wo),
        &res,
        N,
        samples.iter().copied(),
        &pdf,
    )];
    // The plain sphere histogram is an independent cross-check of the charts, usable only
    // where every non-delta lobe is wide enough for its quadrature.
    let b = &c.bsdf;
    let narrowest = if b.params.transparency > 0.0 {
        b.alpha().min(b.alpha_t())
    } else {
        b.alpha()
    };
    if narrowest >= 0.3 {
        let name = format!("{} [sphere]", c.name);
        let res = Resolution {
            u_bins: 12,
            v_bins: 24,
            gauss: 4,
            subdiv: 5,
        };
        reports.push(fit(
            &name,
            &[Chart::Sphere],
            &res,
            N,
            samples.iter().copied(),
            &pdf,
        ));
    }
    reports
}

fn run_all(configs: &[Config], seed: u32) {
    let reports: Vec<FitReport> = configs
        .par_iter()
        .enumerate()
        .flat_map_iter(|(i, c)| run(c, seed.wrapping_mul(7919).wrapping_add(i as u32)))
        .collect();
    assert_all_pass(&reports, 0.01);
}

fn colour() -> Vec3 {
    Vec3::new(0.8, 0.5, 0.3)
}

#[test]
fn chi2_diffuse_alone() {
    // k_s = 0, t = 0, m = 0: only the diffuse lobe has weight (and probability).
    let configs: Vec<Config> = THETA
        .iter()
        .map(|&th| {
            config(
                "diffuse",
                BsdfParams::new(colour(), 0.5, 0.0, 0.0, 1.5, 0.0),
                0.0,
                th,
            )
        })
        .collect();
    run_all(&configs, 11);
}

#[test]
fn chi2_specular_alone() {
    // A white metal: diffuse weight 0, no transmission.
    let mut configs = Vec::new();
    for &r in R.iter().chain(&[0.035]) {
        for &th in &THETA {
            let p = BsdfParams::new(Vec3::ONE, r, 1.0, 0.0, 1.5, 1.0);
            configs.push(config("specular", p, 0.0, th));
        }
    }
    run_all(&configs, 12);
}

#[test]
fn chi2_transmission_alone() {
    // t = 1 with k_s = 0: only the thin transmission lobe.
    let mut configs = Vec::new();
    for &r in R.iter().chain(&[0.035]) {
        for &eta in &ETA {
            for &th in &THETA {
                let p = BsdfParams::new(Vec3::ONE, r, 0.0, 1.0, eta, 0.0);
                configs.push(config("transmission", p, 0.0, th));
            }
        }
    }
    run_all(&configs, 13);
}

#[test]
fn chi2_mixture() {
    let mut configs = Vec::new();
    for &r in &R {
        for &th in &THETA {
            for (m, t) in [(0.0, 0.0), (1.0, 0.0), (0.0, 0.5), (0.0, 1.0)] {
                // eta does not change a metal's lobes.
                let etas: &[f32] = if m > 0.0 { &[1.5] } else { &ETA };
                for &eta in etas {
                    let p = BsdfParams::new(colour(), r, m, t, eta, 1.0);
                    configs.push(config("mixture", p, 0.0, th));
                }
            }
        }
    }
    run_all(&configs, 14);
}

#[test]
fn chi2_mixture_with_lobe_floor() {
    // The first-hit floor: every lobe sampled even where its weight is 0 (diffuse on a metal,
    // specular with k_s = 0, transmission of a pane whose diffuse dominates).
    let mut configs = Vec::new();
    for &r in &[0.0, 0.05, 0.2, 0.5, 1.0] {
        for &th in &THETA {
            for (m, t, ks) in [
                (1.0, 0.0, 1.0),
                (0.0, 1.0, 1.0),
                (0.0, 0.0, 0.0),
                (0.0, 0.3, 0.0),
            ] {
                let p = BsdfParams::new(colour(), r, m, t, 1.5, ks);
                configs.push(config("floor", p, 0.1, th));
            }
        }
    }
    run_all(&configs, 15);
}

/// The pdf integrates to the probability that `sample` returns a non-delta direction: 1 for a
/// diffuse surface, less where a microfacet reflection can leave the hemisphere or a delta lobe
/// takes its share.
#[test]
fn pdf_integrates_to_the_sampled_fraction() {
    let n = 200_000;
    let mut configs = Vec::new();
    for &r in &[0.0, 0.1, 0.5, 1.0] {
        for &th in &[0.0, 60.0, 89.0] {
            for (m, t) in [(0.0, 0.0), (1.0, 0.0), (0.0, 0.5)] {
                let p = BsdfParams::new(colour(), r, m, t, 1.5, 1.0);
                configs.push(config("norm", p, 0.0, th));
            }
        }
    }
    let failures: Vec<String> = configs
        .par_iter()
        .enumerate()
        .filter_map(|(ci, c)| {
            let wo = wo_at(c.theta);
            let wo32 = wo.as_vec3();
            let pdf = |w: DVec3| c.bsdf.pdf(wo32, w.as_vec3()) as f64;
            let res = Resolution {
                u_bins: 32,
                v_bins: 64,
                gauss: 4,
                subdiv: 2,
            };
            let integral: f64 = half_charts(c, wo)
                .iter()
                .map(|ch| integrate_chart(ch, &res, &pdf).iter().sum::<f64>())
                .sum();
            let hits = (0..n)
                .filter(|&i| {
                    let mut s = Sampler::new(21, ci as u32, i as u32);
                    let u_lobe = s.next_1d();
                    c.bsdf
                        .sample(wo32, u_lobe, s.next_2d())
                        .is_some_and(|s| !s.delta)
                })
                .count();
            let frac = hits as f64 / n as f64;
            let sigma = (frac * (1.0 - frac) / n as f64).sqrt();
            let ok = (integral - frac).abs() <= 4.0 * sigma + 2e-3;
            // A diffuse-only mixture at normal incidence loses nothing.
            let exact = c.bsdf.params.metallic == 0.0
                && c.bsdf.params.transparency == 0.0
                && c.bsdf.is_smooth();
            let want = c.bsdf.lobe_probabilities(wo32).diffuse as f64;
            let ok = ok && (!exact || (integral - want).abs() < 2e-3);
            (!ok).then(|| {
                format!(
                    "{}: integral {integral:.5} sampled fraction {frac:.5} +- {sigma:.5}",
                    c.name
                )
            })
        })
        .collect();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

fn rel_close(a: f32, b: f32, tol: f32) -> bool {
    (a - b).abs() <= tol * a.abs().max(b.abs()).max(1e-6)
}

/// Every sample carries pdf = pdf(wo, wi), kernel weights = eval_kernels |cos| / pdf and
/// weight = combine(kernel weights) = eval |cos| / pdf; delta samples carry the lobe
/// probability and evaluate to zero.
#[test]
fn sample_agrees_with_eval_and_pdf() {
    let mut count = 0;
    for (ci, &r) in [0.0, 0.03, 0.1, 0.4, 1.0].iter().enumerate() {
        for (m, t, ks) in [
            (0.0, 0.0, 1.0),
            (1.0, 0.0, 1.0),
            (0.0, 0.5, 0.7),
            (0.0, 1.0, 1.0),
        ] {
            for floor in [0.0, 0.1] {
                for &th in &THETA {
                    let p = BsdfParams::new(colour(), r, m, t, 1.5, ks);
                    let bsdf = Bsdf::new(&p).with_lobe_floor(floor);
                    let wo = wo_at(th).as_vec3();
                    let probs = bsdf.lobe_probabilities(wo);
                    for i in 0..2000 {
                        let mut s = Sampler::new(31, ci as u32, i);
                        let u_lobe = s.next_1d();
                        let Some(smp) = bsdf.sample(wo, u_lobe, s.next_2d()) else {
                            continue;
                        };
                        count += 1;
                        let ctx = format!("r={r} m={m} t={t} floor={floor} theta={th} {smp:?}");
                        assert!((smp.wi.length() - 1.0).abs() < 1e-4, "{ctx}");
                        let combined = bsdf.combine(&smp.kernel_weights);
                        assert!(
                            (combined - smp.weight).abs().max_element()
                                <= 1e-5 * combined.max_element().max(1.0),
                            "{ctx}"
                        );
                        if smp.delta {
                            assert!(bsdf.is_smooth() && smp.lobe != Lobe::Diffuse, "{ctx}");
                            let want = if smp.lobe == Lobe::Specular {
                                probs.specular
                            } else {
                                probs.transmission
                            };
                            assert_eq!(smp.pdf, want, "{ctx}");
                            // Delta lobes never evaluate; only the diffuse kernel remains.
                            let k = bsdf.eval_kernels(wo, smp.wi);
                            assert_eq!((k.s1, k.s2, k.q), (0.0, 0.0, 0.0), "{ctx}");
                            continue;
                        }
                        let pdf = bsdf.pdf(wo, smp.wi);
                        assert!(rel_close(smp.pdf, pdf, 1e-5), "{ctx} pdf {pdf}");
                        let k = bsdf.eval_kernels(wo, smp.wi);
                        let c = smp.wi.z.abs() / pdf;
                        let kw = smp.kernel_weights;
                        for (a, b) in [
                            (kw.diffuse, k.diffuse * c),
                            (kw.s1, k.s1 * c),
                            (kw.s2, k.s2 * c),
                            (kw.q, k.q * c),
                        ] {
                            assert!(rel_close(a, b, 1e-4), "{ctx}: {a} vs {b}");
                        }
                        let w = bsdf.eval(wo, smp.wi) * c;
                        assert!(
                            (w - smp.weight).abs().max_element()
                                <= 1e-4 * w.max_element().max(1e-6),
                            "{ctx}"
                        );
                        // The side of wi matches the lobe.
                        match smp.lobe {
                            Lobe::Transmission => assert!(smp.wi.z < 0.0, "{ctx}"),
                            _ => assert!(smp.wi.z > 0.0, "{ctx}"),
                        }
                    }
                }
            }
        }
    }
    assert!(count > 100_000, "{count}");
}
