//! Special cases and conventions of the ePBR BSDF: parameter rules, known kernel values,
//! the dielectric / metal / glass special cases, reciprocity per lobe, the lobe floor and the
//! behaviour on invalid input.

use epbr::bsdf::{Bsdf, BsdfParams, Kernels, alpha_t, roughness_to_alpha};
use epbr::math::sampler::Sampler;
use glam::{Vec2, Vec3};
use std::f32::consts::{FRAC_1_PI, PI};

fn dir(theta_deg: f32, phi: f32) -> Vec3 {
    let t = theta_deg.to_radians();
    Vec3::new(t.sin() * phi.cos(), t.sin() * phi.sin(), t.cos())
}

fn close(a: f32, b: f32, rel: f32) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()).max(1e-12)
}

#[test]
fn parameter_rules() {
    // t > 0 forces m = 0; clamping; invalid ior falls back to 1.5.
    let p = BsdfParams::new(Vec3::new(2.0, -1.0, f32::NAN), 1.5, 1.0, 0.2, 0.5, 3.0);
    assert_eq!(p.albedo, Vec3::new(1.0, 0.0, 0.0));
    assert_eq!(
        (p.roughness, p.metallic, p.transparency, p.ior, p.specular),
        (1.0, 0.0, 0.2, 1.5, 1.0)
    );
    assert_eq!(roughness_to_alpha(0.5), 0.25);
    assert!((alpha_t(0.25, 1.5) - 0.25 * (0.65 * 1.5 - 0.35)).abs() < 1e-7);
    assert_eq!(alpha_t(0.0, 1.5), 1e-4);
    // The smooth threshold is on alpha: 1e-3, i.e. r ~ 0.0316.
    assert!(Bsdf::new(&BsdfParams::new(Vec3::ONE, 0.031, 0.0, 0.0, 1.5, 1.0)).is_smooth());
    assert!(!Bsdf::new(&BsdfParams::new(Vec3::ONE, 0.032, 0.0, 0.0, 1.5, 1.0)).is_smooth());
}

#[test]
fn kernel_known_values() {
    // Normal incidence, wi = wo = n: h = n, D = 1/(pi alpha^2), G = 1, c = 1.
    for r in [0.2f32, 0.5, 1.0] {
        let a = r * r;
        let bsdf = Bsdf::new(&BsdfParams::new(Vec3::ONE, r, 0.0, 1.0, 1.5, 1.0));
        let k = bsdf.eval_kernels(Vec3::Z, Vec3::Z);
        assert!(close(k.s1, 1.0 / (4.0 * PI * a * a), 1e-5), "{k:?}");
        assert_eq!(k.s2, 0.0);
        assert!(close(k.diffuse, FRAC_1_PI, 1e-7));
        assert_eq!(k.q, 0.0);
        // Straight through: D_t at h = n.
        let at = alpha_t(a, 1.5);
        let k = bsdf.eval_kernels(Vec3::Z, -Vec3::Z);
        assert!(close(k.q, 1.0 / (4.0 * PI * at * at), 1e-5), "{k:?}");
        assert_eq!((k.diffuse, k.s1, k.s2), (0.0, 0.0, 0.0));
    }
    // An off-specular pair against the formula written out.
    let (r, eta) = (0.6f32, 1.5f32);
    let a = r * r;
    let bsdf = Bsdf::new(&BsdfParams::new(Vec3::ONE, r, 0.0, 0.5, eta, 1.0));
    let (wo, wi) = (dir(40.0, 0.3), dir(70.0, 2.5));
    let h = (wo + wi).normalize();
    let d = a * a / (PI * (h.z * h.z * (a * a - 1.0) + 1.0).powi(2));
    let g1 = |c: f32| c / (c * (1.0 - a / 2.0) + a / 2.0);
    let c = wo.dot(h);
    let base = d * g1(wo.z) * g1(wi.z) / (4.0 * wo.z * wi.z);
    let k = bsdf.eval_kernels(wo, wi);
    assert!(close(k.s1, base * (1.0 - (1.0 - c).powi(5)), 1e-4), "{k:?}");
    assert!(close(k.s2, base * (1.0 - c).powi(5), 1e-4), "{k:?}");
    // The same pair mirrored below is the transmission kernel with alpha_t.
    let wt = Vec3::new(wi.x, wi.y, -wi.z);
    let at = alpha_t(a, eta);
    let dt = at * at / (PI * (h.z * h.z * (at * at - 1.0) + 1.0).powi(2));
    let g1t = |c: f32| c / (c * (1.0 - at / 2.0) + at / 2.0);
    let q = dt * g1t(wo.z) * g1t(wi.z) / (4.0 * wo.z * wi.z) * (1.0 - (1.0 - c).powi(5));
    assert!(close(bsdf.eval_kernels(wo, wt).q, q, 1e-4));
}

