//! The Cornell box against Mitsuba 3's 4096-spp reference (refs/cornell-box/cbox_ref.exr):
//! the acceptance bound of issue 4 and a per-pixel statistical regression test.
//!
//! relMSE = mean over pixels and channels of (x - r)^2 / (r^2 + 0.01). Mitsuba's own 64-spp
//! render scores 0.0029 (refs/cornell-box/mitsuba_metrics_vs_ref.json); we must stay within
//! 1.15x that at equal spp, and every channel mean within 0.5 % of the reference's.

use epbr::accel::Backend;
use epbr::imageio::exr::read_exr;
use epbr::math::sampler::SamplerKind;
use epbr::render::camera::RayGen;
use epbr::render::film::Film;
use epbr::render::world::World;
use epbr::render::{RenderSettings, render_pass};
use std::path::Path;

const MITSUBA_64SPP_RELMSE: f64 = 0.0029;

fn render_cbox(sampler: SamplerKind, spp: u32) -> Film {
    let scene =
        epbr::loader::load_scene(Path::new("scenes/cornell-box")).expect("Cornell box loads");
    let s = RenderSettings {
        spp,
        max_depth: 8,
        width: 512,
        height: 512,
        sampler,
        want_x: false,
        ..Default::default()
    };
    let world = World::new(&scene, Backend::default());
    let rays = RayGen::new(&scene.cameras[0], 512, 512);
    let mut film = Film::new(512, 512);
    render_pass(&world, &rays, &s, &mut film, 0, spp, &|_| {});
    film
}

fn reference() -> Vec<[f64; 3]> {
    let r = read_exr(Path::new("refs/cornell-box/cbox_ref.exr")).expect("reference EXR");
    assert_eq!((r.width, r.height), (512, 512));
    let (cr, cg, cb) = (
        r.channel("R").unwrap(),
        r.channel("G").unwrap(),
        r.channel("B").unwrap(),
    );
    (0..512 * 512)
        .map(|i| [cr[i] as f64, cg[i] as f64, cb[i] as f64])
        .collect()
}

fn rel_mse(film: &Film, reference: &[[f64; 3]]) -> f64 {
    let mut sum = 0.0;
    for (p, r) in film.pixels.iter().zip(reference) {
        let m = p.mean();
        for c in 0..3 {
            let d = m[c] as f64 - r[c];
            sum += d * d / (r[c] * r[c] + 0.01);
        }
    }
    sum / (3.0 * reference.len() as f64)
}

fn channel_means(film: &Film, reference: &[[f64; 3]]) -> [(f64, f64); 3] {
    let n = reference.len() as f64;
    let mut out = [(0.0, 0.0); 3];
    for c in 0..3 {
        out[c].0 = film.pixels.iter().map(|p| p.mean()[c] as f64).sum::<f64>() / n;
        out[c].1 = reference.iter().map(|r| r[c]).sum::<f64>() / n;
    }
    out
}

#[test]
fn cornell_box_64spp_matches_mitsuba_reference() {
    let reference = reference();
    let film = render_cbox(SamplerKind::Sobol, 64);
    let e = rel_mse(&film, &reference);
    eprintln!("relMSE at 64 spp (Sobol): {e:.6} (Mitsuba 64 spp: {MITSUBA_64SPP_RELMSE})");
    assert!(
        e <= 1.15 * MITSUBA_64SPP_RELMSE,
        "relMSE {e} exceeds 1.15 x {MITSUBA_64SPP_RELMSE}"
    );
    for (c, (m, r)) in channel_means(&film, &reference).iter().enumerate() {
        eprintln!(
            "channel {c}: mean {m:.6} reference {r:.6} ratio {:.5}",
            m / r
        );
        assert!(
            (m / r - 1.0).abs() < 0.005,
            "channel {c} mean {m} vs reference {r}"
        );
    }
    assert_eq!(film.dropped(), 0, "non-finite samples");
}

/// Per-pixel regression test against our own committed reference
/// (refs/cornell-box/epbr_cbox_128_ref.exr, made by `cargo run --release --example
/// make_reference`: 128x128, 4096 independent spp, per-pixel mean and per-sample variance).
/// z = (x - mu) / sqrt(s^2/n + s^2/N) uses the reference's variance, which does not depend
/// on the new render, so E[z] = 0 exactly for an unbiased renderer (a variance estimated
/// from the same samples would correlate with the mean and bias z on skewed pixels). The
/// mean z over all pixels must be within 5 of its standard errors of 0, and |z| < 4 on
/// nearly every pixel (the misses are heavy-tailed pixels where a rare long path landed).
#[test]
fn cornell_box_per_pixel_regression() {
    let r = read_exr(Path::new("refs/cornell-box/epbr_cbox_128_ref.exr")).expect("reference EXR");
    let n_ref = r.channel("spp.Y").unwrap()[0] as f64;
    let spp = 64;
    let scene =
        epbr::loader::load_scene(Path::new("scenes/cornell-box")).expect("Cornell box loads");
    let s = RenderSettings {
        spp,
        max_depth: 8,
        width: 128,
        height: 128,
        sampler: SamplerKind::Independent,
        want_x: false,
        ..Default::default()
    };
    let world = World::new(&scene, Backend::default());
    let rays = RayGen::new(&scene.cameras[0], 128, 128);
    let mut film = Film::new(128, 128);
    render_pass(&world, &rays, &s, &mut film, 0, spp, &|_| {});
    let (mut pass, mut total, mut zsum) = (0usize, 0usize, 0.0f64);
    for c in 0..3 {
        let mu = r.channel(["R", "G", "B"][c]).unwrap();
        let s2 = r.channel(["sR", "sG", "sB"][c]).unwrap();
        for (i, p) in film.pixels.iter().enumerate() {
            let var = s2[i] as f64 * (1.0 / spp as f64 + 1.0 / n_ref);
            let d = p.mean()[c] as f64 - mu[i] as f64;
            total += 1;
            if var <= 0.0 {
                // A constant pixel (the light seen directly): equal to float rounding.
                pass += (d.abs() <= 1e-5 * (mu[i] as f64).abs().max(1e-3)) as usize;
                continue;
            }
            let z = d / var.sqrt();
            zsum += z;
            pass += (z.abs() < 4.0) as usize;
        }
    }
    let rate = pass as f64 / total as f64;
    let mean_z = zsum / total as f64;
    // Each z has unit variance, so their mean has standard error 1/sqrt(total).
    let se = 1.0 / (total as f64).sqrt();
    eprintln!(
        "per-pixel |z| < 4 pass rate {rate:.5} ({pass}/{total}); mean z {mean_z:.4} (se {se:.4})"
    );
    assert!(rate >= 0.995, "pass rate {rate}");
    assert!(mean_z.abs() < 5.0 * se, "mean z {mean_z}: a bias");
}
