//! `epbr compose`: read the buffers (a render folder or a mapping file), compose, write the
//! HDR EXR, its PNG preview and a JSON of the settings, warnings, reflection statistics and
//! timings. Nothing is written until the composition is complete and finite; each file is
//! written atomically.

use super::JobError;
use crate::compose::mapping::{MAPPING_FILE, read_mapping};
use crate::compose::read::read_render_dir;
use crate::compose::{self, Buffers, Composed, Settings};
use crate::imageio::{Channel, exr, preview, write_bytes_atomic};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What the user asked for.
#[derive(Clone, Debug, Default)]
pub struct ComposeJob {
    /// A render folder (x.exr, meta.json, beauty.exr), a folder holding `compose.toml`, or a
    /// mapping file.
    pub input: PathBuf,
    pub settings: Settings,
    /// The EXR to write (default: beside the input, `composed-<mode>[-oracle|-beauty].exr`).
    pub out: Option<PathBuf>,
    pub threads: Option<usize>,
}

/// What a composition wrote and how long it took.
#[derive(Clone, Debug, serde::Serialize)]
pub struct ComposeOutcome {
    pub exr: PathBuf,
    pub png: PathBuf,
    pub json: PathBuf,
    pub width: usize,
    pub height: usize,
    pub seconds_read: f64,
    pub seconds_compose: f64,
    pub seconds_write: f64,
    pub edited_pixels: usize,
    pub reflections: Option<compose::ReflectionStats>,
    pub warnings: Vec<String>,
}

/// Read the buffers `input` names (see [`ComposeJob::input`]); from a render folder, the
/// groups in `needed` (see [`compose::needed`]).
pub fn read_input(input: &Path, needed: &[compose::Ch]) -> Result<Buffers, JobError> {
    let with_beauty = needed.contains(&compose::Ch::Beauty);
    let is_toml = input.extension().is_some_and(|e| e == "toml");
    let buf = if is_toml && input.is_file() {
        read_mapping(input)?
    } else if input.join("x.exr").is_file() {
        read_render_dir(input, needed)?
    } else if input.join(MAPPING_FILE).is_file() {
        read_mapping(&input.join(MAPPING_FILE))?
    } else {
        return Err(JobError::Invalid(format!(
            "{} holds neither x.exr (a render) nor {MAPPING_FILE} (a mapping of separate images; docs/compositor.md)",
            input.display()
        )));
    };
    if with_beauty && !buf.has(compose::Ch::Beauty) {
        return Err(JobError::Invalid(format!(
            "--ssr-source beauty needs the traced image: beauty.exr in a render folder, or `beauty = \"...\"` in the mapping file ({})",
            input.display()
        )));
    }
    Ok(buf)
}

fn default_out(job: &ComposeJob) -> PathBuf {
    let s = &job.settings;
    let mut name = format!("composed-{}", s.mode.name());
    if s.oracle {
        name.push_str("-oracle");
    } else if compose::needs_beauty(s) {
        name.push_str("-beauty");
    }
    let dir = if job.input.is_file() {
        job.input.parent().unwrap_or(Path::new(".")).to_path_buf()
    } else {
        job.input.clone()
    };
    dir.join(format!("{name}.exr"))
}

/// Run a composition job.
pub fn run_compose(job: &ComposeJob) -> Result<ComposeOutcome, JobError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(job.threads.unwrap_or(0))
        .build()
        .map_err(|e| JobError::Invalid(format!("cannot start threads: {e}")))?;
    pool.install(|| run(job))
}

fn run(job: &ComposeJob) -> Result<ComposeOutcome, JobError> {
    compose::check_settings(&job.settings)?;
    let exr_path = job.out.clone().unwrap_or_else(|| default_out(job));
    if exr_path.extension().is_none_or(|e| e != "exr") {
        return Err(JobError::Invalid(format!(
            "--out {}: the composition is an HDR image, give a .exr name (the PNG preview is written beside it)",
            exr_path.display()
        )));
    }
    let t0 = Instant::now();
    let buf = read_input(&job.input, &compose::needed(&job.settings))?;
    let seconds_read = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let c = compose::compose(buf, &job.settings)?;
    let seconds_compose = t1.elapsed().as_secs_f64();
    if let Some(i) = c.rgb.iter().position(|v| !v.is_finite()) {
        return Err(JobError::Invalid(format!(
            "the composition is not finite at pixel ({}, {}): {} (a bug: please report it with the input)",
            i % c.width,
            i / c.width,
            c.rgb[i]
        )));
    }
    let t2 = Instant::now();
    let png = exr_path.with_extension("png");
    let json = exr_path.with_extension("json");
    if let Some(parent) = exr_path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(|e| crate::imageio::OutputError::Io {
            path: parent.to_path_buf(),
            source: e,
        })?;
    }
    let channels = rgb_channels(&c);
    let (w, h) = (c.width as u32, c.height as u32);
    exr::write_exr(&exr_path, w, h, &channels)?;
    preview::write_beauty_png(&png, w, h, &channels)?;
    let seconds_write = t2.elapsed().as_secs_f64();
    let outcome = ComposeOutcome {
        exr: exr_path,
        png,
        json: json.clone(),
        width: c.width,
        height: c.height,
        seconds_read,
        seconds_compose,
        seconds_write,
        edited_pixels: c.edited_pixels,
        reflections: c.reflections,
        warnings: c.warnings,
    };
    let meta = serde_json::json!({
        "composer": { "name": "epbr compose", "version": super::meta::VERSION },
        "input": job.input,
        "settings": job.settings,
        "outcome": outcome,
        "docs": "docs/compositor.md",
    });
    let text = serde_json::to_string_pretty(&meta).expect("metadata serialises");
    write_bytes_atomic(&json, text.as_bytes())?;
    Ok(outcome)
}

fn rgb_channels(c: &Composed) -> Vec<Channel> {
    ["R", "G", "B"]
        .iter()
        .enumerate()
        .map(|(k, n)| Channel::f32(n, c.rgb.iter().map(|v| v[k]).collect()))
        .collect()
}
