//! How long writing a view's outputs takes against rendering it (issue 11's goal: writing a
//! view is no slower than rendering it), and what the periodic intermediate writes cost.
//!
//! `cargo bench --bench output_write [-- SCENE WIDTH HEIGHT SPP REPS]` (default: the kitchen,
//! 1920x1080, 1 spp, 5 repetitions): renders one view in-process, then writes its outputs
//! REPS times each way (float32, half, intermediate, checkpoint) into a temporary folder and
//! prints medians of wall-clock and CPU seconds (all threads, from /proc/self/stat) with the
//! bytes written and the load average before and after.

use epbr::accel::Backend;
use epbr::output::checkpoint;
use epbr::output::view::{Outputs, ViewWrite, write_view};
use epbr::render::camera::RayGen;
use epbr::render::film::Film;
use epbr::render::world::World;
use epbr::render::{RenderSettings, render_ids, render_pass};
use std::path::Path;
use std::time::Instant;

/// CPU seconds of this process (user + system, all threads).
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let after = stat.rsplit(')').next().unwrap_or("");
    let f: Vec<f64> = after
        .split_whitespace()
        .map(|s| s.parse().unwrap_or(0.0))
        .collect();
    // Fields 14 and 15 of the file (utime, stime) are 12 and 13 after the ")".
    (f.get(11).unwrap_or(&0.0) + f.get(12).unwrap_or(&0.0)) / 100.0
}

fn load() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .unwrap_or_default()
        .split_whitespace()
        .take(3)
        .collect::<Vec<_>>()
        .join(" ")
}

fn bytes(dir: &Path) -> u64 {
    let mut n = 0;
    for e in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let m = e.metadata().unwrap();
        n += if m.is_dir() {
            bytes(&e.path())
        } else {
            m.len()
        };
    }
    n
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn timed(reps: usize, mut f: impl FnMut()) -> (f64, f64) {
    let (mut wall, mut cpu) = (Vec::new(), Vec::new());
    for _ in 0..reps {
        let (t, c) = (Instant::now(), cpu_seconds());
        f();
        wall.push(t.elapsed().as_secs_f64());
        cpu.push(cpu_seconds() - c);
    }
    (median(wall), median(cpu))
}

fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| a != "--bench")
        .collect();
    let arg = |i: usize, d: &str| args.get(i).cloned().unwrap_or_else(|| d.to_string());
    let scene_path = arg(0, concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/kitchen"));
    let (w, h): (u32, u32) = (
        arg(1, "1920").parse().unwrap(),
        arg(2, "1080").parse().unwrap(),
    );
    let spp: u32 = arg(3, "1").parse().unwrap();
    let reps: usize = arg(4, "5").parse().unwrap();
    println!("load average at start: {}", load());
    let scene = epbr::loader::load_scene(Path::new(&scene_path)).expect("scene");
    let world = World::new(&scene, Backend::preferred());
    let settings = RenderSettings {
        width: w,
        height: h,
        spp,
        ..Default::default()
    };
    let rays = RayGen::new(&scene.cameras[0], w, h);
    let mut film = Film::new(w, h);
    let (t, c) = (Instant::now(), cpu_seconds());
    render_ids(&world, &rays, &mut film);
    render_pass(&world, &rays, &settings, &mut film, 0, spp, &|_| {});
    let (render_wall, render_cpu) = (t.elapsed().as_secs_f64(), cpu_seconds() - c);
    println!(
        "{} {w}x{h} {spp} spp, {} threads: render {render_wall:.2} s wall, {render_cpu:.2} CPU-s",
        scene.name,
        rayon::current_num_threads()
    );
    let dir = std::env::temp_dir().join(format!("epbr_bench_output_{}", std::process::id()));
    for (label, what, half) in [
        ("all outputs, float32", Outputs::All, false),
        ("all outputs, --half", Outputs::All, true),
        ("intermediate (beauty)", Outputs::Intermediate, false),
    ] {
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let opts = ViewWrite {
            what,
            want_x: true,
            mirror: false,
            half,
            exposed_ldr: false,
        };
        let (wall, cpu) = timed(reps, || {
            write_view(&dir, &film, &opts).expect("write");
        });
        println!(
            "{label}: {wall:.2} s wall, {cpu:.2} CPU-s (median of {reps}), {:.1} MB ({:.2}x the render's wall time)",
            bytes(&dir) as f64 / 1e6,
            wall / render_wall
        );
    }
    let ck = dir.join("checkpoint.bin");
    let (wall, cpu) = timed(reps, || {
        checkpoint::save(&ck, &film, "{}", true).expect("save")
    });
    println!(
        "checkpoint: {wall:.2} s wall, {cpu:.2} CPU-s, {:.1} MB",
        std::fs::metadata(&ck).unwrap().len() as f64 / 1e6
    );
    let _ = std::fs::remove_dir_all(&dir);
    println!("load average at end: {}", load());
}
