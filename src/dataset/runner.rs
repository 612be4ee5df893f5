//! `epbr dataset run`: the views of one shard, grouped by scene. A scene is loaded and its
//! acceleration structure built once; between its views only the camera, the lights and the
//! materials change (`World::into_geometry` / `World::assemble` keep the structure). Every
//! camera of a scene is chosen before any of its views is rendered, so an impossible camera
//! constraint fails before anything of that scene is written. Complete views are skipped;
//! others are rendered, resuming from their checkpoints.

use super::budget::Rule;
use super::job::{self, LoadedJob, Overrides, Shard, SplitBy, SplitName};
use super::random::{self, Stream, ViewRng};
use super::{cameras, layout, render_view, variations};
use crate::accel::Backend;
use crate::app::JobError;
use crate::app::meta::{VERSION, view_meta};
use crate::render::world::World;
use crate::render::{Integrator, RenderSettings};
use serde_json::{Value, json};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Instant;

/// Timing and run-history fields of a view's meta.json: the only ones that differ between
/// two runs of the same job (on one build).
pub const TIMING_FIELDS: [&str; 7] = [
    "seconds_render",
    "seconds_load_and_build",
    "samples_per_second",
    "seconds_write_outputs",
    "intermediate_writes",
    "seconds_view",
    "resumed_from_spp",
];

/// What `epbr dataset run` was asked.
#[derive(Clone, Debug)]
pub struct RunArgs {
    pub job: PathBuf,
    pub shard: Shard,
    pub out: Option<PathBuf>,
    /// Render this view only.
    pub view: Option<u32>,
    pub overrides: Overrides,
    pub threads: Option<usize>,
    pub backend: Backend,
    pub checkpoint_seconds: f64,
    pub quiet: bool,
}

/// What a run did.
#[derive(Clone, Debug, Default)]
pub struct RunOutcome {
    pub out: PathBuf,
    pub rendered: u32,
    pub skipped: u32,
    pub seconds: f64,
}

/// The output folder of a job: `--out`, else `out/<job name>`.
pub fn out_dir(job: &LoadedJob, out: &Option<PathBuf>) -> PathBuf {
    out.clone()
        .unwrap_or_else(|| PathBuf::from("out").join(&job.job.name))
}

/// The fingerprint of view `v`: SHA-256 of the renderer version, the whole job, the
/// overrides and the view index.
pub fn fingerprint(job: &LoadedJob, o: &Overrides, v: u32) -> String {
    let text =
        json!({ "renderer": VERSION, "job": job.job, "overrides": o, "view": v }).to_string();
    layout::sha256_hex(text.as_bytes())
}

/// The fingerprint of the job alone (the same for all its views).
pub fn job_fingerprint(job: &LoadedJob, o: &Overrides) -> String {
    let text = json!({ "renderer": VERSION, "job": job.job, "overrides": o }).to_string();
    layout::sha256_hex(text.as_bytes())
}

/// The split of view `v` of scene entry `i`.
pub fn split_of(job: &LoadedJob, i: usize, v: u32) -> SplitName {
    let j = &job.job;
    let u = match j.split.by {
        SplitBy::Scene => {
            if let Some(s) = j.scenes[i].split {
                return s;
            }
            random::unit(j.seed, &j.scenes[i].path.to_string_lossy())
        }
        SplitBy::View => ViewRng::new(j.seed, v, Stream::Split).next(),
    };
    if u < j.split.train {
        SplitName::Train
    } else if u < j.split.train + j.split.val {
        SplitName::Val
    } else {
        SplitName::Test
    }
}

fn check_overrides(o: &Overrides) -> Result<(), JobError> {
    use crate::app::render_job::{MAX_SIDE, MAX_SPP};
    for (k, v, max) in [
        ("--spp", o.spp, MAX_SPP),
        ("--width", o.width, MAX_SIDE),
        ("--height", o.height, MAX_SIDE),
    ] {
        if let Some(v) = v {
            if v == 0 || v > max {
                return Err(JobError::Invalid(format!(
                    "{k} {v} is out of range (1..={max})"
                )));
            }
        }
    }
    Ok(())
}

