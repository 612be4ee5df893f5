//! `epbr render`: settings resolution, the progressive pass loop with checkpoints, outputs.

use super::JobError;
use super::meta::view_meta;
use crate::accel::Backend;
use crate::imageio::write_bytes_atomic;
use crate::output::view::{self, Outputs, ViewWrite};
use crate::output::{OutputSettings, checkpoint};
use crate::render::camera::RayGen;
use crate::render::film::Film;
use crate::render::world::World;
use crate::render::{Integrator, RenderSettings, render_ids, render_pass};
use crate::scene::Scene;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Largest image side accepted.
pub const MAX_SIDE: u32 = 32768;
/// Largest film accepted: the f64 accumulators of every pixel must fit in this many bytes
/// (16 GiB: an 8K UHD frame, 7680 x 4320, fits).
pub const MAX_FILM_BYTES: u64 = 16 << 30;
/// Largest pixel count, from [`MAX_FILM_BYTES`].
pub const MAX_PIXELS: u64 =
    MAX_FILM_BYTES / std::mem::size_of::<crate::render::film::PixelAccum>() as u64;
/// Largest sample count per pixel accepted.
pub const MAX_SPP: u32 = 1 << 24;

/// What the user asked for; `None` means "from the scene, else the default".
#[derive(Clone, Debug, Default)]
pub struct RenderJob {
    pub scene: PathBuf,
    /// A camera name, "all", or None for the scene's first camera.
    pub camera: Option<String>,
    pub spp: Option<u32>,
    pub width: Option<u32>,
    pub height: Option<u32>,
    pub max_depth: Option<u32>,
    pub seed: Option<u32>,
    pub threads: Option<usize>,
    pub out: Option<PathBuf>,
    pub resume: bool,
    pub pixel_center: bool,
    pub no_x: bool,
    pub integrator: Integrator,
    pub sampler: crate::math::sampler::SamplerKind,
    /// Acceleration backend.
    pub backend: Backend,
    /// Light selection for next-event estimation.
    pub light_sampler: crate::render::lights::LightSampler,
    /// Seconds between checkpoints (and intermediate outputs).
    pub checkpoint_seconds: f64,
    /// Store the channels that allow it as half floats.
    pub half: bool,
    pub quiet: bool,
    /// Optional buffers (`--x-extra mirror`).
    pub x_extra: Vec<crate::render::XExtra>,
    /// `--env`: light the scene with this environment instead of its own.
    pub env: Option<crate::loader::env_arg::EnvSpec>,
}

/// What a finished job did, per view.
#[derive(Clone, Debug)]
pub struct RenderOutcome {
    pub dir: PathBuf,
    pub camera: String,
    pub seconds: f64,
    pub samples_per_second: f64,
    pub dropped: u64,
}

/// Set by the Ctrl-C handler; the pass loop checkpoints and stops when it sees it.
pub static INTERRUPTED: AtomicBool = AtomicBool::new(false);

fn settings_for(job: &RenderJob, scene: &Scene, cam: usize) -> Result<RenderSettings, JobError> {
    let d = RenderSettings::default();
    let c = &scene.cameras[cam];
    let s = &scene.settings;
    let width = job.width.or(s.width).unwrap_or(c.width);
    let height = job.height.or(s.height).unwrap_or(c.height);
    let settings = RenderSettings {
        spp: job.spp.or(s.spp).unwrap_or(d.spp),
        max_depth: job.max_depth.or(s.max_depth).unwrap_or(d.max_depth),
        seed: job.seed.or(s.seed).unwrap_or(d.seed),
        width,
        height,
        integrator: job.integrator,
        sampler: job.sampler,
        accel: job.backend,
        light_sampler: job.light_sampler,
        pixel_center: job.pixel_center,
        want_x: !job.no_x && job.integrator != Integrator::Naive,
        x_extra: job.x_extra.clone(),
        ..d
    };
    if settings.width == 0
        || settings.height == 0
        || settings.width > MAX_SIDE
        || settings.height > MAX_SIDE
        || settings.width as u64 * settings.height as u64 > MAX_PIXELS
    {
        return Err(JobError::Invalid(format!(
            "resolution {}x{} is out of range (each side 1..={MAX_SIDE}, at most {MAX_PIXELS} pixels, whose accumulators take 16 GiB)",
            settings.width, settings.height
        )));
    }
    if settings.spp == 0 || settings.spp > MAX_SPP {
        return Err(JobError::Invalid(format!(
            "--spp {} is out of range (1..={MAX_SPP})",
            settings.spp
        )));
    }
    if settings.max_depth == 0 || settings.max_depth > 1024 {
        return Err(JobError::Invalid(format!(
            "--max-depth {} is out of range (1..=1024)",
            settings.max_depth
        )));
    }
    Ok(settings)
}

