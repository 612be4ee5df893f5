//! The wavefront integrator against the scalar path tracer (the reference), per pixel, on
//! every bundled scene. The references `refs/scenes/NAME.exr` are small committed
//! renders of the scalar tracer (`cargo run --release --example make_scene_refs`: 2048
//! independent samples per pixel, the scene's max depth, X buffers on), holding each pixel's
//! mean and per-sample variance, so CI never renders a high-spp reference.
//!
//! Each scene is rendered at the reference's resolution, 64 independent samples per pixel,
//! another seed. Per pixel and channel `z = (x - mu) / sqrt(s^2/n + s^2/N)` with the
//! reference's variance s^2, which comes from samples independent of both means, so
//! E[z] = 0 exactly for an unbiased renderer. Asserted per scene:
//! - |z| < 4 on at least 98 % of the values. Heavy-tailed pixels (a rare path through the
//!   pane landed, or did not land, in the reference's variance render) miss more often than
//!   a Gaussian would: the scalar tracer itself scores 0.990-0.999 here (seed 77);
//! - the mean over pixels of each pixel's mean z within 5 standard errors of 0, the error
//!   taken from the spread of those per-pixel values (a t-test: the z of heavy-tailed
//!   pixels spread wider than 1, and a pixel's three channels are one estimate, not three).

use epbr::accel::Backend;
use epbr::imageio::exr::read_exr;
use epbr::math::sampler::SamplerKind;
use epbr::render::camera::RayGen;
use epbr::render::film::Film;
use epbr::render::world::World;
use epbr::render::{Integrator, RenderSettings, render_pass};
use std::path::Path;

const SCENES: [(&str, u32, u32); 5] = [
    ("cornell-box", 48, 48),
    ("cornell-box-glass", 48, 48),
    ("kitchen", 64, 36),
    ("living-room", 64, 36),
    ("material-spheres", 48, 48),
];

fn render(name: &str, w: u32, h: u32, integrator: Integrator, spp: u32) -> Film {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scene = epbr::loader::load_scene(&root.join("scenes").join(name)).expect("scene loads");
    let s = RenderSettings {
        spp,
        max_depth: scene
            .settings
            .max_depth
            .unwrap_or(RenderSettings::default().max_depth),
        width: w,
        height: h,
        sampler: SamplerKind::Independent,
        integrator,
        seed: 77,
        ..Default::default()
    };
    let world = World::new(&scene, Backend::default());
    let rays = RayGen::new(&scene.cameras[0], w, h);
    let mut film = Film::new(w, h);
    render_pass(&world, &rays, &s, &mut film, 0, spp, &|_| {});
    film
}

/// (pass rate of |z| < 4, mean of the per-pixel mean z, its standard error, values)
fn z_test(name: &str, film: &Film) -> (f64, f64, f64, usize) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let path = root.join("refs/scenes").join(format!("{name}.exr"));
    let r = read_exr(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(
        (r.width, r.height),
        (film.width as usize, film.height as usize),
        "{name}"
    );
    let n_ref = r.channel("spp.Y").unwrap()[0] as f64;
    let mu = ["R", "G", "B"].map(|c| r.channel(c).unwrap());
    let s2 = ["sR", "sG", "sB"].map(|c| r.channel(c).unwrap());
    let (mut pass, mut total) = (0usize, 0usize);
    let mut pixel_z = Vec::new();
    for (i, p) in film.pixels.iter().enumerate() {
        let (mut zs, mut nz) = (0.0, 0);
        for c in 0..3 {
            let var = s2[c][i] as f64 * (1.0 / p.n as f64 + 1.0 / n_ref);
            let d = p.mean()[c] as f64 - mu[c][i] as f64;
            total += 1;
            if var <= 0.0 {
                // A constant pixel (an emitter or the sky seen directly).
                pass += (d.abs() <= 1e-5 * (mu[c][i] as f64).abs().max(1e-3)) as usize;
                continue;
            }
            let z = d / var.sqrt();
            pass += (z.abs() < 4.0) as usize;
            zs += z;
            nz += 1;
        }
        if nz > 0 {
            pixel_z.push(zs / nz as f64);
        }
    }
    let n = pixel_z.len() as f64;
    let mean = pixel_z.iter().sum::<f64>() / n;
    let var = pixel_z.iter().map(|z| (z - mean) * (z - mean)).sum::<f64>() / (n - 1.0);
    (pass as f64 / total as f64, mean, (var / n).sqrt(), total)
}

/// The wavefront passes; so does the scalar tracer itself with a new seed (which shows the
/// test's bounds are what an unbiased render meets, and keeps the references honest).
#[test]
fn wavefront_matches_the_scalar_references_on_every_bundled_scene() {
    let mut failures = Vec::new();
    for integrator in [Integrator::Wavefront, Integrator::Path] {
        for (name, w, h) in SCENES {
            let film = render(name, w, h, integrator, 64);
            assert_eq!(film.dropped(), 0, "{name}: non-finite samples");
            let (rate, mean_z, se, n) = z_test(name, &film);
            eprintln!(
                "{integrator:?} {name}: |z| < 4 on {rate:.4} of {n} values; mean z {mean_z:.4} (se {se:.4})"
            );
            if rate < 0.98 || mean_z.abs() > 5.0 * se {
                failures.push(format!(
                    "{integrator:?} {name}: pass rate {rate:.4}, mean z {mean_z:.4} (se {se:.4})"
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// Each accumulator's fields as bits (n, hits, dropped, then the f64 sums).
fn bits(film: &Film) -> Vec<u64> {
    let mut v = Vec::new();
    for p in &film.pixels {
        v.extend([p.n, p.hits, p.dropped].map(u64::from));
        let sums = p.sum.iter().chain(&p.sq).chain(&p.miss_le).chain(&p.x);
        v.extend(sums.map(|s| s.to_bits()));
    }
    v
}

/// A pass of many samples (batches of several samples of each pixel, and a remainder)
/// accumulates exactly what passes of one, two, three ... samples do, and what the scalar
/// tracer does: each pixel's samples are the same and are added in the same order.
#[test]
fn passes_of_any_size_give_the_same_bits() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scene = epbr::loader::load_scene(&root.join("scenes/kitchen")).expect("scene loads");
    let (w, h, spp) = (40, 23, 37);
    let world = World::new(&scene, Backend::default());
    let rays = RayGen::new(&scene.cameras[0], w, h);
    let run = |integrator: Integrator, passes: &[u32]| {
        let s = RenderSettings {
            spp,
            width: w,
            height: h,
            integrator,
            ..Default::default()
        };
        let mut film = Film::new(w, h);
        let mut s0 = 0;
        for &k in passes {
            render_pass(&world, &rays, &s, &mut film, s0, s0 + k, &|_| {});
            s0 += k;
        }
        assert_eq!(film.spp_done, spp);
        bits(&film)
    };
    let one_pass = run(Integrator::Wavefront, &[spp]);
    let growing = run(Integrator::Wavefront, &[1, 2, 3, 4, 5, 6, 16]);
    assert!(
        one_pass == growing,
        "wavefront: one pass differs from several"
    );
    let scalar = run(Integrator::Path, &[1, 36]);
    assert!(
        one_pass == scalar,
        "wavefront differs from the scalar tracer"
    );
}
