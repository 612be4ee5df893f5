//! The `epbr` command line: parses arguments into a job and calls the library.

use clap::{Parser, Subcommand};
use epbr::accel::Backend;
use epbr::app::{ComposeJob, JobError, RenderJob, run_compose, run_render};
use epbr::compose::{Mode, Settings, SsrSource};
use epbr::math::sampler::SamplerKind;
use epbr::render::lights::LightSampler;
use epbr::render::{Integrator, XExtra};
use std::path::PathBuf;
use std::process::ExitCode;

/// The scene rendered when none is given.
const DEFAULT_SCENE: &str = "scenes/kitchen";

#[derive(Parser)]
#[command(
    name = "epbr",
    version,
    about = "Physically based path tracer for ePBR materials that writes intrinsic buffers (ground truth for RGB/X)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene: DIR/beauty.exr, beauty.png, x.exr (intrinsic buffers), x/*.png, meta.json.
    Render(RenderArgs),
    /// Measure the error of an image against a reference (or of a folder of images against a
    /// folder of reference views): relMSE, MAE, RMSE, PSNR, SSIM, FLIP and HDR-FLIP, over the
    /// whole image and the masks from the reference's X. See docs/metrics.md.
    Compare(CompareArgs),
    /// Write a scene in another renderer's format (Mitsuba 3 XML: OUT/scene.xml, meshes as
    /// PLY, textures as EXR; the mapping is docs/mitsuba.md).
    Export(ExportArgs),
    /// Recompose an image from intrinsic buffers (a render folder, or separate images mapped
    /// by compose.toml), optionally with material edits; writes an HDR EXR, its PNG preview
    /// and a JSON of settings and timings. Formulas: docs/compositor.md.
    Compose(ComposeArgs),
    /// Generate a paired RGB/X dataset: `run JOB.toml` renders its views (resumable,
    /// sharded), `merge DIR` checks and indexes them. See docs/dataset.md.
    #[command(subcommand)]
    Dataset(DatasetCommand),
}

#[derive(clap::Args)]
struct ComposeArgs {
    /// A render folder (x.exr, meta.json; beauty.exr for --ssr-source beauty), a folder with
    /// compose.toml, or a mapping file (.toml).
    dir: PathBuf,
    /// exact: the identity from the buffers (E, S1, S2, Q); layers: Lem + Ld + Ls + Lt;
    /// screen-space: only N, D, A, R, M, T, ior, ks, E, B, Le and the camera (split-sum
    /// specular with screen-space reflections).
    #[arg(long, value_enum, default_value_t = Mode::Exact)]
    mode: Mode,
    /// Screen-space mode: use the traced mirror radiance Lm (render with --x-extra mirror)
    /// instead of marching the screen, with the same roughness filter.
    #[arg(long)]
    oracle: bool,
    /// Screen-space mode: the image the reflection rays read: `composed` (emission, diffuse
    /// and transmission composed from X) or `beauty` (the traced image).
    #[arg(long, value_enum, default_value_t = SsrSource::Composed)]
    ssr_source: SsrSource,
    /// Material edit, repeatable, applied in order: material=NAME|ID:PARAM=VALUE or
    /// object=NAME|ID:PARAM*=FACTOR, PARAM one of albedo (1 or 3 values), roughness,
    /// metallic, transparency, specular; e.g. --edit material=Floor:albedo=0.8,0.2,0.2.
    /// exact and layers take albedo, metallic, specular (and transparency where T > 0);
    /// screen-space takes every parameter.
    #[arg(long = "edit", value_name = "SPEC")]
    edits: Vec<String>,
    /// Output EXR (the PNG preview and a JSON go beside it). Default:
    /// DIR/composed-<mode>[-oracle|-beauty].exr.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// No warnings or summary.
    #[arg(long, short)]
    quiet: bool,
}

#[derive(Subcommand)]
enum DatasetCommand {
    /// Render the views of a job, or of one shard of it, into DIR/views/NNNNNN/ (complete
    /// views are skipped; interrupted ones resume from their checkpoints).
    Run(DatasetRunArgs),
    /// Check that every view of the job is complete and write DIR/manifest.jsonl,
    /// DIR/dataset.json and the contact sheet DIR/index.html.
    Merge {
        /// The dataset folder (the run's --out).
        dir: PathBuf,
    },
}