fn cameras_for(job: &RenderJob, scene: &Scene) -> Result<Vec<usize>, JobError> {
    match job.camera.as_deref() {
        None => Ok(vec![0]),
        Some("all") => Ok((0..scene.cameras.len()).collect()),
        Some(name) => scene.camera_index(name).map(|i| vec![i]).ok_or_else(|| {
            let names: Vec<&str> = scene.cameras.iter().map(|c| c.name.as_str()).collect();
            JobError::Invalid(format!(
                "the scene has no camera named `{name}`; it has: {}",
                names.join(", ")
            ))
        }),
    }
}

/// Run a render job: every selected camera, each into its own folder.
pub fn run_render(job: &RenderJob) -> Result<Vec<RenderOutcome>, JobError> {
    let t_load = Instant::now();
    let mut scene = crate::loader::load_scene(&job.scene)?;
    if let Some(env) = &job.env {
        crate::loader::env_arg::apply(&mut scene, env)?;
        scene
            .warnings
            .push(format!("environment from --env: {env:?}"));
    }
    if !job.quiet {
        for w in &scene.warnings {
            eprintln!("warning: {w}");
        }
    }
    let cams = cameras_for(job, &scene)?;
    if !job.backend.available() {
        return Err(JobError::Invalid(crate::accel::EMBREE_MISSING.to_string()));
    }
    let base = job
        .out
        .clone()
        .unwrap_or_else(|| Path::new("out").join(&scene.name));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(job.threads.unwrap_or(0))
        .build()
        .map_err(|e| {
            JobError::Invalid(format!(
                "cannot start {} threads: {e}",
                job.threads.unwrap_or(0)
            ))
        })?;
    let world = pool.install(|| World::with_light_sampler(&scene, job.backend, job.light_sampler));
    let load_seconds = t_load.elapsed().as_secs_f64();
    let mut outcomes = Vec::new();
    for &ci in &cams {
        let dir = if cams.len() > 1 {
            base.join(&scene.cameras[ci].name)
        } else {
            base.clone()
        };
        let settings = settings_for(job, &scene, ci)?;
        outcomes.push(
            pool.install(|| render_view(job, &scene, &world, ci, &settings, &dir, load_seconds))?,
        );
    }
    Ok(outcomes)
}

