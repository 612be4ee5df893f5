//! The chi-square machinery itself (known values, power to reject) and the GGX visible-normal
//! sampler tested in half-vector space, down to the narrowest widths the BSDF uses.

#[path = "common/chi2.rs"]
mod chi2;

use chi2::{Chart, HalfMode, Resolution, assert_all_pass, chi2_sf, fit, ln_gamma};
use epbr::bsdf::ggx;
use epbr::math::sampler::Sampler;
use epbr::math::warp::square_to_uniform_sphere;
use glam::{DVec3, Vec3};
use rayon::prelude::*;

fn to_f32(w: DVec3) -> Vec3 {
    w.as_vec3()
}

fn wo_at(theta_deg: f64) -> DVec3 {
    let t = theta_deg.to_radians();
    // A non-zero azimuth so that no symmetry of the sampler hides an error.
    let phi = 0.7f64;
    DVec3::new(t.sin() * phi.cos(), t.sin() * phi.sin(), t.cos())
}

#[test]
fn chi2_distribution_known_values() {
    // 95% quantiles of chi-square with 1, 10 and 100 degrees of freedom.
    assert!((chi2_sf(3.841_458_820_694_124, 1) - 0.05).abs() < 1e-9);
    assert!((chi2_sf(18.307_038_053_275_146, 10) - 0.05).abs() < 1e-9);
    assert!((chi2_sf(124.342_113_404_004_07, 100) - 0.05).abs() < 1e-9);
    // 2 dof: survival function exp(-x/2).
    for x in [0.1, 1.0, 5.0, 40.0] {
        assert!((chi2_sf(x, 2) - (-0.5 * x).exp()).abs() < 1e-12, "{x}");
    }
    assert_eq!(chi2_sf(0.0, 7), 1.0);
    assert!((ln_gamma(5.0) - 24f64.ln()).abs() < 1e-12);
    assert!((ln_gamma(0.5) - std::f64::consts::PI.sqrt().ln()).abs() < 1e-12);
}

/// The test must reject a density that is off by a few percent: otherwise passing means little.
#[test]
fn chi2_rejects_a_wrong_density_and_accepts_the_right_one() {
    let n = 200_000;
    let res = Resolution::default();
    let draw = |i: usize| {
        let mut s = Sampler::new(1, 0, i as u32);
        Some(square_to_uniform_sphere(s.next_2d()).as_dvec3())
    };
    let uniform = |_: DVec3| 0.25 / std::f64::consts::PI;
    let tilted = |w: DVec3| (1.0 + 0.05 * w.z) * 0.25 / std::f64::consts::PI;
    let good = fit(
        "uniform",
        &[Chart::Sphere],
        &res,
        n,
        (0..n).map(draw),
        &uniform,
    );
    let bad = fit(
        "tilted",
        &[Chart::Sphere],
        &res,
        n,
        (0..n).map(draw),
        &tilted,
    );
    assert!(good.chi2.p_value > 1e-3, "{}", good.dump());
    assert!(bad.chi2.p_value < 1e-6, "{}", bad.dump());

    // Half-vector space: a 5% error in the GGX width must be detected at a narrow width.
    let wo = wo_at(60.0);
    let alpha = 0.01;
    let chart = Chart::HalfVector {
        wo,
        alpha,
        mode: HalfMode::Identity,
    };
    let draw = |i: usize| {
        let mut s = Sampler::new(2, 0, i as u32);
        Some(ggx::sample_vndf(alpha as f32, to_f32(wo), s.next_2d()).as_dvec3())
    };
    let wrong = |h: DVec3| ggx::pdf_vndf(1.05 * alpha as f32, to_f32(wo), to_f32(h)) as f64;
    let bad = fit(
        "vndf wrong alpha",
        &[chart],
        &res,
        n,
        (0..n).map(draw),
        &wrong,
    );
    assert!(bad.chi2.p_value < 1e-6, "{}", bad.dump());
}

/// Heitz's sampler against its claimed density, in half-vector space, for widths from the
/// thin-glass minimum 1e-4 up to 1.5 (alpha_t exceeds 1 for eta > 2) and grazing views.
#[test]
fn vndf_sampling_matches_its_density() {
    let n = 100_000;
    let res = Resolution::default();
    let mut configs = Vec::new();
    for alpha in [1e-4, 1e-3, 2.5e-3, 0.01, 0.04, 0.12, 0.25, 0.5, 1.0, 1.5] {
        for theta in [0.0, 30.0, 60.0, 80.0, 85.0, 89.0, 89.9] {
            configs.push((alpha, theta));
        }
    }
    let reports: Vec<_> = configs
        .par_iter()
        .enumerate()
        .map(|(ci, &(alpha, theta))| {
            let wo = wo_at(theta);
            let chart = Chart::HalfVector {
                wo,
                alpha,
                mode: HalfMode::Identity,
            };
            let draw = |i: usize| {
                let mut s = Sampler::new(3, ci as u32, i as u32);
                Some(ggx::sample_vndf(alpha as f32, to_f32(wo), s.next_2d()).as_dvec3())
            };
            let pdf = |h: DVec3| ggx::pdf_vndf(alpha as f32, to_f32(wo), to_f32(h)) as f64;
            let name = format!("vndf alpha={alpha} theta_o={theta}");
            fit(&name, &[chart], &res, n, (0..n).map(draw), &pdf)
        })
        .collect();
    assert_all_pass(&reports, 0.01);
}
