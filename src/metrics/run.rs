//! `epbr compare`: one image against its reference, or a folder of images against a folder of
//! reference views. Every input is read and checked, and every number computed, before the
//! first output file is written.

use super::compare::{Pair, compare};
use super::folder::{ViewPair, match_views};
use super::input::{CompareError, read_hdr, read_x, same_size};
use super::masks::Classes;
use super::report::{self, FolderView, Sources, heatmap};
use std::path::{Path, PathBuf};

/// What to compare and where to write.
#[derive(Clone, Debug, Default)]
pub struct CompareJob {
    /// The image (or folder of images) being evaluated.
    pub image: PathBuf,
    /// The reference (or folder of reference views).
    pub reference: PathBuf,
    /// The reference's X: a folder holding `x.exr`, or the file. Default: `x.exr` beside the
    /// reference, when there is one. Pair mode only.
    pub x: Option<PathBuf>,
    /// Fit one least-squares scale of the image first.
    pub fit_scale: bool,
    /// Write `metrics.json`, the heat maps and `report.html` here.
    pub report: Option<PathBuf>,
    /// Folder mode: the file name of each view's image inside `IMAGES/NAME/`.
    pub image_name: Option<String>,
    /// Pixels per degree for ꟻLIP.
    pub ppd: f32,
    /// No progress bar.
    pub quiet: bool,
}

/// What a comparison produced: the text to print and the report page, if written.
pub struct CompareOutcome {
    pub text: String,
    pub report: Option<PathBuf>,
    pub warnings: Vec<String>,
}

/// Run `epbr compare`.
pub fn run_compare(job: &CompareJob) -> Result<CompareOutcome, CompareError> {
    match (job.image.is_dir(), job.reference.is_dir()) {
        (true, true) => run_folder(job),
        (false, false) => run_pair(job),
        (a, _) => Err(CompareError::Usage(format!(
            "compare a file with a file or a folder with a folder; {} is a {} and {} a {}",
            job.image.display(),
            if a { "folder" } else { "file" },
            job.reference.display(),
            if a { "file" } else { "folder" }
        ))),
    }
}

/// The X file to use for `reference`: `--x` (a folder or the file), else `x.exr` beside it.
fn resolve_x(reference: &Path, x: Option<&Path>) -> Result<Option<PathBuf>, CompareError> {
    match x {
        Some(p) if p.is_dir() => {
            let f = p.join("x.exr");
            if f.is_file() {
                Ok(Some(f))
            } else {
                Err(super::input::bad(p, "holds no x.exr"))
            }
        }
        Some(p) => Ok(Some(p.to_path_buf())),
        None => Ok(reference
            .parent()
            .map(|d| d.join("x.exr"))
            .filter(|f| f.is_file())),
    }
}

/// Read and compare one pair.
fn load_and_compare(
    image: &Path,
    reference: &Path,
    x: Option<&Path>,
    fit: bool,
    ppd: f32,
) -> Result<Pair, CompareError> {
    let img = read_hdr(image)?;
    let rf = read_hdr(reference)?;
    same_size(
        image,
        (img.width, img.height),
        reference,
        (rf.width, rf.height),
    )?;
    let classes = match x {
        Some(xp) => {
            let xc = read_x(xp)?;
            same_size(xp, (xc.width, xc.height), reference, (rf.width, rf.height))?;
            Classes::from_x(&xc)
        }
        None => Classes(None),
    };
    compare(img, rf, classes, fit, ppd)
}

