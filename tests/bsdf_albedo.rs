//! Directional albedo `rho(wo) = integral of f |cos| dwi`: the diffuse lobe alone equals a,
//! every glossy lobe alone stays <= 1, a smooth glass pane returns exactly F + (1 - F) = 1,
//! delta lobes carry their documented weights, and the worst albedo of the full (not energy
//! conserving) mixture is measured and reported.

#[path = "common/chi2.rs"]
mod chi2;

use chi2::{Chart, Resolution, integrate_chart};
use epbr::bsdf::{Bsdf, BsdfParams, Lobe};
use epbr::math::sampler::Sampler;
use glam::{DVec3, Vec2, Vec3};
use rayon::prelude::*;

fn wo_at(theta_deg: f64) -> Vec3 {
    let t = theta_deg.to_radians();
    let phi = 1.1f64;
    DVec3::new(t.sin() * phi.cos(), t.sin() * phi.sin(), t.cos()).as_vec3()
}

/// Importance-sampled albedo per channel (lost samples count as zero) and the standard error
/// of its largest channel.
fn albedo(bsdf: &Bsdf, wo: Vec3, n: usize, seed: u32) -> (Vec3, f64) {
    let (mut sum, mut sum2) = (DVec3::ZERO, 0.0f64);
    for i in 0..n {
        let mut s = Sampler::new(seed, 0, i as u32);
        let u_lobe = s.next_1d();
        if let Some(smp) = bsdf.sample(wo, u_lobe, s.next_2d()) {
            let w = smp.weight.as_dvec3();
            sum += w;
            sum2 += w.max_element() * w.max_element();
        }
    }
    let mean = sum / n as f64;
    let var = (sum2 / n as f64 - mean.max_element().powi(2)).max(0.0);
    (mean.as_vec3(), (var / n as f64).sqrt())
}

/// Albedo by quadrature of eval |cos| over the sphere (independent of sampling), one channel.
fn albedo_quadrature(bsdf: &Bsdf, wo: Vec3, channel: usize) -> f64 {
    let res = Resolution {
        u_bins: 32,
        v_bins: 32,
        gauss: 4,
        subdiv: 2,
    };
    let f = |w: DVec3| {
        let wi = w.as_vec3();
        (bsdf.eval(wo, wi)[channel] * wi.z.abs()) as f64
    };
    integrate_chart(&Chart::Sphere, &res, &f).iter().sum()
}

const THETA: [f64; 7] = [0.0, 30.0, 60.0, 75.0, 85.0, 89.0, 89.9];

#[test]
fn diffuse_alone_equals_albedo() {
    let a = Vec3::new(0.8, 0.5, 0.2);
    let bsdf = Bsdf::new(&BsdfParams::new(a, 0.6, 0.0, 0.0, 1.5, 0.0));
    for (k, &th) in THETA.iter().enumerate() {
        let wo = wo_at(th);
        let (mc, _) = albedo(&bsdf, wo, 20_000, k as u32);
        assert!((mc - a).abs().max_element() < 1e-3, "theta {th}: {mc}");
        for c in 0..3 {
            let q = albedo_quadrature(&bsdf, wo, c);
            assert!(
                (q - a[c] as f64).abs() < 2e-3,
                "theta {th} channel {c}: {q}"
            );
        }
    }
}

