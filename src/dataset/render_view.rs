//! One view of a dataset: progressive passes until its budget stops it, with checkpoints in
//! its in-flight folder (resumed from there by a rerun), then the view's files, and its
//! meta.json last.

use super::budget::{Rule, Stop};
use super::layout;
use crate::app::JobError;
use crate::app::render_job::{INTERRUPTED, IntermediateWrites};
use crate::imageio::preview::{beauty_preview, write_previews};
use crate::imageio::{OutputError, write_bytes_atomic};
use crate::output::checkpoint;
use crate::output::images;
use crate::output::view::{Outputs, ViewWrite, write_view};
use crate::render::camera::RayGen;
use crate::render::film::Film;
use crate::render::world::World;
use crate::render::{RenderSettings, render_ids, render_pass};
use serde_json::Value;
use std::path::Path;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

/// What rendering a view produced, for its meta.json.
pub struct Rendered {
    pub film: Film,
    pub stop: Stop,
    pub noise: Option<f64>,
    pub seconds: f64,
    pub resumed_at_spp: u32,
    pub writes: IntermediateWrites,
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> JobError + '_ {
    move |e| {
        JobError::Output(OutputError::Io {
            path: path.to_path_buf(),
            source: e,
        })
    }
}

/// Render the view whose in-flight folder is `inflight` (created), resuming from its
/// checkpoint when that was made with the same fingerprint.
#[allow(clippy::too_many_arguments)]
pub fn render(
    world: &World,
    cam: &crate::scene::Camera,
    settings: &RenderSettings,
    rule: &Rule,
    fingerprint: &str,
    inflight: &Path,
    checkpoint_seconds: f64,
    progress: &indicatif::ProgressBar,
) -> Result<Rendered, JobError> {
    std::fs::create_dir_all(inflight).map_err(io(inflight))?;
    let ckpt = inflight.join("checkpoint.bin");
    let rays = RayGen::new(cam, settings.width, settings.height);
    let mut film = match ckpt.is_file() {
        // A checkpoint of other settings (the job changed) is rendered over.
        true => checkpoint::load(&ckpt, fingerprint, settings.want_x)
            .ok()
            .flatten()
            .unwrap_or_else(|| Film::new(settings.width, settings.height)),
        false => Film::new(settings.width, settings.height),
    };
    if film.spp_done == 0 {
        render_ids(world, &rays, &mut film);
    }
    let resumed_at_spp = film.spp_done;
    progress.set_length(rule.max_spp() as u64 * settings.height as u64);
    progress.set_position(film.spp_done as u64 * settings.height as u64);
    let start = Instant::now();
    let mut last_write = Instant::now();
    let mut writes = IntermediateWrites::default();
    let interval = Duration::from_secs_f64(checkpoint_seconds.max(0.1));
    let (stop, noise) = loop {
        if let Some(done) = rule.done(&film) {
            break done;
        }
        let s0 = film.spp_done;
        render_pass(world, &rays, settings, &mut film, s0, s0 + 1, &|rows| {
            progress.inc(rows)
        });
        let interrupted = INTERRUPTED.load(Ordering::SeqCst);
        if interrupted || writes.due(last_write, interval) {
            let t = Instant::now();
            checkpoint::save(&ckpt, &film, fingerprint, settings.want_x)?;
            let beauty = images::beauty_channels(&film);
            write_previews(
                &[beauty_preview(&inflight.join("partial.png"))],
                film.width,
                film.height,
                &beauty,
            )?;
            writes.record(t.elapsed());
            last_write = Instant::now();
            if interrupted {
                return Err(JobError::Interrupted(ckpt));
            }
        }
    };
    Ok(Rendered {
        film,
        stop,
        noise,
        seconds: start.elapsed().as_secs_f64(),
        resumed_at_spp,
        writes,
    })
}

/// Write the finished view into `dir`: an older meta.json goes first (so nothing looks
/// complete while the files change), then the images, then meta.json with the files' sizes
/// and hashes; then the in-flight folder is removed.
pub fn finish(
    dir: &Path,
    inflight: &Path,
    r: &Rendered,
    settings: &RenderSettings,
    half: bool,
    mut meta: Value,
) -> Result<Value, JobError> {
    let meta_path = dir.join("meta.json");
    if meta_path.exists() {
        std::fs::remove_file(&meta_path).map_err(io(&meta_path))?;
    }
    if dir.exists() {
        // Files of an older render of this view that this one would not overwrite.
        for rel in layout::view_files(dir).map_err(io(dir))? {
            let _ = std::fs::remove_file(dir.join(rel));
        }
    }
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let written = write_view(
        dir,
        &r.film,
        &ViewWrite {
            what: Outputs::All,
            want_x: settings.want_x,
            mirror: settings.want_mirror(),
            half,
            exposed_ldr: true,
        },
    )?;
    meta["half_channels"] = serde_json::json!({
        "beauty.exr": written.half_beauty,
        "x.exr": written.half_x,
    });
    meta["exposure"] = serde_json::to_value(written.exposure).expect("serialises");
    meta["seconds_write_outputs"] = written.seconds.into();
    meta["files"] = layout::describe_files(dir)?;
    meta["complete"] = true.into();
    let text = serde_json::to_string_pretty(&meta).expect("serialises");
    write_bytes_atomic(&meta_path, text.as_bytes())?;
    let _ = std::fs::remove_dir_all(inflight);
    Ok(meta)
}