fn progress_bars(quiet: bool, total: u64) -> (indicatif::MultiProgress, indicatif::ProgressBar) {
    let multi = indicatif::MultiProgress::new();
    if quiet {
        multi.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    let job = multi.add(indicatif::ProgressBar::new(total));
    job.set_style(
        indicatif::ProgressStyle::with_template(
            "views [{bar:30}] {pos}/{len} {msg} elapsed {elapsed_precise} left {eta_precise}",
        )
        .unwrap()
        .progress_chars("=> "),
    );
    (multi, job)
}

fn view_bar(multi: &indicatif::MultiProgress, v: u32) -> indicatif::ProgressBar {
    let pb = multi.add(indicatif::ProgressBar::new(1));
    pb.set_style(
        indicatif::ProgressStyle::with_template("view {prefix} [{bar:30}] {percent:>3}%")
            .unwrap()
            .progress_chars("=> "),
    );
    pb.set_prefix(format!("{v:06}"));
    pb
}

/// Run (one shard of) a job.
pub fn run(args: &RunArgs) -> Result<RunOutcome, JobError> {
    let t0 = Instant::now();
    let job = job::load(&args.job).map_err(JobError::Invalid)?;
    check_overrides(&args.overrides)?;
    if !args.backend.available() {
        return Err(JobError::Invalid(crate::accel::EMBREE_MISSING.to_string()));
    }
    let total = job.view_count();
    let views: Vec<u32> = match args.view {
        Some(v) if v >= total => {
            return Err(JobError::Invalid(format!(
                "--view {v}: the job has views 0..={}",
                total - 1
            )));
        }
        Some(v) => vec![v],
        None => (0..total).filter(|&v| args.shard.owns(v)).collect(),
    };
    let out = out_dir(&job, &args.out);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads.unwrap_or(0))
        .build()
        .map_err(|e| JobError::Invalid(format!("cannot start the worker threads: {e}")))?;
    let (multi, bar) = progress_bars(args.quiet, views.len() as u64);
    let mut outcome = RunOutcome {
        out: out.clone(),
        ..Default::default()
    };
    let mut manifest: BTreeMap<u32, Value> = BTreeMap::new();
    let manifest_path = layout::shard_manifest(&out, args.shard.index, args.shard.count);
    let rendering_start = Instant::now();
    for (i, _) in job.job.scenes.iter().enumerate() {
        let mine: Vec<u32> = views
            .iter()
            .copied()
            .filter(|&v| job.locate(v).0 == i)
            .collect();
        // Complete views are skipped without loading the scene.
        let mut todo = Vec::new();
        for &v in &mine {
            let dir = layout::view_dir(&out, v);
            match layout::incomplete(&dir, &fingerprint(&job, &args.overrides, v)) {
                None => {
                    let meta: Value = serde_json::from_slice(
                        &std::fs::read(dir.join("meta.json")).unwrap_or_default(),
                    )
                    .unwrap_or(Value::Null);
                    manifest.insert(v, manifest_line_of(&meta, v));
                    outcome.skipped += 1;
                    bar.inc(1);
                }
                Some(_) => todo.push(v),
            }
        }
        if todo.is_empty() {
            continue;
        }
        pool.install(|| {
            render_scene(
                &job,
                args,
                i,
                &todo,
                &out,
                &multi,
                &bar,
                rendering_start,
                &mut manifest,
                &mut outcome,
                &manifest_path,
            )
        })?;
    }
    if args.view.is_none() {
        layout::write_manifest(&manifest_path, &manifest)?;
    }
    bar.finish();
    outcome.seconds = t0.elapsed().as_secs_f64();
    Ok(outcome)
}

/// The manifest line of a complete view, from its meta.json.
pub fn manifest_line_of(meta: &Value, v: u32) -> Value {
    let d = &meta["dataset"];
    json!({
        "view": v,
        "dir": format!("views/{v:06}"),
        "scene": meta["scene"]["name"],
        "scene_path": d["scene_path"],
        "split": d["split"],
        "camera": meta["camera"]["name"],
        "width": meta["camera"]["width"],
        "height": meta["camera"]["height"],
        "spp": meta["spp_done"],
        "stopped_by": d["budget"]["stopped_by"],
        "bytes": meta["files"].as_object().map(|f| f.values().filter_map(|x| x["bytes"].as_u64()).sum::<u64>()),
    })
}

/// The size `render.sizes` draws for view `v` (None without a list).
pub fn view_size(r: &super::job::RenderSection, seed: u32, v: u32) -> Option<(u32, u32)> {
    let sizes = r.sizes.as_ref().filter(|s| !s.is_empty())?;
    let u = ViewRng::new(seed, v, Stream::Size).next();
    let [w, h] = sizes[((u * sizes.len() as f32) as usize).min(sizes.len() - 1)];
    Some((w, h))
}

