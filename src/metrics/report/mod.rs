//! What `epbr compare` writes: the metric table (terminal), `metrics.json` with every number,
//! the heat-map PNGs and the self-contained `report.html`, for one comparison or a folder.
//! Every file is written atomically, after all numbers are computed; `metrics.json` last.

pub mod heatmap;
pub mod html;

use super::compare::{MaskMetrics, Pair, RELMSE_EPS};
use super::flip::Exposures;
use super::masks::Mask;
use crate::imageio::{OutputError, write_bytes_atomic};
use heatmap::Picture;
use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::{Path, PathBuf};

type Getter = fn(&MaskMetrics) -> Option<f64>;

/// The metrics in table order, by their JSON names.
pub const METRICS: [(&str, Getter); 7] = [
    ("relMSE", |m| m.relmse),
    ("MAE", |m| m.mae),
    ("RMSE", |m| m.rmse),
    ("PSNR", |m| m.psnr),
    ("SSIM", |m| m.ssim),
    ("FLIP", |m| m.flip),
    ("HDR_FLIP", |m| m.hdr_flip),
];

/// A metric for a table: `–` where undefined, `∞` for the PSNR of identical pixels.
pub fn fmt_metric(name: &str, v: Option<f64>, pixels: usize) -> String {
    match (name, v) {
        ("PSNR", None) if pixels > 0 => "∞".into(),
        (_, None) => "–".into(),
        ("PSNR", Some(v)) => format!("{v:.2}"),
        ("SSIM" | "FLIP" | "HDR_FLIP", Some(v)) => format!("{v:.4}"),
        (_, Some(v)) => sig4(v),
    }
}

/// Four significant digits: fixed point between 0.001 and 10000, else scientific.
pub fn sig4(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if (1e-3..1e4).contains(&a) {
        let d = (3 - a.log10().floor() as i32).max(0) as usize;
        format!("{v:.d$}")
    } else {
        format!("{v:.3e}")
    }
}

/// The metric table as text.
pub fn text_table(metrics: &BTreeMap<Mask, MaskMetrics>) -> String {
    let mut s = format!("{:<12} {:>7}", "mask", "pixels");
    for (n, _) in METRICS {
        let _ = write!(s, " {n:>10}");
    }
    s.push('\n');
    for (m, v) in metrics {
        let _ = write!(s, "{:<12} {:>6.1}%", m.name(), 100.0 * v.fraction);
        for (n, get) in METRICS {
            let _ = write!(s, " {:>10}", fmt_metric(n, get(v), v.pixels));
        }
        s.push('\n');
    }
    s
}

/// How the numbers were computed, written into every JSON.
#[derive(serde::Serialize)]
pub struct Definitions {
    pub relmse: String,
    pub tonemap: &'static str,
    pub psnr: &'static str,
    pub ssim: &'static str,
    pub flip: String,
    pub hdr_flip: &'static str,
    pub masks: BTreeMap<Mask, &'static str>,
    pub masked_mean: &'static str,
    pub lpips: &'static str,
}

pub fn definitions(ppd: f32) -> Definitions {
    Definitions {
        relmse: format!("mean over pixels and channels of (x - r)^2 / (r^2 + {RELMSE_EPS}), HDR"),
        tonemap: "clamp to [0, 1], sRGB-encode (as the PNG previews), float, not quantised",
        psnr: "10 log10(1 / MSE) of the tonemapped pair, peak 1, dB; null = identical",
        ssim: "Wang et al. 2004 on the tonemapped pair: Gaussian window sigma 1.5 (11 taps), \
               K1 0.01, K2 0.03, data range 1, population covariance, mirrored border, per \
               channel then averaged; the mean drops the 5-pixel border (as scikit-image)",
        flip: format!("LDR-FLIP of the tonemapped pair at {ppd:.4} pixels per degree"),
        hdr_flip: "HDR-FLIP of the HDR pair: ACES tonemap at exposures from the reference \
                   (see hdr_flip_exposures), per-pixel maximum of the LDR-FLIP maps",
        masks: Mask::EVERY.iter().map(|&m| (m, m.rule())).collect(),
        masked_mean: "a masked number is the mean of the whole image's per-pixel map over the \
                      mask (SSIM: over the mask's pixels inside the 5-pixel border)",
        lpips: "not computed: LPIPS needs learned network weights that cannot be fetched here",
    }
}

/// The last two components of a path (`k4/beauty.exr`), for titles.
fn short_name(p: &Path) -> String {
    let c: Vec<String> = p
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    c[c.len().saturating_sub(2)..].join("/")
}

fn path_string(p: &Path) -> String {
    p.display().to_string()
}

fn io_err(path: &Path, e: std::io::Error) -> OutputError {
    OutputError::Io {
        path: path.to_path_buf(),
        source: e,
    }
}