#[derive(clap::Args)]
struct DatasetRunArgs {
    /// The job file (TOML; docs/dataset.md, examples/dataset.toml).
    job: PathBuf,
    /// Render shard K of N (views v with v mod N = K; K from 0, as SLURM_ARRAY_TASK_ID with
    /// --array=0-(N-1) or JOB_COMPLETION_INDEX count).
    #[arg(long)]
    shard: Option<String>,
    /// Output folder (default: out/<job name>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Render only view N (the same files a full run makes for it).
    #[arg(long)]
    view: Option<u32>,
    /// Trial override: a fixed number of samples per pixel for every view.
    #[arg(long)]
    spp: Option<u32>,
    /// Trial override: image width.
    #[arg(long)]
    width: Option<u32>,
    /// Trial override: image height.
    #[arg(long)]
    height: Option<u32>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Acceleration structure (as for `render`).
    #[arg(long, value_enum, default_value_t = Backend::preferred())]
    accel: Backend,
    /// Seconds between checkpoints of the view in flight (stretched to at most 5 % of the
    /// time).
    #[arg(long, default_value_t = 30.0)]
    checkpoint_seconds: f64,
    /// No progress bars.
    #[arg(long, short)]
    quiet: bool,
}

#[derive(clap::Args)]
struct CompareArgs {
    /// The HDR image to evaluate (an EXR with R, G, B), or a folder of them (folder mode).
    image: PathBuf,
    /// The reference HDR image (e.g. a render's beauty.exr), or a folder of reference views
    /// (folders holding beauty.exr and x.exr), matched to the images by name.
    reference: PathBuf,
    /// The reference's X (a render folder holding x.exr, or the file) for the masks
    /// background, transparent, specular, diffuse. Default: x.exr beside REFERENCE.
    #[arg(long, value_name = "DIR")]
    x: Option<PathBuf>,
    /// First scale the image by the least-squares fit to the reference (for images without
    /// an absolute scale, e.g. from a network's irradiance).
    #[arg(long)]
    fit_scale: bool,
    /// Write metrics.json, the heat maps and a self-contained report.html into DIR.
    #[arg(long, value_name = "DIR")]
    report: Option<PathBuf>,
    /// Folder mode: the image's file name inside IMAGE/VIEW/ (default: VIEW.exr, or the one
    /// EXR in IMAGE/VIEW/ other than x.exr).
    #[arg(long, value_name = "FILE")]
    image_name: Option<String>,
    /// Pixels per degree of visual angle for FLIP (default: 0.7 m from a 0.7 m wide
    /// 3840-pixel monitor, FLIP's own default).
    #[arg(long, default_value_t = epbr::metrics::flip::PPD)]
    ppd: f32,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum ExportFormat {
    /// Mitsuba 3 XML.
    Mitsuba,
}

#[derive(clap::Args)]
struct ExportArgs {
    /// Target format.
    #[arg(value_enum)]
    format: ExportFormat,
    /// The scene (any SCENE `epbr render` takes).
    scene: PathBuf,
    /// Output folder (created).
    out: PathBuf,
    /// Sampler sample count written into the scene (default: the scene's, else 64).
    #[arg(long)]
    spp: Option<u32>,
    /// Integrator max_depth written into the scene (default: the scene's, else unbounded).
    #[arg(long)]
    max_depth: Option<u32>,
}

fn run_export(a: &ExportArgs) -> Result<(), String> {
    let scene = epbr::loader::load_scene(&a.scene).map_err(|e| e.to_string())?;
    for w in &scene.warnings {
        eprintln!("warning: {w}");
    }
    let opts = epbr::export::mitsuba::ExportOptions {
        spp: a.spp,
        max_depth: a.max_depth,
    };
    let ExportFormat::Mitsuba = a.format;
    let r = epbr::export::mitsuba::export(&scene, &a.out, &opts).map_err(|e| e.to_string())?;
    for n in &r.notes {
        eprintln!("note: not exported exactly: {n}");
    }
    println!(
        "{}: {} meshes, {} textures, {} triangles",
        r.xml.display(),
        r.meshes,
        r.textures,
        scene.triangle_count()
    );
    Ok(())
}

#[derive(clap::Args)]
struct RenderArgs {
    /// A .gltf/.glb/.obj file, a scene file (.toml), a Mitsuba 3 scene (.xml), or a folder
    /// holding scene.toml or one glTF.
    /// Default: the bundled scenes/kitchen (found beside the sources when not in the
    /// current folder).
    scene: Option<PathBuf>,
    /// Camera to render by name, or `all` (one subfolder per camera). Default: the first.
    #[arg(long)]
    camera: Option<String>,
    /// Samples per pixel (default: the scene's, else 64).
    #[arg(long)]
    spp: Option<u32>,
    /// Image width in pixels (default: the scene's or the camera's).
    #[arg(long)]
    width: Option<u32>,
    /// Image height in pixels.
    #[arg(long)]
    height: Option<u32>,
    /// Path segments including the camera ray, as Mitsuba counts them: 1 = emitters only,
    /// 2 = direct light (default: the scene's, else 64).
    #[arg(long)]
    max_depth: Option<u32>,
    /// Random seed; the image is a pure function of scene, settings and seed.
    #[arg(long)]
    seed: Option<u32>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Output folder (default: out/<scene name>/).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Continue an interrupted render from DIR/checkpoint.bin.
    #[arg(long)]
    resume: bool,
    /// Every sample of a pixel uses the pixel-centre ray (the buffer identity then holds on
    /// every pixel to float rounding).
    #[arg(long)]
    pixel_center: bool,
    /// Render the image only, without the intrinsic buffers.
    #[arg(long)]
    no_x: bool,
    /// Integrator: `wavefront` (the default: the path tracer scheduled as batches of paths
    /// through stages, faster), `path` (the scalar path tracer, NEE + MIS, the reference: the
    /// same samples bit for bit) or `naive` (BSDF sampling only, a cross-check).
    #[arg(long, value_enum, default_value_t = Integrator::Wavefront)]
    integrator: Integrator,
    /// Random numbers: `sobol` (Owen-scrambled Sobol pairs, lower error) or `independent`.
    #[arg(long, value_enum, default_value_t = SamplerKind::Sobol)]
    sampler: SamplerKind,
    /// Light selection for next-event estimation: `tree` (at every vertex one light sample
    /// from a light hierarchy over lamps and emissive surfaces and one from sun and sky) or
    /// `power` (one sample, every light in proportion to its power: the former rule, for
    /// comparisons).
    #[arg(long, value_enum, default_value_t = LightSampler::Tree)]
    light_sampler: LightSampler,
    /// Acceleration structure: `wide` (8-wide BVH, SIMD traversal), `bvh` (obvhs CWBVH),
    /// `bvh2` (binary BVH) or `embree` (builds with the `embree` feature only). Default:
    /// embree where built in, else wide.
    #[arg(long, value_enum, default_value_t = Backend::preferred())]
    accel: Backend,
    /// Seconds between checkpoints and intermediate outputs (checkpoint.bin, beauty.exr,
    /// beauty.png, meta.json; the interval is stretched so that they take at most 5 % of the
    /// time, and meta.json counts them).
    #[arg(long, default_value_t = 30.0)]
    checkpoint_seconds: f64,
    /// Store the channels whose content allows it as half floats (radiance, normals,
    /// material parameters, alpha; depth, distance, variance, spp and ids stay full): x.exr
    /// shrinks by about half. meta.json lists the half channels.
    #[arg(long)]
    half: bool,
    /// No progress bar or warnings.
    #[arg(long, short)]
    quiet: bool,
    /// Optional buffers, repeatable: `mirror` writes `Lm.R..B` into x.exr (the radiance
    /// arriving at the first hit along the mirror direction: `epbr compose --oracle` needs
    /// it; one more path per sample).
    #[arg(long, value_enum)]
    x_extra: Vec<XExtra>,
    /// Light the scene with an environment instead of its own: `constant:R,G,B` (uniform
    /// radiance) or `FILE.exr[:ROTATION_DEG[:SCALE]]` (equirectangular, +Y up, centre column
    /// looking down -Z, turned about +Y counter-clockwise seen from above, as the scene file's
    /// `rotation_deg`). Useful for bare models that bring no light.
    #[arg(long, value_name = "SPEC")]
    env: Option<epbr::loader::env_arg::EnvSpec>,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Compare(a) => compare(a),
        Command::Compose(a) => compose(a),
        Command::Dataset(c) => dataset(c),
        Command::Export(a) => match run_export(&a) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(1)
            }
        },
        Command::Render(a) => {
            let job = RenderJob {
                scene: a.scene.unwrap_or_else(default_scene),
                camera: a.camera,
                spp: a.spp,
                width: a.width,
                height: a.height,
                max_depth: a.max_depth,
                seed: a.seed,
                threads: a.threads,
                out: a.out,
                resume: a.resume,
                pixel_center: a.pixel_center,
                no_x: a.no_x,
                integrator: a.integrator,
                sampler: a.sampler,
                backend: a.accel,
                light_sampler: a.light_sampler,
                checkpoint_seconds: a.checkpoint_seconds,
                half: a.half,
                quiet: a.quiet,
                x_extra: a.x_extra,
                env: a.env,
            };
            let _ = ctrlc_handler();
            match run_render(&job) {
                Ok(outs) => {
                    for o in outs {
                        println!(
                            "{}: {} in {:.2} s, {:.2} Msamples/s{}",
                            o.camera,
                            o.dir.display(),
                            o.seconds,
                            o.samples_per_second / 1e6,
                            if o.dropped > 0 {
                                format!(", {} non-finite samples dropped", o.dropped)
                            } else {
                                String::new()
                            }
                        );
                    }
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::from(if matches!(e, JobError::Interrupted(_)) {
                        130
                    } else {
                        1
                    })
                }
            }
        }
    }
}