#[test]
fn special_cases() {
    let a = Vec3::new(0.9, 0.5, 0.1);
    let k = Kernels {
        diffuse: 0.3,
        s1: 2.0,
        s2: 0.5,
        q: 1.5,
    };
    // Dielectric: F0 = F0_eta, f = a diffuse + (F0 s1 + s2), no transmission.
    let d = Bsdf::new(&BsdfParams::new(a, 0.4, 0.0, 0.0, 1.5, 1.0));
    assert!((d.f0() - Vec3::splat(0.04)).abs().max_element() < 1e-6);
    let want = a * 0.3 + Vec3::splat(0.04 * 2.0 + 0.5);
    assert!((d.combine(&k) - want).abs().max_element() < 1e-6);
    // Metal: F0 = a, no diffuse, k_s ignored (effective weight 1).
    let m = Bsdf::new(&BsdfParams::new(a, 0.4, 1.0, 0.0, 1.5, 0.0));
    assert_eq!(m.f0(), a);
    assert!(
        (m.combine(&k) - (a * 2.0 + Vec3::splat(0.5)))
            .abs()
            .max_element()
            < 1e-6
    );
    let (wo, wi) = (dir(30.0, 0.0), dir(50.0, 2.0));
    assert!(
        m.eval_kernels(wo, wi).diffuse > 0.0,
        "the kernel stays (E is defined on metals)"
    );
    // Glass: m forced to 0, F0 = F0_eta, no diffuse, transmission t (1 - F0) q.
    let g = Bsdf::new(&BsdfParams::new(a, 0.4, 1.0, 1.0, 1.5, 1.0));
    assert_eq!(g.params.metallic, 0.0);
    assert!((g.f0() - Vec3::splat(0.04)).abs().max_element() < 1e-6);
    let want = Vec3::splat(0.04 * 2.0 + 0.5 + 0.96 * 1.5);
    assert!((g.combine(&k) - want).abs().max_element() < 1e-5);
    // k_s scales the specular reflection only.
    let s = Bsdf::new(&BsdfParams::new(a, 0.4, 0.0, 0.5, 1.5, 0.25));
    let want = 0.5 * a * 0.3 + 0.25 * Vec3::splat(0.04 * 2.0 + 0.5) + 0.5 * 0.96 * Vec3::splat(1.5);
    assert!((s.combine(&k) - want).abs().max_element() < 1e-5);
    // Q exists only where t > 0.
    assert_eq!(d.eval_kernels(wo, -wi).q, 0.0);
    assert!(s.eval_kernels(wo, -wi).q > 0.0);
}

/// f(wo, wi) = f(wi, wo) for reflection; for thin transmission the reverse path is
/// f(-wi, -wo) (the viewer on the other side, i.e. the mirrored argument).
#[test]
fn reciprocity_per_lobe() {
    let mut rng = Sampler::new(9, 0, 0);
    for &r in &[0.05f32, 0.2, 0.5, 1.0] {
        for &eta in &[1.2f32, 1.5, 2.0] {
            let bsdf = Bsdf::new(&BsdfParams::new(
                Vec3::new(0.7, 0.4, 0.2),
                r,
                0.0,
                0.5,
                eta,
                0.8,
            ));
            for _ in 0..500 {
                let a = epbr::math::warp::square_to_cosine_hemisphere(rng.next_2d());
                let b = epbr::math::warp::square_to_cosine_hemisphere(rng.next_2d());
                if a.z < 1e-3 || b.z < 1e-3 {
                    continue;
                }
                let (k1, k2) = (bsdf.eval_kernels(a, b), bsdf.eval_kernels(b, a));
                for (x, y) in [(k1.diffuse, k2.diffuse), (k1.s1, k2.s1), (k1.s2, k2.s2)] {
                    assert!(close(x, y, 2e-4), "r={r} {a} {b}: {k1:?} vs {k2:?}");
                }
                let bt = -b; // below the surface
                let (t1, t2) = (bsdf.eval_kernels(a, bt).q, bsdf.eval_kernels(-bt, -a).q);
                assert!(
                    t1 > 0.0 && close(t1, t2, 2e-4),
                    "r={r} {a} {bt}: {t1} vs {t2}"
                );
            }
        }
    }
}

