//! A known answer for direct light from every kind of light at once, for both selection
//! rules: a Lambert floor lit by an emissive quad, a point light, a spot light, a sun disk, a
//! directional light and a uniform sky (which the quad partly hides), at max depth 2, with
//! and without a smooth thin pane between the floor and all of them (the pane covers every
//! light but not the whole sky). Every pixel's value is
//! an integral written down below (numerically integrated in f64 where it has no closed
//! form); a wrong selection probability in the MIS weights, a light skipped where it
//! contributes, or a shadow ray that stops at the pane would all move it.

mod support;

use epbr::accel::Backend;
use epbr::render::RenderSettings;
use epbr::render::camera::RayGen;
use epbr::render::film::Film;
use epbr::render::lights::LightSampler;
use epbr::render::render_pass;
use epbr::render::world::World;
use epbr::scene::{Light, Scene};
use glam::{DVec3, Vec3};
use std::f64::consts::PI;
use support::*;

const ALBEDO: f64 = 0.5;
const QUAD_L: [f64; 3] = [6.0, 4.5, 3.0];
const SKY: [f64; 3] = [0.3, 0.4, 0.5];
const POINT_POS: [f64; 3] = [0.8, 1.5, -0.3];
const POINT_I: [f64; 3] = [2.0, 2.4, 1.6];
const SPOT_POS: [f64; 3] = [-0.6, 1.5, 0.4];
const SPOT_I: f64 = 6.0;
const SPOT_INNER: f64 = 0.5;
const SPOT_OUTER: f64 = 1.0;
const SUN_HALF: f64 = 0.08;
const SUN_L: f64 = 40.0;
const DIR_E: f64 = 1.5;
/// Half-size of the floor and the pane: small, so that the scene's bounding disk (which
/// scales the power of distant lights under the power rule) leaves the lamps some samples.
const HALF: f64 = 3.0;

fn sun_dir() -> DVec3 {
    DVec3::new(1.0, 1.0, 0.3).normalize()
}

/// Unit direction toward the directional light.
fn dir_toward() -> DVec3 {
    DVec3::new(-1.0, 1.2, 0.5).normalize()
}

fn v3(a: [f64; 3]) -> Vec3 {
    Vec3::new(a[0] as f32, a[1] as f32, a[2] as f32)
}

fn lit_floor(pane: bool) -> Scene {
    let mut quad_m = lambert(0.0);
    quad_m.emission = v3(QUAD_L);
    let mut meshes = vec![
        floor_quad(HALF as f32, 0),
        // Faces down (u x v = X x Z = -Y), at height 2.
        quad(Vec3::new(0.0, 2.0, 0.0), Vec3::X * 0.5, Vec3::Z * 0.5, 1),
    ];
    let mut materials = vec![lambert(ALBEDO as f32), quad_m];
    if pane {
        let mut glass = lambert(1.0);
        glass.transmission = 1.0;
        glass.roughness = 0.0;
        glass.specular = 1.0;
        materials.push(glass);
        meshes.push(translated(floor_quad(HALF as f32, 2), Vec3::Y));
    }
    let mut sc = scene(
        meshes,
        materials,
        camera(Vec3::new(0.0, 0.9, 0.6), Vec3::ZERO, 50.0),
        Some(v3(SKY)),
    );
    sc.lights = vec![
        Light::Point {
            position: v3(POINT_POS),
            intensity: v3(POINT_I),
        },
        Light::Spot {
            position: v3(SPOT_POS),
            direction: -Vec3::Y,
            intensity: Vec3::splat(SPOT_I as f32),
            inner_cone: SPOT_INNER as f32,
            outer_cone: SPOT_OUTER as f32,
        },
        Light::Sun {
            direction: sun_dir().as_vec3(),
            half_angle: SUN_HALF as f32,
            radiance: Vec3::splat(SUN_L as f32),
        },
        Light::Directional {
            direction: -dir_toward().as_vec3(),
            irradiance: Vec3::splat(DIR_E as f32),
        },
    ];
    sc
}

/// Fraction of radiance the pane lets through at |cos| = c (Schlick, F0 = 0.04), or 1.
fn through(pane: bool, c: f64) -> f64 {
    if !pane {
        return 1.0;
    }
    let w = (1.0 - c.clamp(0.0, 1.0)).powi(5);
    1.0 - (0.04 * (1.0 - w) + w)
}

/// Gauss-Legendre nodes and weights on [-1, 1] (Newton's method on P_n).
fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| {
            let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            loop {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                    (p0, p1) = (p1, p2);
                }
                let dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                let dx = p1 / dp;
                x -= dx;
                if dx.abs() < 1e-15 {
                    let (mut q0, mut q1) = (1.0, x);
                    for k in 2..=n {
                        let q2 = ((2 * k - 1) as f64 * x * q1 - (k - 1) as f64 * q0) / k as f64;
                        (q0, q1) = (q1, q2);
                    }
                    let dp = n as f64 * (x * q1 - q0) / (x * x - 1.0);
                    return (x, 2.0 / ((1.0 - x * x) * dp * dp));
                }
            }
        })
        .collect()
}

/// ∫ g(cos) cos dω over the horizontal square of half-size `half` at height `y`, seen from
/// floor point x (cos is the same at both ends: the planes are parallel), by composite
/// Gauss-Legendre over its area (dω = cos dA / d^2).
fn square_integral(x: DVec3, y: f64, half: f64, g: &dyn Fn(f64) -> f64) -> f64 {
    let gl = gauss_legendre(8);
    let panels = 24;
    let w = 2.0 * half / panels as f64;
    let mut s = 0.0;
    for pi in 0..panels {
        for pj in 0..panels {
            for &(a, wa) in &gl {
                for &(b, wb) in &gl {
                    let q = DVec3::new(
                        -half + w * (pi as f64 + 0.5 + 0.5 * a),
                        y,
                        -half + w * (pj as f64 + 0.5 + 0.5 * b),
                    );
                    let d = q - x;
                    let d2 = d.length_squared();
                    let c = d.y / d2.sqrt();
                    s += g(c) * c * c / d2 * wa * wb * 0.25 * w * w;
                }
            }
        }
    }
    s
}