#[allow(clippy::too_many_arguments)]
fn render_scene(
    job: &LoadedJob,
    args: &RunArgs,
    i: usize,
    todo: &[u32],
    out: &std::path::Path,
    multi: &indicatif::MultiProgress,
    bar: &indicatif::ProgressBar,
    rendering_start: Instant,
    manifest: &mut BTreeMap<u32, Value>,
    outcome: &mut RunOutcome,
    manifest_path: &std::path::Path,
) -> Result<(), JobError> {
    let j = &job.job;
    let scene_path = job.scene_path(i);
    let t_load = Instant::now();
    let mut scene = crate::loader::load_scene(&scene_path)?;
    let base = variations::BaseState::of(&scene);
    let mut geometry = World::new(&scene, args.backend).into_geometry();
    let load_seconds = t_load.elapsed().as_secs_f64();
    let cams = job.cameras(i);
    let size = |c: &crate::scene::Camera, v: u32| {
        let (w, h) = view_size(&j.render, j.seed, v).unwrap_or((
            j.render.width.unwrap_or(c.width),
            j.render.height.unwrap_or(c.height),
        ));
        (
            args.overrides.width.unwrap_or(w),
            args.overrides.height.unwrap_or(h),
        )
    };
    // Every camera first: an impossible constraint fails before a view is written.
    let world = World::assemble(&scene, geometry);
    let mut chosen = Vec::new();
    for &v in todo {
        let (_, k) = job.locate(v);
        let own = &scene.cameras[k as usize % scene.cameras.len()];
        let c = cameras::choose(&world, cams, j.seed, v, k, size(own, v)).map_err(|e| {
            JobError::Invalid(format!(
                "{}: scene {} ({}), view {v}: {e}",
                job.path.display(),
                i,
                scene_path.display()
            ))
        })?;
        chosen.push(c);
    }
    geometry = world.into_geometry();
    let rule = Rule::of(&j.budget, &args.overrides);
    for (&v, chosen) in todo.iter().zip(chosen) {
        let t_view = Instant::now();
        let (_, k) = job.locate(v);
        let fp = fingerprint(job, &args.overrides, v);
        let variation = variations::sample(&base, &j.lighting, &j.materials, j.seed, v);
        variations::apply(&base, &variation, &mut scene);
        scene.cameras.push(chosen.camera.clone());
        let ci = scene.cameras.len() - 1;
        let settings = RenderSettings {
            spp: rule.max_spp(),
            max_depth: j.render.max_depth,
            seed: ViewRng::new(j.seed, v, Stream::RenderSeed).next_u32(),
            width: chosen.camera.width,
            height: chosen.camera.height,
            // The same samples as the scalar tracer, bit for bit, in less time.
            integrator: Integrator::Wavefront,
            accel: args.backend,
            want_x: true,
            ..RenderSettings::default()
        };
        let world = World::assemble(&scene, geometry);
        let pb = view_bar(multi, v);
        let inflight = layout::inflight_dir(out, v);
        let rendered = render_view::render(
            &world,
            &chosen.camera,
            &settings,
            &rule,
            &fp,
            &inflight,
            args.checkpoint_seconds,
            &pb,
        );
        pb.finish_and_clear();
        let rendered = match rendered {
            Ok(r) => r,
            Err(e) => {
                // Interrupted: what is complete so far stays listed.
                if args.view.is_none() {
                    let _ = layout::write_manifest(manifest_path, manifest);
                }
                return Err(e);
            }
        };
        let samples = (rendered.film.spp_done - rendered.resumed_at_spp) as f64
            * rendered.film.pixels.len() as f64;
        let mut meta = view_meta(
            &scene,
            ci,
            &settings,
            &rendered.film,
            rendered.seconds,
            load_seconds,
            samples / rendered.seconds.max(1e-9),
            false,
        );
        meta["dataset"] = json!({
            "name": j.name,
            "view": v,
            "views_total": job.view_count(),
            "scene_entry": i,
            "scene_view": k,
            "scene_path": j.scenes[i].path,
            "split": split_of(job, i, v),
            "fingerprint": fp,
            "job_fingerprint": job_fingerprint(job, &args.overrides),
            "overrides": args.overrides,
            "camera": { "scene_camera": chosen.scene_camera, "attempts": chosen.attempts },
            "variation": variation,
            "budget": { "rule": rule, "stopped_by": rendered.stop, "noise": rendered.noise },
        });
        meta["output"] = json!({ "half": j.render.half });
        meta["intermediate_writes"] = serde_json::to_value(rendered.writes).expect("serialises");
        meta["resumed_from_spp"] = rendered.resumed_at_spp.into();
        geometry = world.into_geometry();
        scene.cameras.pop();
        let dir = layout::view_dir(out, v);
        let mut meta =
            render_view::finish(&dir, &inflight, &rendered, &settings, j.render.half, meta)?;
        meta["seconds_view"] = t_view.elapsed().as_secs_f64().into();
        // seconds_view is known only now: rewrite meta.json with it (still complete; the
        // files it lists are unchanged).
        let text = serde_json::to_string_pretty(&meta).expect("serialises");
        crate::imageio::write_bytes_atomic(&dir.join("meta.json"), text.as_bytes())?;
        manifest.insert(v, manifest_line_of(&meta, v));
        if args.view.is_none() {
            layout::write_manifest(manifest_path, manifest)?;
        }
        outcome.rendered += 1;
        bar.inc(1);
        let hours = rendering_start.elapsed().as_secs_f64() / 3600.0;
        bar.set_message(format!(
            "{:.1} views/h",
            outcome.rendered as f64 / hours.max(1e-9)
        ));
    }
    Ok(())
}