#[test]
fn invalid_input_conventions() {
    let bsdf = Bsdf::new(&BsdfParams::new(Vec3::ONE, 0.5, 0.0, 0.5, 1.5, 1.0));
    let wi = dir(30.0, 1.0);
    for wo in [
        -Vec3::Z,
        Vec3::X,
        Vec3::new(0.0, 0.0, f32::NAN),
        dir(100.0, 0.2),
    ] {
        assert_eq!(bsdf.eval_kernels(wo, wi), Kernels::default(), "{wo}");
        assert_eq!(bsdf.eval(wo, wi), Vec3::ZERO);
        assert_eq!(bsdf.pdf(wo, wi), 0.0);
        assert!(bsdf.sample(wo, 0.5, Vec2::splat(0.3)).is_none());
    }
    let wo = dir(30.0, 0.0);
    // wi in the surface plane, or not finite: nothing.
    for wi in [Vec3::X, Vec3::splat(f32::INFINITY)] {
        assert_eq!(bsdf.eval_kernels(wo, wi), Kernels::default());
        assert_eq!(bsdf.pdf(wo, wi), 0.0);
    }
    // A sample never carries NaN, even at the horizon and at the corners of the square.
    for &th in &[0.0f32, 89.9, 89.999] {
        let wo = dir(th, 0.4);
        for u in [
            Vec2::ZERO,
            Vec2::new(0.999_999, 0.0),
            Vec2::splat(0.999_999),
            Vec2::new(0.0, 0.5),
        ] {
            for u_lobe in [0.0, 0.5, 0.999_999] {
                if let Some(s) = bsdf.sample(wo, u_lobe, u) {
                    assert!(
                        s.weight.is_finite() && s.pdf > 0.0 && s.wi.is_finite(),
                        "{s:?}"
                    );
                }
            }
        }
    }
}

#[test]
fn lobe_floor_gives_every_buffer_a_lobe() {
    let wo = dir(40.0, 0.0);
    // Pure metal: diffuse weight 0, yet the floor samples it.
    let metal = Bsdf::new(&BsdfParams::new(Vec3::ONE, 0.3, 1.0, 0.0, 1.5, 1.0));
    assert_eq!(metal.lobe_probabilities(wo).diffuse, 0.0);
    let floored = metal.with_lobe_floor(0.1);
    let p = floored.lobe_probabilities(wo);
    assert!(
        close(p.diffuse, 0.1, 1e-6) && p.transmission == 0.0,
        "{p:?}"
    );
    assert!(close(p.diffuse + p.specular, 1.0, 1e-6));
    let s = floored.sample(wo, 0.05, Vec2::new(0.3, 0.6)).unwrap();
    assert_eq!(s.lobe, epbr::bsdf::Lobe::Diffuse);
    // The beauty weight of a diffuse sample on a metal is the specular part only, and the
    // diffuse kernel weight estimates E.
    assert!(s.kernel_weights.diffuse > 0.0);
    let spec_only = floored.combine(&Kernels {
        diffuse: 0.0,
        ..s.kernel_weights
    });
    assert!((s.weight - spec_only).abs().max_element() < 1e-6);
    // The pdf includes the floor.
    let wi = dir(60.0, 2.0);
    assert!(floored.pdf(wo, wi) > metal.pdf(wo, wi));
    // Transmission gets a floor only where t > 0; k_s = 0 still gets specular samples.
    let pane = Bsdf::new(&BsdfParams::new(Vec3::ONE, 0.0, 0.0, 0.2, 1.5, 0.0)).with_lobe_floor(0.1);
    let p = pane.lobe_probabilities(wo);
    assert!(
        p.specular >= 0.1 - 1e-6 && p.transmission >= 0.1 - 1e-6 && p.diffuse >= 0.1 - 1e-6,
        "{p:?}"
    );
    assert!(close(p.diffuse + p.specular + p.transmission, 1.0, 1e-6));
    assert_eq!(pane.transmission_probability(wo), p.transmission);
    // Without a floor no lobe with a nonzero weight gets probability zero (eta = 1: F0 = 0).
    let clear = Bsdf::new(&BsdfParams::new(Vec3::ONE, 0.3, 0.0, 0.5, 1.0, 1.0));
    let p = clear.lobe_probabilities(Vec3::Z);
    assert!(
        p.diffuse > 0.0 && p.specular > 0.0 && p.transmission > 0.0,
        "{p:?}"
    );
}