fn dataset(c: DatasetCommand) -> ExitCode {
    let fail = |e: JobError| {
        eprintln!("error: {e}");
        ExitCode::from(if matches!(e, JobError::Interrupted(_)) {
            130
        } else {
            1
        })
    };
    match c {
        DatasetCommand::Merge { dir } => match epbr::dataset::merge(&dir) {
            Ok(m) => {
                println!(
                    "{}: {} views ({}), {:.1} MB per view; manifest.jsonl, dataset.json, index.html",
                    dir.display(),
                    m.views,
                    m.splits
                        .iter()
                        .map(|(k, v)| format!("{k} {v}"))
                        .collect::<Vec<_>>()
                        .join(", "),
                    m.bytes as f64 / m.views.max(1) as f64 / 1e6
                );
                ExitCode::SUCCESS
            }
            Err(e) => fail(e),
        },
        DatasetCommand::Run(a) => {
            let shard = match a.shard.as_deref().map(epbr::dataset::job::Shard::parse) {
                None => epbr::dataset::job::Shard::ALL,
                Some(Ok(s)) => s,
                Some(Err(e)) => return fail(JobError::Invalid(e)),
            };
            let args = epbr::dataset::RunArgs {
                job: a.job,
                shard,
                out: a.out,
                view: a.view,
                overrides: epbr::dataset::job::Overrides {
                    spp: a.spp,
                    width: a.width,
                    height: a.height,
                },
                threads: a.threads,
                backend: a.accel,
                checkpoint_seconds: a.checkpoint_seconds,
                quiet: a.quiet,
            };
            let _ = ctrlc_handler();
            match epbr::dataset::run(&args) {
                Ok(o) => {
                    println!(
                        "{}: {} views rendered, {} already complete, in {:.1} s",
                        o.out.display(),
                        o.rendered,
                        o.skipped,
                        o.seconds
                    );
                    ExitCode::SUCCESS
                }
                Err(e) => fail(e),
            }
        }
    }
}

