//! Known-answer scenes for every integrator: each converges to a number we can write down.

mod support;

use epbr::render::{Integrator, RenderSettings};
use glam::{Vec3, Vec4};
use support::*;

/// Assert the image mean is within 4.5 standard errors (plus float slack) of `expected`.
fn assert_mean_converges(film: &epbr::render::film::Film, expected: f64, what: &str) {
    for c in 0..3 {
        let (mean, se) = image_mean(film, c);
        assert!(
            (mean - expected).abs() <= 4.5 * se + 1e-5 * expected.abs().max(1.0),
            "{what}: channel {c} mean {mean} expected {expected} (stderr {se})"
        );
    }
}

/// Also every pixel within 6 of its own standard errors (at most one outlier). Only for
/// estimators whose per-pixel distribution is close to normal at this sample count: the
/// first-hit lobe floor of the buffers makes rare, skewed events (a floor-chosen lobe whose
/// sample falls below the horizon), so pixel-level tests run with the buffers off.
fn assert_converges(film: &epbr::render::film::Film, expected: f64, what: &str) {
    assert_mean_converges(film, expected, what);
    let mut bad = 0;
    for p in &film.pixels {
        let (m, v) = (p.mean()[1] as f64, p.var_of_mean()[1] as f64);
        if (m - expected).abs() > 6.0 * v.sqrt() + 1e-5 {
            eprintln!("{what}: pixel mean {m} var {v} n {}", p.n);
            bad += 1;
        }
    }
    assert!(bad <= 1, "{what}: {bad} pixels off by more than 6 sigma");
}

fn closed_sphere_scene() -> epbr::scene::Scene {
    let mut m = lambert(0.5);
    m.emission = Vec3::splat(0.5);
    scene(
        vec![sphere(1.0, 24, 48, 0, true)],
        vec![m],
        camera(Vec3::new(0.1, 0.2, 0.3), Vec3::new(0.5, -0.3, -0.8), 70.0),
        None,
    )
}

#[test]
fn closed_emitting_sphere_converges_to_geometric_series() {
    let scene = closed_sphere_scene();
    for integrator in [Integrator::Path, Integrator::Wavefront, Integrator::Naive] {
        for depth in [1u32, 2, 3, 5, 8] {
            let expected = 1.0 - 0.5f64.powi(depth as i32);
            let s = RenderSettings {
                integrator,
                rr_depth: 100,
                ..settings(64, depth)
            };
            let film = render(
                &scene,
                &RenderSettings {
                    want_x: false,
                    ..s.clone()
                },
            );
            assert_converges(&film, expected, &format!("{integrator:?} depth {depth}"));
            let film = render(&scene, &s);
            assert_mean_converges(
                &film,
                expected,
                &format!("{integrator:?} depth {depth} with buffers"),
            );
        }
    }
}

#[test]
fn closed_sphere_with_russian_roulette_and_pixel_centre() {
    let scene = closed_sphere_scene();
    for (pixel_center, integrator) in [
        (false, Integrator::Path),
        (true, Integrator::Path),
        (false, Integrator::Wavefront),
    ] {
        let s = RenderSettings {
            pixel_center,
            integrator,
            want_x: false,
            ..settings(128, 12)
        };
        let film = render(&scene, &s);
        assert_converges(
            &film,
            1.0 - 0.5f64.powi(12),
            &format!("rr pixel_center={pixel_center} {integrator:?}"),
        );
    }
}

#[test]
fn closed_sphere_with_every_backend_and_sampler() {
    use epbr::accel::Backend;
    use epbr::math::sampler::SamplerKind;
    let scene = closed_sphere_scene();
    let expected = 1.0 - 0.5f64.powi(4);
    for backend in Backend::all() {
        let s = RenderSettings {
            want_x: false,
            rr_depth: 100,
            ..settings(64, 4)
        };
        let film = render_with(&scene, &s, backend);
        assert_converges(&film, expected, &format!("{backend:?}"));
        // Sobol: the variance estimate is conservative, so the same bounds hold.
        let film = render_with(
            &scene,
            &RenderSettings {
                sampler: SamplerKind::Sobol,
                ..s
            },
            backend,
        );
        assert_converges(&film, expected, &format!("{backend:?} sobol"));
    }
}

