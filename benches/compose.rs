//! Speed of `epbr compose` at 1920x1080 on the kitchen: `cargo bench --bench compose`
//! (`-- --reps N`, `-- --threads T`, default 5 and 2).
//!
//! The view is rendered once (1 spp, `--x-extra mirror`: only the buffers' layout matters
//! for speed) into `target/bench-compose/kitchen-1080p/` and reused. Each mode is then composed
//! `reps` times in this process through the same library call as the command line
//! (`app::run_compose`: read x.exr (and beauty.exr), compose, write EXR + PNG + JSON). Reported
//! per mode: the medians of the wall-clock and CPU seconds (user + system, from
//! /proc/self/stat: they depend far less on the machine's load than wall-clock does) of the
//! composition alone (`compose::compose` on buffers already in memory, timed apart from the
//! command) and of the whole command, the command's own read and write seconds, and the load
//! average before and after. Results also go to `benches/results/compose_latest.json`.

use epbr::app::{ComposeJob, RenderJob, run_compose, run_render};
use epbr::compose::read::read_render_dir;
use epbr::compose::{Mode, Settings, SsrSource, compose, needed};
use epbr::render::XExtra;
use std::path::{Path, PathBuf};
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// User + system CPU seconds of this process so far.
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // Fields after the command name's closing parenthesis; utime, stime are fields 14, 15.
    let rest = stat.rsplit_once(')').map(|(_, r)| r).unwrap_or("");
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    (ticks(11) + ticks(12)) / 100.0
}

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_default()
}

fn arg(name: &str, default: usize) -> usize {
    let a: Vec<String> = std::env::args().collect();
    a.iter()
        .position(|x| x == name)
        .and_then(|i| a.get(i + 1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn main() {
    let reps = arg("--reps", 5);
    let threads = arg("--threads", 2);
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir: PathBuf = root.join("target/bench-compose/kitchen-1080p");
    if !dir.join("x.exr").is_file() || !dir.join("beauty.exr").is_file() {
        eprintln!(
            "rendering the kitchen at 1920x1080, 1 spp, into {} (once)",
            dir.display()
        );
        run_render(&RenderJob {
            scene: root.join("scenes/kitchen"),
            spp: Some(1),
            width: Some(1920),
            height: Some(1080),
            out: Some(dir.clone()),
            checkpoint_seconds: 1e9,
            quiet: true,
            x_extra: vec![XExtra::Mirror],
            ..Default::default()
        })
        .expect("render the benchmark view");
    }
    let x_mb = std::fs::metadata(dir.join("x.exr"))
        .map(|m| m.len())
        .unwrap_or(0) as f64
        / 1e6;
    let load = load_average();
    println!(
        "kitchen 1920x1080, x.exr {x_mb:.0} MB, {threads} threads, {reps} runs per mode, load average before: {load}"
    );
    println!(
        "| mode | compose [s] | compose, CPU [s] | whole command [s] | whole command, CPU [s] | read [s] | write [s] |"
    );
    println!("|---|---|---|---|---|---|---|");
    let modes = [
        ("exact", Mode::Exact, false, SsrSource::Composed),
        ("layers", Mode::Layers, false, SsrSource::Composed),
        (
            "screen-space",
            Mode::ScreenSpace,
            false,
            SsrSource::Composed,
        ),
        (
            "screen-space --oracle",
            Mode::ScreenSpace,
            true,
            SsrSource::Composed,
        ),
        (
            "screen-space --ssr-source beauty",
            Mode::ScreenSpace,
            false,
            SsrSource::Beauty,
        ),
    ];
    let mut results = vec![];
    for (label, mode, oracle, ssr_source) in modes {
        let job = ComposeJob {
            input: dir.clone(),
            settings: Settings {
                mode,
                oracle,
                ssr_source,
                edits: vec![],
            },
            out: Some(dir.join("bench-out.exr")),
            threads: Some(threads),
        };
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("thread pool");
        // The composition alone, on buffers read once.
        let buf = read_render_dir(&dir, &needed(&job.settings)).expect("read the buffers");
        let (mut alone, mut alone_cpu) = (vec![], vec![]);
        for _ in 0..reps {
            let b = buf.clone();
            let (t, c) = (Instant::now(), cpu_seconds());
            pool.install(|| compose(b, &job.settings)).expect("compose");
            alone.push(t.elapsed().as_secs_f64());
            alone_cpu.push(cpu_seconds() - c);
        }
        drop(buf);
        let (mut comp, mut whole, mut cpu, mut read, mut write) =
            (vec![], vec![], vec![], vec![], vec![]);
        for _ in 0..reps {
            let (t, c) = (Instant::now(), cpu_seconds());
            let o = run_compose(&job).expect("compose");
            whole.push(t.elapsed().as_secs_f64());
            cpu.push(cpu_seconds() - c);
            comp.push(o.seconds_compose);
            read.push(o.seconds_read);
            write.push(o.seconds_write);
        }
        let row = serde_json::json!({
            "mode": label, "compose_s": median(alone), "compose_cpu_s": median(alone_cpu),
            "compose_in_command_s": median(comp), "whole_s": median(whole),
            "whole_cpu_s": median(cpu), "read_s": median(read), "write_s": median(write),
        });
        println!(
            "| {label} | {:.3} | {:.2} | {:.3} | {:.2} | {:.3} | {:.3} |",
            row["compose_s"].as_f64().unwrap(),
            row["compose_cpu_s"].as_f64().unwrap(),
            row["whole_s"].as_f64().unwrap(),
            row["whole_cpu_s"].as_f64().unwrap(),
            row["read_s"].as_f64().unwrap(),
            row["write_s"].as_f64().unwrap()
        );
        results.push(row);
    }
    let out = serde_json::json!({
        "view": "kitchen 1920x1080 (1 spp, --x-extra mirror)", "x_exr_mb": x_mb,
        "threads": threads, "reps": reps, "load_average_before": load,
        "load_average_after": load_average(), "results": results,
    });
    let path = root.join("benches/results/compose_latest.json");
    std::fs::write(&path, serde_json::to_string_pretty(&out).unwrap()).expect("write results");
    println!(
        "load average after: {}; results in {}",
        load_average(),
        path.display()
    );
}