fn progress_bar(job: &RenderJob, total: u64, label: &str) -> indicatif::ProgressBar {
    if job.quiet {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::new(total);
    pb.set_style(
        indicatif::ProgressStyle::with_template(
            "{prefix} [{bar:30}] {percent:>3}% {msg} elapsed {elapsed_precise} left {eta_precise}",
        )
        .unwrap()
        .progress_chars("=> "),
    );
    pb.set_prefix(label.to_string());
    pb
}

fn render_view(
    job: &RenderJob,
    scene: &Scene,
    world: &World,
    ci: usize,
    settings: &RenderSettings,
    dir: &Path,
    load_seconds: f64,
) -> Result<RenderOutcome, JobError> {
    let cam = &scene.cameras[ci];
    std::fs::create_dir_all(dir).map_err(|e| crate::imageio::OutputError::Io {
        path: dir.to_path_buf(),
        source: e,
    })?;
    let rays = RayGen::new(cam, settings.width, settings.height);
    let fingerprint = serde_json::json!({ "scene": scene.name, "env": job.env, "camera": cam.name, "settings": { "seed": settings.seed, "max_depth": settings.max_depth, "width": settings.width, "height": settings.height, "integrator": settings.integrator, "sampler": settings.sampler, "light_sampler": settings.light_sampler, "pixel_center": settings.pixel_center, "want_x": settings.want_x, "lobe_floor": settings.lobe_floor, "rr_depth": settings.rr_depth, "x_extra": settings.x_extra } }).to_string();
    let ckpt = dir.join("checkpoint.bin");
    if job.resume && !ckpt.is_file() {
        let out = OutputSettings { half: job.half };
        if let Some(done) = finished_view(dir, scene, cam, settings, &out) {
            if !job.quiet {
                eprintln!(
                    "{}: already complete in {}, skipped (--resume)",
                    cam.name,
                    dir.display()
                );
            }
            return Ok(done);
        }
    }
    let mut film = match job.resume && ckpt.is_file() {
        true => match checkpoint::load(&ckpt, &fingerprint, settings.want_x)? {
            Some(f) => f,
            None => {
                return Err(JobError::Invalid(format!(
                    "{} was made with other settings (scene, camera, resolution, seed, depth or mode); remove it or render without --resume",
                    ckpt.display()
                )));
            }
        },
        false => Film::new(settings.width, settings.height),
    };
    if film.spp_done == 0 {
        render_ids(world, &rays, &mut film);
    }
    let total = settings.spp as u64 * settings.height as u64;
    let pb = progress_bar(job, total, &cam.name);
    pb.set_position(film.spp_done.min(settings.spp) as u64 * settings.height as u64);
    let start = Instant::now();
    let start_spp = film.spp_done;
    let mut last_write = Instant::now();
    let mut writes = IntermediateWrites::default();
    let interval = Duration::from_secs_f64(job.checkpoint_seconds.max(0.1));
    let out = OutputSettings { half: job.half };
    let mut passes = PassSizer::new(PASS_SECONDS.min(interval.as_secs_f64()));
    while film.spp_done < settings.spp {
        let s0 = film.spp_done;
        let s1 = s0 + passes.next(settings.spp - s0);
        let t_pass = Instant::now();
        render_pass(world, &rays, settings, &mut film, s0, s1, &|rows| {
            pb.inc(rows)
        });
        passes.record(s1 - s0, t_pass.elapsed());
        let done = (film.spp_done - start_spp) as f64 * film.pixels.len() as f64;
        pb.set_message(format!(
            "{:.2} Msamples/s",
            done / start.elapsed().as_secs_f64().max(1e-9) / 1e6
        ));
        let interrupted = INTERRUPTED.load(Ordering::SeqCst);
        if film.spp_done < settings.spp && (interrupted || writes.due(last_write, interval)) {
            let t = Instant::now();
            checkpoint::save(&ckpt, &film, &fingerprint, settings.want_x)?;
            // An interrupted render leaves everything it has; a periodic one only the image.
            let what = if interrupted {
                Outputs::All
            } else {
                Outputs::Intermediate
            };
            let ctx = MetaContext {
                seconds: start.elapsed().as_secs_f64(),
                load_seconds,
                start_spp,
                complete: false,
                writes,
            };
            write_outputs(scene, ci, settings, &out, &film, dir, &ctx, what)?;
            writes.record(t.elapsed());
            last_write = Instant::now();
            if interrupted {
                pb.abandon();
                return Err(JobError::Interrupted(ckpt));
            }
        }
    }
    pb.finish();
    let seconds = start.elapsed().as_secs_f64();
    let ctx = MetaContext {
        seconds,
        load_seconds,
        start_spp,
        complete: true,
        writes,
    };
    let samples_per_second =
        write_outputs(scene, ci, settings, &out, &film, dir, &ctx, Outputs::All)?;
    if ckpt.exists() {
        let _ = std::fs::remove_file(&ckpt);
    }
    Ok(RenderOutcome {
        dir: dir.to_path_buf(),
        camera: cam.name.clone(),
        seconds,
        samples_per_second,
        dropped: film.dropped(),
    })
}

/// With `--resume`, a view whose folder already holds a complete render with these settings
/// (its meta.json says so) is not rendered again, so a multi-camera job interrupted in a
/// later camera loses none of the cameras it finished.
fn finished_view(
    dir: &Path,
    scene: &Scene,
    cam: &crate::scene::Camera,
    settings: &RenderSettings,
    out: &OutputSettings,
) -> Option<RenderOutcome> {
    let meta: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("meta.json")).ok()?).ok()?;
    let same = meta["complete"] == true
        && meta["scene"]["name"] == scene.name.as_str()
        && meta["camera"]["name"] == cam.name.as_str()
        && meta["settings"] == serde_json::to_value(settings).ok()?
        && meta["output"] == serde_json::to_value(out).ok()?
        && dir.join("beauty.exr").is_file()
        && (!settings.want_x || dir.join("x.exr").is_file());
    same.then(|| RenderOutcome {
        dir: dir.to_path_buf(),
        camera: cam.name.clone(),
        seconds: meta["seconds_render"].as_f64().unwrap_or(0.0),
        samples_per_second: meta["samples_per_second"].as_f64().unwrap_or(0.0),
        dropped: meta["dropped_nonfinite_samples"].as_u64().unwrap_or(0),
    })
}

