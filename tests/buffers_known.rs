//! Known answers of the light buffers: E under a uniform sky, S1/S2 of a smooth mirror, B and
//! Q of a smooth pane in front of an emitter, and B against the debug render whose camera
//! rays skip their transparent first hit.

mod support;

use epbr::channels::{NX, off};
use epbr::render::camera::RayGen;
use epbr::render::film::Film;
use epbr::render::{Integrator, RenderSettings};
use epbr::scene::{Material, Scene};
use glam::{Vec3, Vec4};
use support::*;

/// Mean of `values` and its standard error (the pixels are independent estimates).
fn mean_se(values: &[f64]) -> (f64, f64) {
    let n = values.len() as f64;
    let m = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (n - 1.0);
    (m, (var / n).sqrt())
}

fn assert_near(values: &[f64], expected: f64, what: &str) {
    assert!(values.len() >= 50, "{what}: only {} pixels", values.len());
    let (m, se) = mean_se(values);
    eprintln!(
        "{what}: mean {m:.5} (expected {expected}, stderr {se:.2e}, {} pixels)",
        values.len()
    );
    assert!(
        (m - expected).abs() <= 4.5 * se + 1e-5 * expected.abs().max(1.0),
        "{what}: mean {m} expected {expected} (stderr {se})"
    );
}

/// Cosine between the pixel-centre camera ray (reversed) and the world normal buffer.
fn cos_o(rays: &RayGen, film: &Film, i: usize, x: &[f32; NX]) -> f64 {
    let w = film.width as usize;
    let d = rays.ray((i % w) as f32 + 0.5, (i / w) as f32 + 0.5).dir;
    let n = Vec3::from_slice(&x[off::NW..off::NW + 3]);
    (-d).dot(n) as f64
}

fn mirror() -> Material {
    Material {
        name: "mirror".into(),
        base_color: Vec4::ONE,
        metallic: 1.0,
        roughness: 0.0,
        specular: 1.0,
        ..Default::default()
    }
}

fn pane(roughness: f32) -> Material {
    Material {
        name: "pane".into(),
        transmission: 1.0,
        roughness,
        ..Default::default()
    }
}

/// E = (1/pi) * irradiance over the viewer's hemisphere: under a uniform sky of radiance L it
/// is L on any surface that sees only sky, whatever its lobe weights (Lambert, mirror, a k_s = 0
/// surface, a pane, a dark metal): E exists on every surface (the first hit's lobe floor).
#[test]
fn e_under_uniform_sky_equals_sky_radiance() {
    let sky = 2.0f32;
    let mut ks0 = lambert(0.5);
    ks0.specular = 0.0;
    ks0.name = "k_s = 0 grey".into();
    let mut dark_metal = mirror();
    dark_metal.base_color = Vec4::new(0.1, 0.2, 0.3, 1.0);
    dark_metal.roughness = 0.4;
    dark_metal.name = "dark rough metal".into();
    for mat in [
        lambert(0.6),
        mirror(),
        ks0,
        pane(0.0),
        pane(0.4),
        dark_metal,
    ] {
        let name = mat.name.clone();
        let sc = scene(
            vec![floor_quad(100.0, 0)],
            vec![mat],
            camera(Vec3::new(0.0, 1.0, 0.0), Vec3::new(0.3, 0.0, -0.5), 50.0),
            Some(Vec3::splat(sky)),
        );
        for integrator in [Integrator::Path, Integrator::Wavefront] {
            let film = render(
                &sc,
                &RenderSettings {
                    spp: 16,
                    max_depth: 4,
                    width: 24,
                    height: 24,
                    integrator,
                    ..Default::default()
                },
            );
            // Grey scene: the three channels are the same estimate, so one is tested (three
            // would count each pixel thrice and shrink the standard error by sqrt(3)).
            let e: Vec<f64> = film
                .pixels
                .iter()
                .filter(|p| p.alpha() == 1.0)
                .map(|p| p.x_mean()[off::E + 1] as f64)
                .collect();
            assert_near(
                &e,
                sky as f64,
                &format!(
                    "E of {name} (r = {}), {integrator:?}",
                    sc.materials[0].roughness
                ),
            );
        }
    }
}