/// Each glossy lobe alone, with its Fresnel factor at its largest (white metal: F = 1;
/// glass with eta = 1: 1 - F = 1 - (1-c)^5... at most 1), stays <= 1 up to noise.
#[test]
fn glossy_lobes_alone_are_at_most_one() {
    let mut configs = Vec::new();
    for &r in &[0.035, 0.05, 0.1, 0.2, 0.35, 0.5, 0.75, 1.0] {
        for &th in &THETA {
            configs.push((
                "specular (white metal)",
                BsdfParams::new(Vec3::ONE, r, 1.0, 0.0, 1.5, 1.0),
                th,
            ));
            for eta in [1.0, 1.5, 2.0] {
                configs.push((
                    "transmission (t=1, k_s=0)",
                    BsdfParams::new(Vec3::ONE, r, 0.0, 1.0, eta, 0.0),
                    th,
                ));
            }
        }
    }
    let results: Vec<(String, f32, f64)> = configs
        .par_iter()
        .enumerate()
        .map(|(i, (what, p, th))| {
            let bsdf = Bsdf::new(p);
            let (mean, se) = albedo(&bsdf, wo_at(*th), 40_000, 100 + i as u32);
            let name = format!("{what} r={} eta={} theta_o={th}", p.roughness, p.ior);
            (name, mean.max_element(), se)
        })
        .collect();
    let worst = results
        .iter()
        .max_by(|a, b| a.1.partial_cmp(&b.1).unwrap())
        .unwrap();
    println!(
        "worst single-lobe albedo: {:.4} +- {:.4} ({})",
        worst.1, worst.2, worst.0
    );
    let over: Vec<_> = results
        .iter()
        .filter(|r| r.1 as f64 > 1.0 + 4.0 * r.2 + 1e-3)
        .collect();
    assert!(
        over.is_empty(),
        "lobes reflecting more than they receive: {over:#?}"
    );
    // The metal lobe at normal incidence is close to 1 (the Schlick G loses little there).
    let normal = results
        .iter()
        .find(|r| {
            r.0.starts_with("specular") && r.0.contains("r=0.2 ") && r.0.ends_with("theta_o=0")
        })
        .unwrap();
    assert!(normal.1 > 0.95, "{normal:?}");
}

/// A smooth pane with t = 1 in a white environment: F + (1 - F) = 1 exactly.
#[test]
fn smooth_glass_pane_is_exactly_one() {
    for eta in [1.2, 1.5, 2.0] {
        let bsdf = Bsdf::new(&BsdfParams::new(Vec3::ONE, 0.0, 0.0, 1.0, eta, 1.0));
        assert!(bsdf.is_smooth());
        for &th in &THETA {
            let wo = wo_at(th);
            let p = bsdf.lobe_probabilities(wo);
            assert_eq!(p.diffuse, 0.0);
            // Enumerate the two delta lobes: sum of probability x weight.
            let refl = bsdf.sample(wo, 0.0, Vec2::splat(0.5)).unwrap();
            let tran = bsdf.sample(wo, 0.999_999, Vec2::splat(0.5)).unwrap();
            assert_eq!((refl.lobe, tran.lobe), (Lobe::Specular, Lobe::Transmission));
            let total = refl.pdf * refl.weight + tran.pdf * tran.weight;
            assert!(
                (total - Vec3::ONE).abs().max_element() < 1e-5,
                "eta {eta} theta {th}: {total}"
            );
            // And by sampling, as a renderer would.
            let (mc, _) = albedo(&bsdf, wo, 20_000, 7);
            let sigma = 0.02; // weights are F/p and (1-F)/p, their spread is bounded
            assert!(
                (mc - Vec3::ONE).abs().max_element() < sigma,
                "eta {eta} theta {th}: {mc}"
            );
        }
    }
}

fn schlick(f0: Vec3, c: f32) -> Vec3 {
    f0 + (Vec3::ONE - f0) * (1.0 - c).powi(5)
}

