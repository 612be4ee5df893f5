//! Rays per second of every acceleration backend, single-threaded, on real scenes:
//! `cargo bench --bench rays [-- SCENE ...]` (default: the Cornell box and the kitchen).
//!
//! Three ray sets per scene, made once and shared by every backend: camera rays through a
//! 256x256 grid (coherent), one cosine-distributed bounce from each camera hit (incoherent),
//! and shadow segments from those hits to a light sample. Closest-hit rays go through
//! `World::intersect` (the alpha filter included), shadow segments through
//! `Accel::occluded`. Each timing is the median of 5 runs.

use epbr::accel::{Backend, Ray};
use epbr::math::Frame;
use epbr::math::sampler::Sampler;
use epbr::math::warp::square_to_cosine_hemisphere;
use epbr::render::camera::RayGen;
use epbr::render::lights::LightCtx;
use epbr::render::surface::offset_origin;
use epbr::render::world::World;
use std::path::Path;
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn time<F: FnMut() -> usize>(mut f: F) -> (f64, usize) {
    let mut hits = 0;
    let secs = (0..5)
        .map(|_| {
            let t = Instant::now();
            hits = std::hint::black_box(f());
            t.elapsed().as_secs_f64()
        })
        .collect();
    (median(secs), hits)
}

fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    let scenes = if args.is_empty() {
        vec![
            "scenes/cornell-box".to_string(),
            "scenes/kitchen".to_string(),
        ]
    } else {
        args
    };
    println!(
        "| scene | triangles | backend | build [s] | camera Mrays/s | bounce Mrays/s | shadow Mrays/s |"
    );
    println!("|---|---|---|---|---|---|---|");
    for path in scenes {
        let scene = epbr::loader::load_scene(Path::new(&path)).expect("scene loads");
        // The ray sets, made with the default backend.
        let world = World::new(&scene, Backend::Bvh);
        let rg = RayGen::new(&scene.cameras[0], 256, 256);
        let mut camera = Vec::new();
        let mut bounce = Vec::new();
        let mut shadow = Vec::new();
        for i in 0..256 * 256u32 {
            let mut s = Sampler::new(1, i, 0);
            let j = s.next_2d();
            let ray = rg.ray((i % 256) as f32 + j.x, (i / 256) as f32 + j.y);
            camera.push(ray);
            let Some(h) = world.intersect_surface(&ray, u32::MAX) else {
                continue;
            };
            let n = if h.ng.dot(ray.dir) < 0.0 { h.ng } else { -h.ng };
            let d = Frame::from_normal(n).to_world(square_to_cosine_hemisphere(s.next_2d()));
            bounce.push((
                Ray::new(offset_origin(h.p, h.ng, d), d, f32::INFINITY),
                h.prim,
            ));
            let (u_sel, u) = (s.next_1d(), s.next_2d());
            let ctx = LightCtx {
                p: h.p,
                n,
                transmits: false,
            };
            let group = world.lights.groups().first().copied();
            if let Some(ls) = group.and_then(|g| world.lights.sample(&ctx, g, u_sel, u)) {
                let o = offset_origin(h.p, h.ng, ls.wi);
                let dist = ls.point.map_or(ls.dist, |lp| (lp.p - o).length() * 0.999);
                let to = ls.point.map_or(u32::MAX, |lp| lp.prim);
                shadow.push((Ray::new(o, ls.wi, dist), h.prim, to));
            }
        }
        for backend in Backend::all() {
            let t = Instant::now();
            let w = World::new(&scene, backend);
            let build = t.elapsed().as_secs_f64();
            let (tc, _) = time(|| {
                camera
                    .iter()
                    .filter(|r| w.intersect(r, u32::MAX).is_some())
                    .count()
            });
            let (tb, _) = time(|| {
                bounce
                    .iter()
                    .filter(|(r, skip)| w.intersect(r, *skip).is_some())
                    .count()
            });
            let (ts, _) = time(|| {
                shadow
                    .iter()
                    .filter(|(r, a, b)| {
                        w.accel
                            .occluded(r, |p, b1, b2| p != *a && p != *b && w.accepts(r, p, b1, b2))
                    })
                    .count()
            });
            println!(
                "| {} | {} | {backend:?} | {build:.2} | {:.2} | {:.2} | {:.2} |",
                scene.name,
                scene.triangle_count(),
                camera.len() as f64 / tc / 1e6,
                bounce.len() as f64 / tb / 1e6,
                shadow.len() as f64 / ts / 1e6,
            );
        }
    }
}