/// A smooth mirror (m = 1, white albedo so F0 = 1, r = 0, k_s = 1) under a uniform sky L:
/// `F = 1` at every angle, so S1 + S2 = L, with S1 = (1-(1-c)^5) L and S2 = (1-c)^5 L, and the
/// beauty is L. Per sample the delta lobe returns both kernels in that exact ratio, so
/// S1 / (S1 + S2) = 1 - (1-c)^5 holds on every pixel to float precision; the magnitudes are
/// unbiased (the lobe floor sends some samples to the zero-weight diffuse lobe) and are
/// checked within noise.
#[test]
fn smooth_mirror_s1_s2_split_the_mirrored_radiance() {
    let sky = 1.5f32;
    let sc = scene(
        vec![floor_quad(100.0, 0)],
        vec![mirror()],
        camera(Vec3::new(0.0, 1.0, 0.0), Vec3::new(0.3, 0.0, -0.9), 70.0),
        Some(Vec3::splat(sky)),
    );
    let s = RenderSettings {
        spp: 32,
        max_depth: 4,
        width: 24,
        height: 24,
        pixel_center: true,
        ..Default::default()
    };
    let film = render(&sc, &s);
    let rays = RayGen::new(&sc.cameras[0], s.width, s.height);
    let (mut sum, mut s1n, mut s2n, mut beauty) = (vec![], vec![], vec![], vec![]);
    let mut worst_split = 0.0f64;
    for (i, p) in film.pixels.iter().enumerate() {
        if p.alpha() != 1.0 {
            continue;
        }
        let x = p.x_mean();
        let c = cos_o(&rays, &film, i, &x);
        let k = (1.0 - c).powi(5);
        for ch in 0..3 {
            let (s1, s2) = (x[off::S1 + ch] as f64, x[off::S2 + ch] as f64);
            if s1 + s2 > 0.0 {
                worst_split = worst_split.max((s1 / (s1 + s2) - (1.0 - k)).abs());
            }
        }
        // Grey scene: one channel for the statistics (see above).
        let (s1, s2) = (x[off::S1 + 1] as f64, x[off::S2 + 1] as f64);
        sum.push((s1 + s2) / sky as f64);
        s1n.push(s1 / ((1.0 - k) * sky as f64));
        s2n.push(s2 / (k * sky as f64));
        beauty.push(p.mean()[1] as f64 / sky as f64);
    }
    eprintln!("mirror: max |S1/(S1+S2) - (1-(1-c)^5)| = {worst_split:.2e}");
    assert!(
        worst_split < 1e-5,
        "S1/(S1+S2) differs from 1-(1-c)^5 by {worst_split}"
    );
    assert_near(&sum, 1.0, "mirror (S1+S2)/L");
    assert_near(&s1n, 1.0, "mirror S1/((1-(1-c)^5) L)");
    assert_near(&s2n, 1.0, "mirror S2/((1-c)^5 L)");
    assert_near(&beauty, 1.0, "mirror beauty/L");
}

/// A smooth pane (t = 1, r = 0) in front of a perfectly black emitter of radiance L (nothing else lights
/// the scene): B, the radiance along the continued camera ray, is exactly L on every pane
/// pixel (one deterministic segment to the emitter); Q = (1-(1-c)^5) B in expectation; the
/// rough pane's B is the same unblurred L.
#[test]
fn pane_in_front_of_emitter_b_is_l_and_q_follows() {
    let le = Vec3::new(3.0, 2.0, 1.0);
    // Perfectly black (no diffuse, no specular), so no light comes back off it: B = L exactly.
    let emitter = Material {
        name: "emitter".into(),
        base_color: Vec4::new(0.0, 0.0, 0.0, 1.0),
        specular: 0.0,
        emission: le,
        ..Default::default()
    };
    for r in [0.0f32, 0.3] {
        let sc = scene(
            vec![wall_quad(1.0, 0.0, 0), wall_quad(50.0, -2.0, 1)],
            vec![pane(r), emitter.clone()],
            camera(Vec3::new(0.4, 0.3, 2.5), Vec3::new(0.0, 0.0, 0.0), 30.0),
            None,
        );
        let s = RenderSettings {
            spp: 32,
            max_depth: 4,
            width: 24,
            height: 24,
            pixel_center: true,
            ..Default::default()
        };
        let film = render(&sc, &s);
        let rays = RayGen::new(&sc.cameras[0], s.width, s.height);
        let (mut n, mut worst_b, mut q_ratio) = (0usize, 0.0f64, vec![]);
        for (i, p) in film.pixels.iter().enumerate() {
            let x = p.x_mean();
            if p.alpha() != 1.0 || x[off::T] != 1.0 {
                continue;
            }
            n += 1;
            let c = cos_o(&rays, &film, i, &x);
            for ch in 0..3 {
                let b = x[off::B + ch] as f64;
                worst_b = worst_b.max((b / le[ch] as f64 - 1.0).abs());
            }
            // The channels of Q are one estimate times L: one channel for the statistics.
            if r == 0.0 {
                q_ratio.push(x[off::Q] as f64 / ((1.0 - (1.0 - c).powi(5)) * x[off::B] as f64));
            }
        }
        eprintln!("pane r = {r}: {n} pane pixels, max |B/L - 1| = {worst_b:.2e}");
        assert!(n >= 100, "only {n} pane pixels");
        assert!(
            worst_b < 1e-5,
            "pane r = {r}: B differs from L by {worst_b} (relative)"
        );
        if r == 0.0 {
            assert_near(&q_ratio, 1.0, "smooth pane Q/((1-(1-c)^5) B)");
        }
        // Pixels that are not the pane have B = 0 (the emitter has T = 0).
        for p in &film.pixels {
            let x = p.x_mean();
            if x[off::T] == 0.0 {
                assert_eq!(&x[off::B..off::B + 3], &[0.0; 3], "B on a T = 0 pixel");
            }
        }
    }
}

