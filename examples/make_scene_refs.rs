//! Renders the small statistical references of every bundled scene with the scalar path
//! tracer (the reference integrator), for `tests/wavefront_vs_scalar.rs`: per scene, its
//! first camera at a small resolution, independent samples, the scene's own max depth, X
//! buffers on (so the first hit samples as it does in a default render), and writes the
//! per-pixel mean and per-sample variance of the beauty to `refs/scenes/NAME.exr` (channels
//! R G B, sR sG sB = per-sample variance, spp.Y). The variance comes from a second render
//! with another seed: estimated from the mean's own samples it would be correlated with it
//! (a pixel whose reference missed a rare bright path has both a low mean and a low
//! variance), which biases the test's mean z upward on heavy-tailed scenes.
//! Run: `cargo run --release --example make_scene_refs [-- SPP [SCENE...]]` (default 2048 spp,
//! every scene).

use epbr::accel::Backend;
use epbr::imageio::Channel;
use epbr::imageio::exr::write_exr;
use epbr::math::sampler::SamplerKind;
use epbr::render::camera::RayGen;
use epbr::render::film::Film;
use epbr::render::world::World;
use epbr::render::{Integrator, RenderSettings, render_pass};
use std::path::Path;

/// Scene folder, reference width and height (the test renders the same).
pub const SCENES: [(&str, u32, u32); 5] = [
    ("cornell-box", 48, 48),
    ("cornell-box-glass", 48, 48),
    ("kitchen", 64, 36),
    ("living-room", 64, 36),
    ("material-spheres", 48, 48),
];

/// The seeds of the references' mean and variance (the test uses another).
const SEEDS: [u32; 2] = [0x5eed_2026, 0x5eed_2027];

fn main() {
    let spp: u32 = std::env::args()
        .nth(1)
        .map(|a| a.parse().expect("SPP is a number"))
        .unwrap_or(2048);
    let only: Vec<String> = std::env::args().skip(2).collect();
    std::fs::create_dir_all("refs/scenes").expect("refs/scenes");
    for (name, w, h) in SCENES {
        if !only.is_empty() && !only.iter().any(|o| o == name) {
            continue;
        }
        let t = std::time::Instant::now();
        let scene = epbr::loader::load_scene(&Path::new("scenes").join(name)).expect("scene");
        let s = |seed| RenderSettings {
            spp,
            max_depth: scene
                .settings
                .max_depth
                .unwrap_or(RenderSettings::default().max_depth),
            width: w,
            height: h,
            sampler: SamplerKind::Independent,
            integrator: Integrator::Path,
            seed,
            ..Default::default()
        };
        let world = World::new(&scene, Backend::default());
        let rays = RayGen::new(&scene.cameras[0], w, h);
        let [film, var_film] = SEEDS.map(|seed| {
            let mut film = Film::new(w, h);
            render_pass(&world, &rays, &s(seed), &mut film, 0, spp, &|_| {});
            film
        });
        let mut ch = Vec::new();
        for (c, n) in ["R", "G", "B"].iter().enumerate() {
            ch.push(Channel::f32(
                n,
                film.pixels.iter().map(|p| p.mean()[c]).collect(),
            ));
        }
        for (c, n) in ["sR", "sG", "sB"].iter().enumerate() {
            let v = var_film
                .pixels
                .iter()
                .map(|p| p.var_of_mean()[c] * p.n as f32);
            ch.push(Channel::f32(n, v.collect()));
        }
        ch.push(Channel::f32(
            "spp.Y",
            film.pixels.iter().map(|p| p.n as f32).collect(),
        ));
        let out = Path::new("refs/scenes").join(format!("{name}.exr"));
        write_exr(&out, w, h, &ch).expect("write reference");
        println!(
            "{}: {w}x{h}, {spp} spp, max depth {}, {} dropped, {:.1} s",
            out.display(),
            s(0).max_depth,
            film.dropped() + var_film.dropped(),
            t.elapsed().as_secs_f64()
        );
    }
}