/// The delta lobes by their weights: mirror k_s F(cos_o), straight through t (1 - F(cos_o)).
#[test]
fn delta_lobe_weights() {
    let a = Vec3::new(0.9, 0.6, 0.3);
    let cases = [
        ("dielectric", BsdfParams::new(a, 0.0, 0.0, 0.0, 1.5, 1.0)),
        (
            "dielectric k_s=0.4",
            BsdfParams::new(a, 0.02, 0.0, 0.0, 1.33, 0.4),
        ),
        ("metal", BsdfParams::new(a, 0.0, 1.0, 0.0, 1.5, 0.2)),
        ("pane t=0.5", BsdfParams::new(a, 0.0, 0.0, 0.5, 1.5, 0.6)),
        ("glass eta=2", BsdfParams::new(a, 0.03, 0.0, 1.0, 2.0, 1.0)),
    ];
    for (name, p) in cases {
        let bsdf = Bsdf::new(&p);
        assert!(bsdf.is_smooth(), "{name}");
        let eta_f0 = ((p.ior - 1.0) / (p.ior + 1.0)).powi(2);
        let f0 = Vec3::splat(eta_f0).lerp(p.albedo, p.metallic);
        let ks = p.specular + (1.0 - p.specular) * p.metallic;
        for &th in &THETA {
            let wo = wo_at(th);
            let f = schlick(f0, wo.z);
            let mut seen = [false; 3];
            for i in 0..200 {
                let u_lobe = (i as f32 + 0.5) / 200.0;
                let Some(s) = bsdf.sample(wo, u_lobe, Vec2::new(0.3, 0.7)) else {
                    continue;
                };
                let ctx = format!("{name} theta {th}: {s:?}");
                match s.lobe {
                    Lobe::Diffuse => {
                        seen[0] = true;
                        assert!(!s.delta, "{ctx}");
                    }
                    Lobe::Specular => {
                        seen[1] = true;
                        assert!(s.delta, "{ctx}");
                        assert!(
                            (s.wi - Vec3::new(-wo.x, -wo.y, wo.z)).length() < 1e-6,
                            "{ctx}"
                        );
                        assert!(
                            (s.weight * s.pdf - ks * f).abs().max_element() < 1e-5,
                            "{ctx}"
                        );
                    }
                    Lobe::Transmission => {
                        seen[2] = true;
                        assert!(s.delta, "{ctx}");
                        assert_eq!(s.wi, -wo, "{ctx}");
                        let want = p.transparency * (Vec3::ONE - f);
                        assert!(
                            (s.weight * s.pdf - want).abs().max_element() < 1e-5,
                            "{ctx}"
                        );
                        let tr = bsdf.smooth_transmittance(wo.z).unwrap();
                        assert!((tr - want).abs().max_element() < 1e-6, "{ctx}");
                        assert!(
                            (bsdf.smooth_transmittance(-wo.z).unwrap() - tr)
                                .abs()
                                .max_element()
                                < 1e-7
                        );
                        assert_eq!(bsdf.transmission_probability(wo), s.pdf, "{ctx}");
                    }
                }
            }
            assert_eq!(
                seen[0],
                p.transparency < 1.0 && p.metallic < 1.0,
                "{name} {seen:?}"
            );
            assert!(seen[1], "{name}: mirror never sampled");
            assert_eq!(seen[2], p.transparency > 0.0, "{name} {seen:?}");
        }
        if p.transparency == 0.0 {
            assert_eq!(bsdf.smooth_transmittance(0.5), None, "{name}");
            assert_eq!(bsdf.transmission_probability(wo_at(30.0)), 0.0, "{name}");
        }
    }
    // Rough glass blocks shadow rays and has no delta transmission lobe.
    let rough = Bsdf::new(&BsdfParams::new(a, 0.3, 0.0, 1.0, 1.5, 1.0));
    assert_eq!(rough.smooth_transmittance(0.5), None);
    assert_eq!(rough.transmission_probability(wo_at(30.0)), 0.0);
}

/// Just above the smooth threshold the rough lobes carry almost the delta weights (away from
/// grazing, where G differs from 1).
#[test]
fn delta_limit_is_continuous() {
    let a = Vec3::new(0.9, 0.6, 0.3);
    for (m, t, ks) in [(1.0, 0.0, 1.0), (0.0, 1.0, 0.0), (0.0, 1.0, 1.0)] {
        let smooth = Bsdf::new(&BsdfParams::new(a, 0.03, m, t, 1.5, ks));
        let rough = Bsdf::new(&BsdfParams::new(a, 0.0325, m, t, 1.5, ks));
        assert!(smooth.is_smooth() && !rough.is_smooth());
        for th in [0.0, 30.0, 60.0] {
            let wo = wo_at(th);
            // Sum of probability x weight over the distinct delta lobes.
            let mut delta = Vec3::ZERO;
            let mut lobes = Vec::new();
            for u_lobe in [0.0, 0.999_999] {
                let s = smooth.sample(wo, u_lobe, Vec2::splat(0.5)).unwrap();
                if !lobes.contains(&s.lobe) {
                    lobes.push(s.lobe);
                    delta += s.weight * s.pdf;
                }
            }
            let (mc, se) = albedo(&rough, wo, 50_000, 3);
            let rel = (mc - delta).abs().max_element() / delta.max_element();
            assert!(
                rel < 0.01 + 4.0 * se as f32,
                "m={m} t={t} theta {th}: rough {mc} delta {delta}"
            );
        }
    }
}