#[test]
fn smooth_glass_pane_in_white_furnace_is_one() {
    let mut glass = lambert(1.0);
    glass.transmission = 1.0;
    glass.roughness = 0.0;
    glass.specular = 1.0;
    for integrator in [Integrator::Path, Integrator::Wavefront, Integrator::Naive] {
        let sc = scene(
            vec![wall_quad(10.0, 0.0, 0)],
            vec![glass.clone()],
            camera(Vec3::new(0.0, 0.0, 3.0), Vec3::new(0.2, 0.1, 0.0), 60.0),
            Some(Vec3::ONE),
        );
        // Without the first-hit lobe floor the lobes are chosen in proportion to their
        // weights, so every sample is exactly F + (1 - F).
        let film = render(
            &sc,
            &RenderSettings {
                integrator,
                want_x: false,
                ..settings(16, 8)
            },
        );
        for p in &film.pixels {
            let m = p.mean();
            assert!(
                (m[0] - 1.0).abs() < 1e-5 && (m[2] - 1.0).abs() < 1e-5,
                "{integrator:?}: pane pixel {m:?}"
            );
        }
        // With the floor (buffers on) the estimate is no longer exact per sample, only unbiased.
        let film = render(&sc, &settings(64, 8));
        assert_mean_converges(&film, 1.0, "pane with lobe floor");
    }
}

#[test]
fn lambert_plane_under_uniform_sky_is_albedo_times_sky() {
    let sky = 2.0;
    for integrator in [Integrator::Path, Integrator::Wavefront, Integrator::Naive] {
        let sc = scene(
            vec![floor_quad(100.0, 0)],
            vec![lambert(0.6)],
            camera(Vec3::new(0.0, 1.0, 0.0), Vec3::new(0.3, 0.0, -0.5), 50.0),
            Some(Vec3::splat(sky)),
        );
        let film = render(
            &sc,
            &RenderSettings {
                integrator,
                want_x: false,
                ..settings(64, 8)
            },
        );
        assert_converges(&film, 0.6 * sky as f64, &format!("{integrator:?} plane"));
        let film = render(
            &sc,
            &RenderSettings {
                integrator,
                ..settings(64, 8)
            },
        );
        assert_mean_converges(
            &film,
            0.6 * sky as f64,
            &format!("{integrator:?} plane with buffers"),
        );
    }
}

#[test]
fn rough_glass_and_metal_in_white_furnace_stay_below_one() {
    // A single rough pane reflects + transmits at most what arrives (each lobe <= 1, and
    // for t = 1 the sum F + (1-F) is bounded by the GGX energy loss): the image is in (0.8, 1].
    let mut glass = lambert(1.0);
    glass.transmission = 1.0;
    glass.roughness = 0.3;
    let mut metal = lambert(1.0);
    metal.metallic = 1.0;
    metal.roughness = 0.4;
    for mat in [glass, metal] {
        let sc = scene(
            vec![wall_quad(10.0, 0.0, 0)],
            vec![mat],
            camera(Vec3::new(0.0, 0.0, 3.0), Vec3::ZERO, 40.0),
            Some(Vec3::ONE),
        );
        let film = render(
            &sc,
            &RenderSettings {
                max_depth: 2,
                ..settings(64, 2)
            },
        );
        let (m, se) = image_mean(&film, 1);
        assert!(m < 1.0 + 4.0 * se && m > 0.8, "furnace mean {m}");
    }
    let _ = Vec4::ONE;
}

/// A smooth pane crossing is not a bounce, for both strategies, even at the depth limit: a
/// Lambert plane (albedo a) under an infinite smooth pane (t = 1, eta 1.5) under a uniform
/// sky L, at max depth 2 (direct light only), has radiance
/// a L (1/pi) ∫ (1 - F(cos)) cos dω = a L (1 - F0)(1 - 1/21) with Schlick's F.
#[test]
fn direct_light_through_a_pane_at_the_depth_limit() {
    use epbr::scene::Mesh;
    let mut glass = lambert(1.0);
    glass.transmission = 1.0;
    glass.roughness = 0.0;
    glass.specular = 1.0;
    let mut pane: Mesh = floor_quad(100.0, 1);
    for p in pane.positions.iter_mut() {
        p.y = 1.0;
    }
    let sc = scene(
        vec![floor_quad(100.0, 0), pane],
        vec![lambert(0.5), glass],
        camera(Vec3::new(0.0, 0.5, 0.0), Vec3::new(0.3, 0.0, -0.4), 50.0),
        Some(Vec3::ONE),
    );
    let expected = 0.5 * (1.0 - 0.04) * (1.0 - 1.0 / 21.0);
    for integrator in [Integrator::Path, Integrator::Wavefront, Integrator::Naive] {
        let s = RenderSettings {
            integrator,
            want_x: false,
            ..settings(256, 2)
        };
        let film = render(&sc, &s);
        assert_converges(
            &film,
            expected,
            &format!("{integrator:?} through a pane at depth 2"),
        );
    }
}