/// Smooth and rough panes in front of a lit room-like scene (floor, sphere, emitter, sky).
fn panes_scene() -> Scene {
    let mut floor = lambert(0.7);
    floor.base_color = Vec4::new(0.7, 0.5, 0.3, 1.0);
    let mut ball = lambert(0.5);
    ball.specular = 1.0;
    ball.roughness = 0.3;
    let light = Material {
        name: "light".into(),
        base_color: Vec4::new(0.5, 0.5, 0.5, 1.0),
        emission: Vec3::splat(8.0),
        ..Default::default()
    };
    let meshes = vec![
        floor_quad(5.0, 0),
        translated(sphere(0.5, 16, 32, 1, false), Vec3::new(0.0, 0.5, -0.5)),
        quad(
            Vec3::new(0.0, 2.5, -0.5),
            Vec3::new(0.5, 0.0, 0.0),
            Vec3::new(0.0, 0.0, 0.5),
            2,
        ),
        quad(
            Vec3::new(-0.45, 0.7, 1.2),
            Vec3::new(0.45, 0.0, 0.0),
            Vec3::new(0.0, 0.65, 0.0),
            3,
        ),
        quad(
            Vec3::new(0.45, 0.7, 1.3),
            Vec3::new(0.45, 0.0, 0.0),
            Vec3::new(0.0, 0.65, 0.0),
            4,
        ),
    ];
    let mut rough = pane(0.3);
    rough.ior = 1.7;
    scene(
        meshes,
        vec![floor, ball, light, pane(0.0), rough],
        camera(Vec3::new(0.0, 1.0, 3.5), Vec3::new(0.0, 0.6, 0.0), 45.0),
        Some(Vec3::new(0.2, 0.25, 0.3)),
    )
}

/// B is the beauty of the same render with the camera rays skipping their transparent first
/// hit: the B paths and the skipping camera rays draw from the same independent stream with
/// the same ray and the same start state, so they are the same paths: equal bit for bit on
/// pixels whose samples all hit a pane (and the debug flag changes nothing elsewhere).
#[test]
fn b_equals_beauty_of_camera_skipping_transparent_hits() {
    let sc = panes_scene();
    let s = RenderSettings {
        spp: 4,
        max_depth: 5,
        width: 48,
        height: 40,
        ..Default::default()
    };
    let film = render_with_ids(&sc, &s);
    let skip = render_with_ids(
        &sc,
        &RenderSettings {
            camera_skips_transparent: true,
            ..s.clone()
        },
    );
    let (mut n_pane, mut n_other, mut worst) = (0usize, 0usize, 0.0f64);
    let mut smooth_and_rough = [0usize; 2];
    for i in 0..film.pixels.len() {
        let (p, q) = (&film.pixels[i], &skip.pixels[i]);
        let x = p.x_mean();
        if p.alpha() == 1.0 && x[off::T] == 1.0 {
            n_pane += 1;
            let mid = film.material_id[i];
            if mid == 4 || mid == 5 {
                smooth_and_rough[(mid - 4) as usize] += 1;
            }
            let b = &x[off::B..off::B + 3];
            let m = q.mean();
            for c in 0..3 {
                worst =
                    worst.max((b[c] as f64 - m[c] as f64).abs() / (m[c] as f64).abs().max(1e-6));
            }
        } else if x[off::T] == 0.0 && p.alpha() > 0.0 {
            n_other += 1;
            assert_eq!(
                p.mean(),
                q.mean(),
                "pixel {i} without transparency changed under the debug flag"
            );
        }
    }
    eprintln!(
        "B vs skip render: {n_pane} pane pixels ({} smooth, {} rough), max relative difference {worst:e}; {n_other} opaque pixels identical",
        smooth_and_rough[0], smooth_and_rough[1]
    );
    assert!(
        smooth_and_rough[0] >= 50 && smooth_and_rough[1] >= 50,
        "pane coverage {smooth_and_rough:?}"
    );
    assert!(
        worst == 0.0,
        "B differs from the skip render's beauty by {worst} (relative)"
    );
    // Something is behind the panes (not a black image).
    let lit = (0..film.pixels.len())
        .filter(|&i| film.pixels[i].x_mean()[off::B + 1] > 0.05)
        .count();
    assert!(lit >= 50, "only {lit} pixels with B > 0.05");
}
