//! Does the wavefront integrator give the scalar path tracer's samples bit for bit?
//! `cargo run --release --example wavefront_exact [-- SCENE ...]` renders each scene (every
//! bundled one by default) at 96x64, 4 spp, with both schedules and the same seed, with and
//! without X, and counts the pixels whose accumulators differ in any bit. Zero is expected
//! while the wavefront mirrors `render/path.rs` exactly; a change to the scalar tracer that
//! is not ported shows up here first (the test suite compares the two statistically).

use epbr::accel::Backend;
use epbr::render::camera::RayGen;
use epbr::render::film::Film;
use epbr::render::world::World;
use epbr::render::{Integrator, RenderSettings, XExtra, render_pass};
use std::path::Path;

fn main() {
    let mut scenes: Vec<String> = std::env::args().skip(1).collect();
    if scenes.is_empty() {
        scenes = [
            "cornell-box",
            "cornell-box-glass",
            "kitchen",
            "living-room",
            "material-spheres",
        ]
        .map(|s| format!("scenes/{s}"))
        .to_vec();
    }
    let mut bad = 0;
    for path in &scenes {
        let scene = epbr::loader::load_scene(Path::new(path)).expect("scene loads");
        let world = World::new(&scene, Backend::default());
        for (want_x, extra) in [
            (true, vec![XExtra::Mirror]),
            (true, vec![]),
            (false, vec![]),
        ] {
            let render = |integrator| {
                let s = RenderSettings {
                    spp: 4,
                    width: 96,
                    height: 64,
                    max_depth: scene.settings.max_depth.unwrap_or(12),
                    integrator,
                    want_x,
                    x_extra: extra.clone(),
                    ..Default::default()
                };
                let rays = RayGen::new(&scene.cameras[0], s.width, s.height);
                let mut film = Film::new(s.width, s.height);
                render_pass(&world, &rays, &s, &mut film, 0, s.spp, &|_| {});
                film
            };
            let (a, b) = (render(Integrator::Path), render(Integrator::Wavefront));
            let differ = a
                .pixels
                .iter()
                .zip(&b.pixels)
                .filter(|(p, q)| {
                    p.n != q.n
                        || p.hits != q.hits
                        || p.sum.map(f64::to_bits) != q.sum.map(f64::to_bits)
                        || p.x.map(f64::to_bits) != q.x.map(f64::to_bits)
                        || p.miss_le.map(f64::to_bits) != q.miss_le.map(f64::to_bits)
                })
                .count();
            println!(
                "{path} want_x={want_x} extra={extra:?}: {differ} of {} pixels differ",
                a.pixels.len()
            );
            bad += differ;
        }
    }
    std::process::exit(if bad == 0 { 0 } else { 1 });
}