fn compare(a: CompareArgs) -> ExitCode {
    let job = epbr::metrics::CompareJob {
        image: a.image,
        reference: a.reference,
        x: a.x,
        fit_scale: a.fit_scale,
        report: a.report,
        image_name: a.image_name,
        ppd: a.ppd,
        quiet: a.quiet,
    };
    match epbr::metrics::run_compare(&job) {
        Ok(out) => {
            for w in &out.warnings {
                eprintln!("warning: {w}");
            }
            print!("{}", out.text);
            if let Some(p) = out.report {
                println!("report: {}", p.display());
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn compose(a: ComposeArgs) -> ExitCode {
    let job = ComposeJob {
        input: a.dir,
        settings: Settings {
            mode: a.mode,
            oracle: a.oracle,
            ssr_source: a.ssr_source,
            edits: a.edits,
        },
        out: a.out,
        threads: a.threads,
    };
    match run_compose(&job) {
        Ok(o) => {
            if !a.quiet {
                for w in &o.warnings {
                    eprintln!("warning: {w}");
                }
                println!(
                    "{}: {}x{} composed in {:.3} s (read {:.3} s, write {:.3} s){}",
                    o.exr.display(),
                    o.width,
                    o.height,
                    o.seconds_compose,
                    o.seconds_read,
                    o.seconds_write,
                    if o.edited_pixels > 0 {
                        format!(", {} pixels edited", o.edited_pixels)
                    } else {
                        String::new()
                    }
                );
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}

/// The bundled default scene, relative to the current folder or else to the sources.
fn default_scene() -> PathBuf {
    let here = PathBuf::from(DEFAULT_SCENE);
    if here.exists() {
        here
    } else {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(DEFAULT_SCENE)
    }
}

/// Ctrl-C (SIGINT), SIGTERM and SIGHUP finish the current pass, save a checkpoint and exit
/// 130; a second signal quits at once.
fn ctrlc_handler() -> Result<(), ctrlc::Error> {
    ctrlc::set_handler(|| {
        if epbr::app::render_job::INTERRUPTED.swap(true, std::sync::atomic::Ordering::SeqCst) {
            std::process::exit(130);
        }
        eprintln!("\ninterrupt: saving a checkpoint after this pass (Ctrl-C again to quit now)");
    })
}