/// Where one comparison came from.
pub struct Sources<'a> {
    pub image: &'a Path,
    pub reference: &'a Path,
    pub x: Option<&'a Path>,
    pub fit_scale: bool,
    pub ppd: f32,
}

#[derive(serde::Serialize)]
struct PairJson<'a> {
    epbr_version: &'static str,
    image: String,
    reference: String,
    x: Option<String>,
    width: usize,
    height: usize,
    fit_scale: bool,
    scale: f64,
    hdr_flip_exposures: Exposures,
    masks: &'a BTreeMap<Mask, MaskMetrics>,
    files: BTreeMap<&'static str, &'static str>,
    definitions: Definitions,
}

/// The heat maps of a comparison: (file name, what it shows).
pub const PAIR_FILES: [(&str, &str); 8] = [
    ("reference.png", "the reference, tonemapped"),
    ("image.png", "the image (scaled when fitted), tonemapped"),
    (
        "difference.png",
        "relative luminance difference, red brighter, blue darker, +-25 %",
    ),
    ("flip.png", "LDR-FLIP map, magma on [0, 1]"),
    ("hdr_flip.png", "HDR-FLIP map, magma on [0, 1]"),
    ("ssim.png", "1 - SSIM map, magma on [0, 1]"),
    (
        "relmse.png",
        "per-pixel relMSE, viridis, log10 from -5 to 0",
    ),
    ("masks.png", "the masks (only with X)"),
];

fn pictures(p: &Pair) -> html::PairPictures {
    let (w, h) = (p.width, p.height);
    html::PairPictures {
        reference: heatmap::display(&p.reference_ldr, w, h),
        image: heatmap::display(&p.image_ldr, w, h),
        difference: heatmap::signed(&p.image.px, &p.reference.px, w, h),
        flip: heatmap::magma(&p.maps.flip, w, h),
        hdr_flip: heatmap::magma(&p.maps.hdr_flip, w, h),
        ssim: heatmap::ssim_error(&p.maps.ssim, w, h),
        relmse: heatmap::relmse(&p.maps.relmse, w, h),
        masks: heatmap::masks(&p.classes, w, h),
    }
}

/// Write the report of one comparison into `dir`: the PNGs, `report.html`, `metrics.json`.
pub fn write_pair(dir: &Path, p: &Pair, src: &Sources) -> Result<PathBuf, OutputError> {
    std::fs::create_dir_all(dir).map_err(|e| io_err(dir, e))?;
    let pics = pictures(p);
    let mut files = BTreeMap::new();
    let list: [(&str, Option<&Picture>); 8] = [
        ("reference.png", Some(&pics.reference)),
        ("image.png", Some(&pics.image)),
        ("difference.png", Some(&pics.difference)),
        ("flip.png", Some(&pics.flip)),
        ("hdr_flip.png", Some(&pics.hdr_flip)),
        ("ssim.png", Some(&pics.ssim)),
        ("relmse.png", Some(&pics.relmse)),
        ("masks.png", pics.masks.as_ref()),
    ];
    for ((name, pic), (_, what)) in list.into_iter().zip(PAIR_FILES) {
        if let Some(pic) = pic {
            write_bytes_atomic(&dir.join(name), &heatmap::png(pic))?;
            files.insert(name, what);
        }
    }
    let title = short_name(src.image);
    let meta = format!(
        "image <code>{}</code> against reference <code>{}</code>{} · {}×{} · {} · HDR-ꟻLIP \
         exposures {:.2} to {:.2} stops ({})",
        html::esc(&path_string(src.image)),
        html::esc(&path_string(src.reference)),
        src.x
            .map(|x| format!(", masks from <code>{}</code>", html::esc(&path_string(x))))
            .unwrap_or_else(|| ", no X (whole image only)".into()),
        p.width,
        p.height,
        if src.fit_scale {
            format!("image scaled by the fitted {:.6}", p.scale)
        } else {
            "no scale fitted".into()
        },
        p.exposures.start,
        p.exposures.stop,
        p.exposures.count
    );
    let page = html::pair_page(&title, &meta, &p.metrics, &pics);
    write_bytes_atomic(&dir.join("report.html"), page.as_bytes())?;
    files.insert(
        "report.html",
        "the report: images, table and heat maps, self-contained",
    );
    let json = PairJson {
        epbr_version: env!("CARGO_PKG_VERSION"),
        image: path_string(src.image),
        reference: path_string(src.reference),
        x: src.x.map(path_string),
        width: p.width,
        height: p.height,
        fit_scale: src.fit_scale,
        scale: p.scale,
        hdr_flip_exposures: p.exposures,
        masks: &p.metrics,
        files,
        definitions: definitions(src.ppd),
    };
    let path = dir.join("metrics.json");
    write_bytes_atomic(
        &path,
        &serde_json::to_vec_pretty(&json).expect("serialisable"),
    )?;
    Ok(dir.join("report.html"))
}

