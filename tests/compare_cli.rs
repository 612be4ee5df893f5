//! `epbr compare` through the command line: the HTML report in headless Chromium, folder mode
//! and its aggregate, --fit-scale, and every kind of bad input (a clear error naming the file,
//! a non-zero exit, nothing written).

mod support;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use support::{synthetic, tools};

const W: usize = 64;
const H: usize = 48;

fn epbr(args: &[&Path]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_epbr"))
        .arg("compare")
        .arg("-q")
        .args(args)
        .output()
        .expect("run epbr compare")
}

fn p(s: &str) -> PathBuf {
    PathBuf::from(s)
}

fn json(path: &Path) -> Value {
    serde_json::from_slice(
        &std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())),
    )
    .unwrap()
}

/// A render-like view folder: beauty.exr and x.exr.
fn view(dir: &Path, case: Option<&str>) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let r = synthetic::reference(W, H);
    let px = match case {
        Some(c) => synthetic::degrade(&r, W, H, c),
        None => r,
    };
    synthetic::write_rgb(&dir.join("beauty.exr"), W, H, &px);
    synthetic::write_x(&dir.join("x.exr"), W, H);
    dir.join("beauty.exr")
}

fn fresh(name: &str) -> PathBuf {
    let d = tools::artifacts_dir(&format!("compare_cli/{name}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn report_page_loads_in_chromium_with_every_image() {
    let d = fresh("report");
    let reference = view(&d.join("ref"), None);
    let image = d.join("noisy.exr");
    synthetic::write_rgb(
        &image,
        W,
        H,
        &synthetic::degrade(&synthetic::reference(W, H), W, H, "noise"),
    );
    let report = d.join("report");
    // x.exr is found beside the reference without --x.
    let out = epbr(&[&image, &reference, &p("--report"), &report]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("masks from") && text.contains("specular"),
        "{text}"
    );
    for f in [
        "report.html",
        "metrics.json",
        "flip.png",
        "hdr_flip.png",
        "ssim.png",
        "relmse.png",
        "difference.png",
        "masks.png",
    ] {
        assert!(report.join(f).is_file(), "no {f}");
    }
    let m = json(&report.join("metrics.json"));
    assert_eq!(m["masks"]["all"]["pixels"].as_u64(), Some((W * H) as u64));
    let parts: u64 = ["background", "transparent", "specular", "diffuse"]
        .iter()
        .map(|k| m["masks"][k]["pixels"].as_u64().unwrap())
        .sum();
    assert_eq!(parts, (W * H) as u64, "the masks partition the pixels");
    // Self-contained: nothing but data URIs.
    let html = std::fs::read_to_string(report.join("report.html")).unwrap();
    assert!(
        !html.contains("src=\"http") && !html.contains("src=\"file"),
        "external resource in the page"
    );
    let page = tools::assert_page_ok(&report.join("report.html"), "compare/report", 12);
    let imgs = page.json["images"].as_array().unwrap();
    assert!(
        imgs.iter().any(|i| i["w"].as_u64() == Some(W as u64)),
        "the images are full size"
    );
}

#[test]
fn folder_mode_aggregates_per_mask_over_views() {
    let d = fresh("folder");
    let (refs, imgs) = (d.join("refs"), d.join("preds"));
    view(&refs.join("kitchen/cam0"), None);
    view(&refs.join("kitchen/cam1"), None);
    // Two naming styles: NAME.exr and NAME/<the one EXR>.
    std::fs::create_dir_all(imgs.join("kitchen/cam1")).unwrap();
    let r = synthetic::reference(W, H);
    synthetic::write_rgb(
        &imgs.join("kitchen/cam0.exr"),
        W,
        H,
        &synthetic::degrade(&r, W, H, "noise"),
    );
    synthetic::write_rgb(
        &imgs.join("kitchen/cam1/composed.exr"),
        W,
        H,
        &synthetic::degrade(&r, W, H, "blur_bias"),
    );
    let report = d.join("report");
    let out = epbr(&[&imgs, &refs, &p("--report"), &report]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let m = json(&report.join("metrics.json"));
    let views = m["views"].as_array().unwrap();
    assert_eq!(views.len(), 2);
    assert_eq!(views[0]["name"], "kitchen/cam0");
    // Each view's numbers equal a pair comparison of the same files.
    let single = d.join("single");
    let out = epbr(&[
        &imgs.join("kitchen/cam1/composed.exr"),
        &refs.join("kitchen/cam1/beauty.exr"),
        &p("--report"),
        &single,
    ]);
    assert!(out.status.success());
    let s = json(&single.join("metrics.json"));
    assert_eq!(views[1]["masks"], s["masks"]);
    // The aggregate is the mean of the views, per mask and metric.
    for mask in ["all", "transparent", "specular", "diffuse"] {
        for k in ["relMSE", "PSNR", "SSIM", "FLIP", "HDR_FLIP"] {
            let vals: Vec<f64> = views
                .iter()
                .map(|v| v["masks"][mask][k].as_f64().unwrap())
                .collect();
            let mean = vals.iter().sum::<f64>() / 2.0;
            let agg = m["aggregate"][mask]["metrics"][k]["mean"].as_f64().unwrap();
            assert!(
                (agg - mean).abs() <= 1e-12 * mean.abs().max(1.0),
                "{mask}/{k}: {agg} vs {mean}"
            );
        }
    }
    assert_eq!(m["aggregate"]["background"]["metrics"]["FLIP"]["n"], 2);
    tools::assert_page_ok(&report.join("report.html"), "compare/folder_report", 6);
}

#[test]
fn fit_scale_removes_a_global_scale() {
    let d = fresh("fit");
    let reference = view(&d.join("ref"), None);
    let image = d.join("half.exr");
    let half: Vec<_> = synthetic::reference(W, H)
        .iter()
        .map(|c| c.map(|v| v * 0.5))
        .collect();
    synthetic::write_rgb(&image, W, H, &half);
    let (a, b) = (d.join("plain"), d.join("fitted"));
    assert!(
        epbr(&[&image, &reference, &p("--report"), &a])
            .status
            .success()
    );
    assert!(
        epbr(&[&image, &reference, &p("--fit-scale"), &p("--report"), &b])
            .status
            .success()
    );
    let (a, b) = (json(&a.join("metrics.json")), json(&b.join("metrics.json")));
    assert!(
        (b["scale"].as_f64().unwrap() - 2.0).abs() < 1e-6,
        "{}",
        b["scale"]
    );
    assert!(a["masks"]["all"]["relMSE"].as_f64().unwrap() > 0.05);
    assert!(b["masks"]["all"]["relMSE"].as_f64().unwrap() < 1e-10);
    assert_eq!(b["masks"]["all"]["FLIP"].as_f64(), Some(0.0));
}

/// Run a compare that must fail: non-zero exit, the message names `names`, no report written.
fn must_fail(d: &Path, args: &[&Path], names: &[&str]) {
    let report = d.join("must-not-exist");
    let mut all: Vec<&Path> = args.to_vec();
    all.push(Path::new("--report"));
    all.push(&report);
    let out = epbr(&all);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "succeeded: {args:?}");
    assert!(err.starts_with("error: "), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    for n in names {
        assert!(err.contains(n), "error does not name {n:?}: {err}");
    }
    assert!(
        !report.exists(),
        "a failed compare wrote {}",
        report.display()
    );
}

#[test]
fn bad_input_is_a_clear_error_and_writes_nothing() {
    let d = fresh("bad");
    let reference = view(&d.join("ref"), None);
    let good = d.join("good.exr");
    synthetic::write_rgb(&good, W, H, &synthetic::reference(W, H));

    must_fail(
        &d,
        &[&d.join("nope.exr"), &reference],
        &["nope.exr", "no such file"],
    );

    let png = d.join("pred.png");
    image::save_buffer(
        &png,
        &vec![128u8; W * H * 3],
        W as u32,
        H as u32,
        image::ColorType::Rgb8,
    )
    .unwrap();
    must_fail(&d, &[&png, &reference], &["pred.png", "PNG", "HDR"]);

    let small = d.join("small.exr");
    synthetic::write_rgb(&small, W / 2, H, &synthetic::reference(W / 2, H));
    must_fail(&d, &[&small, &reference], &["small.exr", "32x48", "64x48"]);

    let mut nan = synthetic::reference(W, H);
    nan[W * 3 + 5][1] = f32::NAN;
    let nanp = d.join("nan.exr");
    synthetic::write_rgb(&nanp, W, H, &nan);
    must_fail(
        &d,
        &[&nanp, &reference],
        &["nan.exr", "channel G", "(5, 3)"],
    );

    let mut inf = synthetic::reference(W, H);
    inf[0][0] = f32::INFINITY;
    let infp = d.join("inf.exr");
    synthetic::write_rgb(&infp, W, H, &inf);
    must_fail(&d, &[&good, &infp], &["inf.exr", "non-finite"]);

    let gray = d.join("gray.exr");
    epbr::imageio::exr::write_exr(
        &gray,
        W as u32,
        H as u32,
        &[epbr::imageio::Channel::f32("Y", vec![0.5; W * H])],
    )
    .unwrap();
    must_fail(&d, &[&gray, &reference], &["gray.exr", "no channel R"]);

    let bad_x = d.join("badx");
    std::fs::create_dir_all(&bad_x).unwrap();
    epbr::imageio::exr::write_exr(
        &bad_x.join("x.exr"),
        W as u32,
        H as u32,
        &[epbr::imageio::Channel::f32("alpha.A", vec![1.0; W * H])],
    )
    .unwrap();
    must_fail(
        &d,
        &[&good, &reference, &p("--x"), &bad_x],
        &["x.exr", "T.Y", "M.Y", "R.Y"],
    );
    must_fail(
        &d,
        &[&good, &reference, &p("--x"), &d.join("ref-missing")],
        &["ref-missing"],
    );

    // Folder mode: a view without an image, and a folder against a file.
    let (refs, preds) = (d.join("refs"), d.join("preds"));
    view(&refs.join("v0"), None);
    view(&refs.join("v1"), None);
    std::fs::create_dir_all(&preds).unwrap();
    synthetic::write_rgb(&preds.join("v0.exr"), W, H, &synthetic::reference(W, H));
    must_fail(&d, &[&preds, &refs], &["preds", "v1"]);
    must_fail(
        &d,
        &[&refs, &refs],
        &["beauty.exr", "reference itself", "--image-name"],
    );
    must_fail(&d, &[&preds, &reference], &["folder", "file"]);
}

/// The metrics need only images: no module of theirs names the tracer, the scene, the
/// loaders, the acceleration structures or the render job.
#[test]
fn metrics_module_depends_only_on_images() {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    let mut files = Vec::new();
    walk(&tools::root().join("src/metrics"), &mut files);
    assert!(files.len() >= 10);
    for f in files {
        let src = std::fs::read_to_string(&f).unwrap();
        for m in [
            "render", "scene", "loader", "accel", "app", "output", "bsdf",
        ] {
            assert!(
                !src.contains(&format!("crate::{m}")),
                "{} uses crate::{m}",
                f.display()
            );
        }
    }
}
