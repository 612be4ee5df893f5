//! Renders the statistical regression reference of the Cornell box: 128x128, 4096
//! independent samples per pixel, max depth 8, and writes the per-pixel mean and the
//! per-sample variance to refs/cornell-box/epbr_cbox_128_ref.exr (channels R G B and
//! sR sG sB = per-sample variance, plus spp.Y). tests/cornell_box_reference.rs tests new
//! renders against it. Run: `cargo run --release --example make_reference`.

use epbr::accel::Backend;
use epbr::imageio::Channel;
use epbr::imageio::exr::write_exr;
use epbr::math::sampler::SamplerKind;
use epbr::render::camera::RayGen;
use epbr::render::film::Film;
use epbr::render::world::World;
use epbr::render::{RenderSettings, render_pass};
use std::path::Path;

fn main() {
    let (res, spp) = (128u32, 4096u32);
    let scene =
        epbr::loader::load_scene(Path::new("scenes/cornell-box")).expect("Cornell box loads");
    let s = RenderSettings {
        spp,
        max_depth: 8,
        width: res,
        height: res,
        sampler: SamplerKind::Independent,
        want_x: false,
        seed: 0x5eed_0f12,
        ..Default::default()
    };
    let world = World::new(&scene, Backend::default());
    let rays = RayGen::new(&scene.cameras[0], res, res);
    let mut film = Film::new(res, res);
    let t = std::time::Instant::now();
    render_pass(&world, &rays, &s, &mut film, 0, spp, &|_| {});
    let mut ch = Vec::new();
    for (c, n) in ["R", "G", "B"].iter().enumerate() {
        ch.push(Channel::f32(
            n,
            film.pixels.iter().map(|p| p.mean()[c]).collect(),
        ));
    }
    for (c, n) in ["sR", "sG", "sB"].iter().enumerate() {
        ch.push(Channel::f32(
            n,
            film.pixels
                .iter()
                .map(|p| p.var_of_mean()[c] * p.n as f32)
                .collect(),
        ));
    }
    ch.push(Channel::f32(
        "spp.Y",
        film.pixels.iter().map(|p| p.n as f32).collect(),
    ));
    let out = Path::new("refs/cornell-box/epbr_cbox_128_ref.exr");
    write_exr(out, res, res, &ch).expect("write reference");
    println!(
        "wrote {} in {:.1} s",
        out.display(),
        t.elapsed().as_secs_f64()
    );
}