fn run_pair(job: &CompareJob) -> Result<CompareOutcome, CompareError> {
    if job.image_name.is_some() {
        return Err(CompareError::Usage(
            "--image-name is for folder mode only".into(),
        ));
    }
    let x = resolve_x(&job.reference, job.x.as_deref())?;
    let pair = load_and_compare(
        &job.image,
        &job.reference,
        x.as_deref(),
        job.fit_scale,
        job.ppd,
    )?;
    let mut text = format!(
        "{} against {} ({}x{}{}{})\n",
        job.image.display(),
        job.reference.display(),
        pair.width,
        pair.height,
        match &x {
            Some(x) => format!(", masks from {}", x.display()),
            None => ", no x.exr: whole image only".into(),
        },
        if job.fit_scale {
            format!(", fitted scale {:.6}", pair.scale)
        } else {
            String::new()
        }
    );
    text.push_str(&report::text_table(&pair.metrics));
    let page = match &job.report {
        Some(dir) => {
            let src = Sources {
                image: &job.image,
                reference: &job.reference,
                x: x.as_deref(),
                fit_scale: job.fit_scale,
                ppd: job.ppd,
            };
            Some(report::write_pair(dir, &pair, &src)?)
        }
        None => None,
    };
    Ok(CompareOutcome {
        text,
        report: page,
        warnings: Vec::new(),
    })
}

fn folder_view(v: &ViewPair, job: &CompareJob) -> Result<FolderView, CompareError> {
    let p = load_and_compare(
        &v.image,
        &v.reference,
        v.x.as_deref(),
        job.fit_scale,
        job.ppd,
    )?;
    let (w, h) = (p.width, p.height);
    let t = |pic: heatmap::Picture| heatmap::thumbnail(&pic, 160);
    Ok(FolderView {
        name: v.name.clone(),
        image: v.image.clone(),
        reference: v.reference.clone(),
        scale: p.scale,
        exposures: p.exposures,
        thumbs: [
            t(heatmap::display(&p.reference_ldr, w, h)),
            t(heatmap::display(&p.image_ldr, w, h)),
            t(heatmap::magma(&p.maps.flip, w, h)),
        ],
        metrics: p.metrics,
    })
}

fn run_folder(job: &CompareJob) -> Result<CompareOutcome, CompareError> {
    if job.x.is_some() {
        return Err(CompareError::Usage(
            "--x is for one image: in folder mode each view's masks come from its own x.exr".into(),
        ));
    }
    let (pairs, warnings) = match_views(&job.image, &job.reference, job.image_name.as_deref())?;
    let bar = if job.quiet {
        indicatif::ProgressBar::hidden()
    } else {
        let b = indicatif::ProgressBar::new(pairs.len() as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "comparing {bar:30} {pos}/{len} views, {eta} left {msg}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    };
    let mut views = Vec::with_capacity(pairs.len());
    for v in &pairs {
        bar.set_message(v.name.clone());
        views.push(folder_view(v, job)?);
        bar.inc(1);
    }
    bar.finish_and_clear();
    let masks_known = views.iter().all(|v| v.metrics.len() > 1);
    let agg = report::aggregate(&views);
    let mut text = format!(
        "{} against {}: {} views{}\n",
        job.image.display(),
        job.reference.display(),
        views.len(),
        if masks_known {
            ""
        } else {
            " (some without x.exr: masks only where every view has one)"
        }
    );
    let means = agg
        .iter()
        .map(|(m, a)| {
            let mm = super::compare::MaskMetrics {
                pixels: a.pixels,
                fraction: a.pixels as f64 / agg[&super::masks::Mask::All].pixels.max(1) as f64,
                relmse: a.metrics["relMSE"].mean,
                mae: a.metrics["MAE"].mean,
                rmse: a.metrics["RMSE"].mean,
                psnr: a.metrics["PSNR"].mean,
                ssim: a.metrics["SSIM"].mean,
                flip: a.metrics["FLIP"].mean,
                hdr_flip: a.metrics["HDR_FLIP"].mean,
            };
            (*m, mm)
        })
        .collect();
    text.push_str("mean over views:\n");
    text.push_str(&report::text_table(&means));
    let page = match &job.report {
        Some(dir) => Some(report::write_folder(
            dir,
            &job.image,
            &job.reference,
            job.fit_scale,
            job.ppd,
            &views,
            &agg,
        )?),
        None => None,
    };
    Ok(CompareOutcome {
        text,
        report: page,
        warnings,
    })
}