/// The full mixture of the paper is not energy conserving (f_d is not reduced by 1 - F):
/// measure its worst directional albedo for a white dielectric (the spec quotes 1.57 at
/// 89 degrees, r = 0.1, from an independent implementation) and over the whole grid.
#[test]
fn worst_mixture_albedo() {
    let thetas = [0.0, 45.0, 60.0, 70.0, 80.0, 85.0, 87.0, 88.0, 89.0, 89.5];
    let rs = [0.0, 0.035, 0.05, 0.1, 0.15, 0.2, 0.3, 0.5, 0.75, 1.0];
    let mut configs = Vec::new();
    for &r in &rs {
        for &th in &thetas {
            for eta in [1.2, 1.5, 2.0] {
                for (m, t) in [(0.0, 0.0), (0.0, 0.5), (0.0, 1.0), (1.0, 0.0)] {
                    configs.push((BsdfParams::new(Vec3::ONE, r, m, t, eta, 1.0), th));
                }
            }
        }
    }
    let results: Vec<(BsdfParams, f64, f32, f64)> = configs
        .par_iter()
        .enumerate()
        .map(|(i, &(p, th))| {
            let (mean, se) = albedo(&Bsdf::new(&p), wo_at(th), 40_000, 500 + i as u32);
            (p, th, mean.max_element(), se)
        })
        .collect();
    let white = |r: &&(BsdfParams, f64, f32, f64)| r.0.metallic == 0.0 && r.0.transparency == 0.0;
    let by_albedo = |a: &&(BsdfParams, f64, f32, f64), b: &&(BsdfParams, f64, f32, f64)| {
        a.2.partial_cmp(&b.2).unwrap()
    };
    let worst_white = results.iter().filter(white).max_by(by_albedo).unwrap();
    let worst_all = results.iter().max_by(by_albedo).unwrap();
    println!("white dielectric (eta 1.5) albedo, rows r, columns theta_o {thetas:?}");
    for &r in &rs {
        let row: Vec<String> = results
            .iter()
            .filter(|x| white(x) && x.0.roughness == r && x.0.ior == 1.5)
            .map(|x| format!("{:.3}", x.2))
            .collect();
        println!("  r={r:<5} {}", row.join(" "));
    }
    let show = |x: &(BsdfParams, f64, f32, f64)| {
        format!(
            "{:.4} +- {:.4} at theta_o={} r={} eta={} m={} t={}",
            x.2, x.3, x.1, x.0.roughness, x.0.ior, x.0.metallic, x.0.transparency
        )
    };
    println!("worst white dielectric albedo: {}", show(worst_white));
    println!("worst albedo over the grid:    {}", show(worst_all));
    for (m, t) in [(0.0, 0.5), (0.0, 1.0), (1.0, 0.0)] {
        let worst = results
            .iter()
            .filter(|x| x.0.metallic == m && x.0.transparency == t)
            .max_by(by_albedo)
            .unwrap();
        println!("worst with m={m} t={t}: {}", show(worst));
    }
    let at_quoted = results
        .iter()
        .find(|x| white(x) && x.0.roughness == 0.1 && x.0.ior == 1.5 && x.1 == 89.0)
        .unwrap();
    println!(
        "white dielectric at 89 deg, r=0.1, eta=1.5: {}",
        show(at_quoted)
    );
    // The model as printed gains energy at grazing angles, but boundedly; transparent and
    // metallic configurations must not (their lobes are each <= 1 and do not overlap much).
    assert!(
        worst_white.2 > 1.2 && worst_white.2 < 2.0,
        "{}",
        show(worst_white)
    );
    // Agreement with the independent implementation quoted by the spec.
    assert!((at_quoted.2 - 1.57).abs() < 0.03, "{}", show(at_quoted));
    for x in results.iter().filter(|x| !white(x)) {
        let limit = 1.0 + 4.0 * x.3 as f32 + 2e-3 + if x.0.transparency == 0.5 { 0.6 } else { 0.0 };
        assert!(x.2 <= limit, "{}", show(x));
    }
}