/// One view of a folder comparison: its numbers and three thumbnails (reference, image, ꟻLIP).
pub struct FolderView {
    pub name: String,
    pub image: PathBuf,
    pub reference: PathBuf,
    pub scale: f64,
    pub exposures: Exposures,
    pub metrics: BTreeMap<Mask, MaskMetrics>,
    pub thumbs: [Picture; 3],
}

/// Statistics of one metric over the views where it is defined.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct Stat {
    pub n: usize,
    pub mean: Option<f64>,
    pub std: Option<f64>,
    pub min: Option<f64>,
    pub max: Option<f64>,
}

impl Stat {
    fn of(values: &[f64]) -> Stat {
        let n = values.len();
        if n == 0 {
            return Stat::default();
        }
        let mean = values.iter().sum::<f64>() / n as f64;
        let var = values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n as f64;
        Stat {
            n,
            mean: Some(mean),
            std: Some(var.sqrt()),
            min: values.iter().copied().reduce(f64::min),
            max: values.iter().copied().reduce(f64::max),
        }
    }
}

/// Every metric of one mask over the views.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Aggregate {
    /// Views where the mask is not empty.
    pub views: usize,
    pub pixels: usize,
    pub metrics: BTreeMap<&'static str, Stat>,
}

/// Aggregate per mask: each metric's mean, std, min, max over the views where the mask is not
/// empty and the metric defined (an infinite PSNR, identical pixels, is left out of its mean).
pub fn aggregate(views: &[FolderView]) -> BTreeMap<Mask, Aggregate> {
    let masks: Vec<Mask> = views
        .first()
        .map(|v| v.metrics.keys().copied().collect())
        .unwrap_or_default();
    masks
        .into_iter()
        .map(|m| {
            let per: Vec<&MaskMetrics> = views
                .iter()
                .filter_map(|v| v.metrics.get(&m))
                .filter(|v| v.pixels > 0)
                .collect();
            let metrics = METRICS
                .iter()
                .map(|(name, get)| {
                    let vals: Vec<f64> = per.iter().filter_map(|v| get(v)).collect();
                    (*name, Stat::of(&vals))
                })
                .collect();
            let agg = Aggregate {
                views: per.len(),
                pixels: per.iter().map(|v| v.pixels).sum(),
                metrics,
            };
            (m, agg)
        })
        .collect()
}

#[derive(serde::Serialize)]
struct ViewJson<'a> {
    name: &'a str,
    image: String,
    reference: String,
    scale: f64,
    hdr_flip_exposures: Exposures,
    masks: &'a BTreeMap<Mask, MaskMetrics>,
}

#[derive(serde::Serialize)]
struct FolderJson<'a> {
    epbr_version: &'static str,
    images: String,
    references: String,
    fit_scale: bool,
    aggregate: &'a BTreeMap<Mask, Aggregate>,
    views: Vec<ViewJson<'a>>,
    definitions: Definitions,
}

/// Write the report of a folder comparison into `dir`: `report.html`, `metrics.json`.
pub fn write_folder(
    dir: &Path,
    images: &Path,
    references: &Path,
    fit_scale: bool,
    ppd: f32,
    views: &[FolderView],
    agg: &BTreeMap<Mask, Aggregate>,
) -> Result<PathBuf, OutputError> {
    std::fs::create_dir_all(dir).map_err(|e| io_err(dir, e))?;
    let meta = format!(
        "images in <code>{}</code> against references in <code>{}</code> · {}",
        html::esc(&path_string(images)),
        html::esc(&path_string(references)),
        if fit_scale {
            "a scale fitted per view"
        } else {
            "no scale fitted"
        }
    );
    let title = short_name(images);
    let page = html::folder_page(&title, &meta, agg, views);
    write_bytes_atomic(&dir.join("report.html"), page.as_bytes())?;
    let json = FolderJson {
        epbr_version: env!("CARGO_PKG_VERSION"),
        images: path_string(images),
        references: path_string(references),
        fit_scale,
        aggregate: agg,
        views: views
            .iter()
            .map(|v| ViewJson {
                name: &v.name,
                image: path_string(&v.image),
                reference: path_string(&v.reference),
                scale: v.scale,
                hdr_flip_exposures: v.exposures,
                masks: &v.metrics,
            })
            .collect(),
        definitions: definitions(ppd),
    };
    write_bytes_atomic(
        &dir.join("metrics.json"),
        &serde_json::to_vec_pretty(&json).expect("serialisable"),
    )?;
    Ok(dir.join("report.html"))
}
