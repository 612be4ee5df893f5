//! The split-sum table DFG1/DFG2 against brute-force quadrature of the project's own S1/S2
//! kernels (`bsdf::specular::kernels`) on a fine (theta, phi) grid: no sampling routine is
//! shared with the table, whose entries use visible-normal sampling.

use epbr::bsdf::{roughness_to_alpha, specular};
use epbr::compose::dfg::{Dfg, N_COS, N_R, integrate};
use glam::Vec3;
use std::f64::consts::PI;

/// ∫ s_k(wo, wi) cos_i dwi by the midpoint rule on `nt` x `np` cells of the upper hemisphere
/// (phi in [0, pi], doubled: wo lies in the xz-plane, so the integrand is symmetric).
fn quadrature(cos_o: f32, r: f32, nt: usize, np: usize) -> (f64, f64) {
    let alpha = roughness_to_alpha(r);
    let wo = Vec3::new((1.0 - cos_o * cos_o).max(0.0).sqrt(), 0.0, cos_o);
    let (dt, dp) = (0.5 * PI / nt as f64, PI / np as f64);
    let (mut a, mut b) = (0.0f64, 0.0f64);
    for i in 0..nt {
        let t = (i as f64 + 0.5) * dt;
        let (st, ct) = t.sin_cos();
        for j in 0..np {
            let p = (j as f64 + 0.5) * dp;
            let wi = Vec3::new((st * p.cos()) as f32, (st * p.sin()) as f32, ct as f32);
            let (s1, s2) = specular::kernels(alpha, wo, wi);
            let w = ct * st * dt * dp * 2.0;
            a += s1 as f64 * w;
            b += s2 as f64 * w;
        }
    }
    (a, b)
}

#[test]
fn table_nodes_agree_with_quadrature() {
    let dfg = Dfg::shared();
    let mut worst = 0.0f64;
    // Nodes from moderately glossy to fully rough, grazing to normal view.
    for j in [6usize, 10, 16, 24, N_R - 1] {
        for i in [2usize, 6, 12, 20, N_COS - 1] {
            let (c, r) = (i as f32 / (N_COS - 1) as f32, j as f32 / (N_R - 1) as f32);
            let (q1, q2) = quadrature(c, r, 1500, 1500);
            let (t1, t2) = dfg.node(i, j);
            let e = (t1 as f64 - q1).abs().max((t2 as f64 - q2).abs());
            eprintln!(
                "cos {c:.3} r {r:.3}: table ({t1:.5}, {t2:.5}) quadrature ({q1:.5}, {q2:.5})"
            );
            worst = worst.max(e);
            assert!(
                e < 2e-3,
                "cos {c} r {r}: table ({t1}, {t2}) vs quadrature ({q1}, {q2})"
            );
        }
    }
    eprintln!("worst node error {worst:.2e}");
}

#[test]
fn bilinear_lookups_between_nodes_agree_with_quadrature() {
    let dfg = Dfg::shared();
    for (c, r) in [(0.37f32, 0.41f32), (0.83, 0.66), (0.15, 0.9), (0.6, 0.27)] {
        let (q1, q2) = quadrature(c, r, 1500, 1500);
        let (t1, t2) = dfg.lookup(c, r);
        let e = (t1 as f64 - q1).abs().max((t2 as f64 - q2).abs());
        eprintln!("cos {c} r {r}: lookup ({t1:.5}, {t2:.5}) quadrature ({q1:.5}, {q2:.5})");
        assert!(
            e < 5e-3,
            "cos {c} r {r}: lookup ({t1}, {t2}) vs ({q1}, {q2})"
        );
    }
}

/// The smooth limit is the mirror's Fresnel split; each lobe reflects at most what arrives.
#[test]
fn smooth_limit_and_energy() {
    let dfg = Dfg::shared();
    for i in 0..N_COS {
        let c = (i as f32 / (N_COS - 1) as f32).max(1e-3);
        let w = (1.0 - c).powi(5);
        let (a, b) = dfg.node(i, 0);
        assert!(
            (a - (1.0 - w)).abs() < 1e-6 && (b - w).abs() < 1e-6,
            "r = 0, cos {c}"
        );
        for j in 0..N_R {
            let (a, b) = dfg.node(i, j);
            assert!(
                a >= 0.0 && b >= 0.0 && a + b <= 1.0 + 1e-3,
                "({i}, {j}): {a} + {b}"
            );
        }
    }
    // More samples change the entries by little: the estimator has converged.
    for (c, r) in [(0.5f32, 0.5f32), (0.1, 0.8), (0.9, 0.2)] {
        let (a, b) = integrate(c, r, epbr::compose::dfg::SAMPLES);
        let (a2, b2) = integrate(c, r, 16 * epbr::compose::dfg::SAMPLES);
        assert!(
            (a - a2).abs() < 5e-4 && (b - b2).abs() < 5e-4,
            "cos {c} r {r}"
        );
    }
}