/// ∫ T(cos) cos dω over the sun's cone (polar midpoint rule around its axis).
fn sun_integral(pane: bool) -> f64 {
    let s = sun_dir();
    let (t, b) = {
        let t = s.cross(DVec3::Z).normalize();
        (t, s.cross(t))
    };
    let (nt, np) = (64, 128);
    let mut sum = 0.0;
    for i in 0..nt {
        let th = (i as f64 + 0.5) * SUN_HALF / nt as f64;
        for j in 0..np {
            let ph = (j as f64 + 0.5) * 2.0 * PI / np as f64;
            let w = s * th.cos() + (t * ph.cos() + b * ph.sin()) * th.sin();
            sum += through(pane, w.y)
                * w.y
                * th.sin()
                * (SUN_HALF / nt as f64)
                * (2.0 * PI / np as f64);
        }
    }
    sum
}

/// Radiance of the floor at x toward any viewer (Lambert: f = a/pi).
fn expected(pane: bool, x: DVec3, sun: f64) -> [f64; 3] {
    let t = |c: f64| through(pane, c);
    // The quad (behind the pane); the sky is what the quad leaves, through the pane where
    // the pane covers it.
    let quad = square_integral(x, 2.0, 0.5, &t);
    let sky = if pane {
        PI - square_integral(x, 1.0, HALF, &|_| 1.0) + square_integral(x, 1.0, HALF, &t)
    } else {
        PI
    };
    let punctual = |pos: [f64; 3]| {
        let d = DVec3::from_array(pos) - x;
        let d2 = d.length_squared();
        let c = d.y / d2.sqrt();
        (through(pane, c) * c / d2, -d / d2.sqrt())
    };
    let (g_point, _) = punctual(POINT_POS);
    let (g_spot, from_spot) = punctual(SPOT_POS);
    let (ci, co) = (
        SPOT_INNER.cos().max(SPOT_OUTER.cos() + 1e-6),
        SPOT_OUTER.cos(),
    );
    let cos_spot = from_spot.dot(-DVec3::Y);
    let ramp = ((cos_spot - co) / (ci - co)).clamp(0.0, 1.0);
    let cd = dir_toward().y;
    let mut out = [0.0; 3];
    for c in 0..3 {
        let e = QUAD_L[c] * quad
            + SKY[c] * (sky - quad)
            + POINT_I[c] * g_point
            + SPOT_I * ramp * ramp * g_spot
            + DIR_E * through(pane, cd) * cd
            + SUN_L * sun;
        out[c] = ALBEDO / PI * e;
    }
    out
}

fn render_floor(sc: &Scene, strategy: LightSampler, s: &RenderSettings) -> Film {
    let world = World::with_light_sampler(sc, Backend::Bvh, strategy);
    let rays = RayGen::new(&sc.cameras[0], s.width, s.height);
    let mut film = Film::new(s.width, s.height);
    render_pass(&world, &rays, s, &mut film, 0, s.spp, &|_| {});
    film
}

#[test]
fn direct_light_from_every_kind_of_light_is_exact() {
    let s = RenderSettings {
        pixel_center: true,
        want_x: false,
        width: 32,
        height: 32,
        ..settings(256, 2)
    };
    for pane in [false, true] {
        let sc = lit_floor(pane);
        let rays = RayGen::new(&sc.cameras[0], s.width, s.height);
        let sun = sun_integral(pane);
        let want: Vec<[f64; 3]> = (0..s.width * s.height)
            .map(|i| {
                let r = rays.ray((i % s.width) as f32 + 0.5, (i / s.width) as f32 + 0.5);
                let (o, d) = (r.origin.as_dvec3(), r.dir.as_dvec3());
                let x = o + d * (-o.y / d.y);
                expected(pane, x, sun)
            })
            .collect();
        for strategy in [LightSampler::Tree, LightSampler::Power] {
            let film = render_floor(&sc, strategy, &s);
            let what = format!("{strategy:?} pane={pane}");
            let mut bad = 0;
            let (mut err_sum, mut var_sum) = ([0.0f64; 3], [0.0f64; 3]);
            for (p, w) in film.pixels.iter().zip(&want) {
                let (m, v) = (p.mean(), p.var_of_mean());
                for c in 0..3 {
                    let (m, v) = (m[c] as f64, v[c] as f64);
                    let err = m - w[c];
                    if err.abs() > 6.0 * v.sqrt() + 2e-5 * w[c] {
                        eprintln!("{what}: pixel {m} expected {} (sd {})", w[c], v.sqrt());
                        bad += 1;
                    }
                    err_sum[c] += err;
                    var_sum[c] += v;
                }
            }
            assert!(
                bad <= 1,
                "{what}: {bad} pixel channels off by more than 6 sigma"
            );
            // The image mean (per channel) within 4.5 of its standard errors; the variance
            // estimate is conservative under Sobol.
            for c in 0..3 {
                let z = err_sum[c] / var_sum[c].sqrt();
                eprintln!("{what}: channel {c}: image-mean z {z:.3}");
                assert!(
                    z.abs() < 4.5,
                    "{what}: channel {c}: image mean off by {z} sigma"
                );
            }
        }
    }
}