/// Seconds a pass of several samples per pixel should take at most (or the checkpoint
/// interval, if shorter): the pass loop checks for Ctrl-C and for due checkpoints between
/// passes, so this bounds how long either waits.
pub const PASS_SECONDS: f64 = 1.0;

/// How many samples per pixel the next pass renders. A pass of several samples keeps each
/// tile's accumulators in cache across its samples (the film is ~460 bytes per pixel, read
/// and written once per sample and pass); each pixel still gets its samples in order, so the
/// sums, the checkpoints and resuming are the same as with one sample per pass. The first
/// pass is one sample; after it, as many as fit in the target time at the measured speed, at
/// most twice the last pass's count.
#[derive(Clone, Copy, Debug)]
pub struct PassSizer {
    /// Seconds a pass should take at most.
    target: f64,
    /// Samples in the last pass, and the seconds one of them took (None before any pass).
    last: Option<(u32, f64)>,
}

impl PassSizer {
    pub fn new(target_seconds: f64) -> Self {
        PassSizer {
            target: target_seconds,
            last: None,
        }
    }

    /// Samples for the next pass, 1..=remaining (remaining >= 1).
    pub fn next(&self, remaining: u32) -> u32 {
        let k = match self.last {
            None => 1,
            Some((k, per_sample)) => {
                let fit = (self.target / per_sample.max(1e-9)).floor().min(1e6) as u32;
                fit.clamp(1, k.saturating_mul(2))
            }
        };
        k.min(remaining).max(1)
    }

    /// A pass of `samples` took `took`.
    pub fn record(&mut self, samples: u32, took: Duration) {
        self.last = Some((samples.max(1), took.as_secs_f64() / samples.max(1) as f64));
    }
}

/// How often and how long the periodic intermediate outputs (checkpoint, current image and
/// metadata) were written. The interval between them is stretched so that writing takes at
/// most [`MAX_WRITE_SHARE`] of the render's time, however large the image.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct IntermediateWrites {
    pub count: u32,
    pub seconds: f64,
    /// Seconds the last one took.
    #[serde(skip)]
    pub last: f64,
}

/// Largest share of a render's time its intermediate writes may take.
pub const MAX_WRITE_SHARE: f64 = 0.05;

impl IntermediateWrites {
    /// Is the next intermediate write due, `interval` or more since the last one and late
    /// enough that writes stay within their share of the time?
    pub fn due(&self, last_write: Instant, interval: Duration) -> bool {
        let stretched = interval.as_secs_f64().max(self.last / MAX_WRITE_SHARE);
        last_write.elapsed().as_secs_f64() >= stretched
    }

    pub fn record(&mut self, took: Duration) {
        self.count += 1;
        self.last = took.as_secs_f64();
        self.seconds += self.last;
    }
}

/// What meta.json says about the run besides the settings.
struct MetaContext {
    seconds: f64,
    load_seconds: f64,
    start_spp: u32,
    complete: bool,
    writes: IntermediateWrites,
}

/// Write beauty, buffers, previews and, last, the metadata; returns samples per second.
#[allow(clippy::too_many_arguments)]
fn write_outputs(
    scene: &Scene,
    ci: usize,
    settings: &RenderSettings,
    out: &OutputSettings,
    film: &Film,
    dir: &Path,
    ctx: &MetaContext,
    what: Outputs,
) -> Result<f64, JobError> {
    let written = view::write_view(
        dir,
        film,
        &ViewWrite {
            what,
            want_x: settings.want_x,
            mirror: settings.want_mirror(),
            half: out.half,
            exposed_ldr: false,
        },
    )?;
    let samples = (film.spp_done - ctx.start_spp) as f64 * film.pixels.len() as f64;
    let sps = samples / ctx.seconds.max(1e-9);
    let mut meta = view_meta(
        scene,
        ci,
        settings,
        film,
        ctx.seconds,
        ctx.load_seconds,
        sps,
        ctx.complete,
    );
    meta["output"] = serde_json::to_value(out).expect("settings serialise");
    meta["half_channels"] = serde_json::json!({
        "beauty.exr": written.half_beauty,
        "x.exr": written.half_x,
    });
    meta["seconds_write_outputs"] = written.seconds.into();
    meta["intermediate_writes"] = serde_json::to_value(ctx.writes).expect("serialises");
    let text = serde_json::to_string_pretty(&meta).expect("metadata serialises");
    write_bytes_atomic(&dir.join("meta.json"), text.as_bytes())?;
    Ok(sps)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A write that took 1 s delays the next one to 20 s, however short the interval.
    /// One sample first, then as many as fit in a pass, growing at most twofold, never past
    /// the samples left.
    #[test]
    fn passes_fit_their_time() {
        let mut p = PassSizer::new(1.0);
        assert_eq!(p.next(64), 1);
        p.record(1, Duration::from_millis(10));
        assert_eq!(p.next(64), 2, "at most twice the last pass");
        p.record(2, Duration::from_millis(20));
        assert_eq!(p.next(64), 4);
        assert_eq!(p.next(3), 3, "never past the samples left");
        p.record(4, Duration::from_millis(1600));
        assert_eq!(p.next(64), 2, "0.4 s a sample: two fit in a second");
        p.record(2, Duration::from_secs(7));
        assert_eq!(p.next(64), 1, "slow samples: one a pass");
    }

    #[test]
    fn intermediate_writes_keep_their_share() {
        let mut w = IntermediateWrites::default();
        let long_ago = Instant::now() - Duration::from_secs(5);
        assert!(w.due(long_ago, Duration::from_millis(100)));
        w.record(Duration::from_secs(1));
        assert!(!w.due(long_ago, Duration::from_millis(100)));
        assert!(w.due(
            Instant::now() - Duration::from_secs(21),
            Duration::from_millis(100)
        ));
        assert_eq!(w.count, 1);
    }
}
