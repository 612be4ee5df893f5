//! `epbr compare`'s numbers agree with the reference implementations, on synthetic pairs
//! (noise, blur and bias, clipped and tinted highlights) with X masks:
//! - SSIM with scikit-image's `structural_similarity` (Wang 2004 settings), per mask;
//! - LDR-ꟻLIP and HDR-ꟻLIP with NVIDIA's `flip-evaluator`, to 1e-4 on mean values, per mask,
//!   and the HDR exposure range exactly;
//! - RMSE and MAE of the HDR pair and PSNR of the tonemapped pair with `oiiotool --diff`;
//! - relMSE, MAE, RMSE and PSNR per mask with the project's `scripts/compare.py`.
//!
//! The reference numbers come from tests/support/metrics_reference.py in the venv that
//! scripts/test.sh sets up.

mod support;
use serde_json::Value;
use std::path::Path;
use std::process::Command;
use support::{synthetic, tools};

const W: usize = 96;
const H: usize = 72;
const MASKS: [&str; 5] = ["all", "background", "transparent", "specular", "diffuse"];

fn epbr_compare(args: &[&std::ffi::OsStr]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_epbr"))
        .arg("compare")
        .args(args)
        .output()
        .expect("run epbr compare")
}

/// `oiiotool --diff A B`: (mean error, RMS error, peak SNR).
fn oiio_diff(a: &Path, b: &Path) -> (f64, f64, f64) {
    let out = Command::new(tools::oiiotool())
        .arg("--diff")
        .arg(a)
        .arg(b)
        .output()
        .expect("run oiiotool");
    // oiiotool exits 1 when the images differ: that is the expected case here.
    let text = String::from_utf8_lossy(&out.stdout);
    let field = |key: &str| -> f64 {
        text.lines()
            .find_map(|l| l.trim().strip_prefix(key))
            .and_then(|r| r.trim().trim_start_matches('=').split_whitespace().next())
            .and_then(|v| v.parse().ok())
            .unwrap_or_else(|| panic!("no {key:?} in oiiotool output:\n{text}"))
    };
    (field("Mean error"), field("RMS error"), field("Peak SNR"))
}

fn num(v: &Value) -> Option<f64> {
    v.as_f64()
}

fn check_case(case: &str) -> [f64; 3] {
    let dir = tools::artifacts_dir(&format!("metrics_reference/{case}"));
    let reference = synthetic::reference(W, H);
    let image = synthetic::degrade(&reference, W, H, case);
    let (rp, ip, xp) = (
        dir.join("reference.exr"),
        dir.join("image.exr"),
        dir.join("x.exr"),
    );
    synthetic::write_rgb(&rp, W, H, &reference);
    synthetic::write_rgb(&ip, W, H, &image);
    synthetic::write_x(&xp, W, H);
    let report = dir.join("report");
    let out = epbr_compare(&[
        ip.as_os_str(),
        rp.as_os_str(),
        "--x".as_ref(),
        xp.as_os_str(),
        "--report".as_ref(),
        report.as_os_str(),
    ]);
    assert!(
        out.status.success(),
        "epbr compare failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let ours: Value =
        serde_json::from_slice(&std::fs::read(report.join("metrics.json")).unwrap()).unwrap();

    tools::run(
        &tools::python(),
        &[
            tools::root()
                .join("tests/support/metrics_reference.py")
                .as_os_str(),
            ip.as_os_str(),
            rp.as_os_str(),
            xp.as_os_str(),
            dir.as_os_str(),
        ],
    );
    let theirs: Value =
        serde_json::from_slice(&std::fs::read(dir.join("reference.json")).unwrap()).unwrap();

    // Worst differences seen, for the log: SSIM, FLIP, HDR-FLIP.
    let mut worst = [0.0f64; 3];
    for m in MASKS {
        let (o, t) = (&ours["masks"][m], &theirs["masks"][m]);
        assert_eq!(o["pixels"], t["pixels"], "{case}/{m}: mask sizes differ");
        if t["pixels"].as_u64() == Some(0) {
            for k in ["SSIM", "FLIP", "HDR_FLIP", "relMSE"] {
                assert!(o[k].is_null(), "{case}/{m}: empty mask has {k} {}", o[k]);
            }
            continue;
        }
        for (j, (k, tol)) in [("SSIM", 1e-6), ("FLIP", 1e-4), ("HDR_FLIP", 1e-4)]
            .into_iter()
            .enumerate()
        {
            let (a, b) = (num(&o[k]).unwrap(), num(&t[k]).unwrap());
            worst[j] = worst[j].max((a - b).abs());
            assert!((a - b).abs() <= tol, "{case}/{m}: {k} {a} vs reference {b}");
        }
        for k in ["relMSE", "MAE", "RMSE"] {
            let (a, b) = (num(&o[k]).unwrap(), num(&t[k]).unwrap());
            assert!(
                (a - b).abs() <= 1e-6 * b.abs().max(1e-9),
                "{case}/{m}: {k} {a} vs compare.py {b}"
            );
        }
        let (a, b) = (num(&o["PSNR"]).unwrap(), num(&t["PSNR"]).unwrap());
        assert!(
            (a - b).abs() <= 1e-4,
            "{case}/{m}: PSNR {a} vs compare.py {b}"
        );
    }

    // Whole image, straight from the tools' own means.
    let all = &ours["masks"]["all"];
    let ssim = num(&theirs["ssim_skimage_mean"]).unwrap();
    assert!(
        (num(&all["SSIM"]).unwrap() - ssim).abs() <= 1e-6,
        "{case}: SSIM vs skimage {ssim}"
    );
    for (k, t) in [
        ("FLIP", "flip_evaluator_mean"),
        ("HDR_FLIP", "hdr_flip_evaluator_mean"),
    ] {
        let (a, b) = (num(&all[k]).unwrap(), num(&theirs[t]).unwrap());
        assert!(
            (a - b).abs() <= 1e-4,
            "{case}: {k} {a} vs flip-evaluator's mean {b}"
        );
    }
    let (oe, te) = (&ours["hdr_flip_exposures"], &theirs["hdr_exposures"]);
    assert!(
        (num(&oe["start"]).unwrap() - num(&te["startExposure"]).unwrap()).abs() < 1e-5,
        "{oe} vs {te}"
    );
    assert!(
        (num(&oe["stop"]).unwrap() - num(&te["stopExposure"]).unwrap()).abs() < 1e-5,
        "{oe} vs {te}"
    );
    assert_eq!(oe["count"], te["numExposures"], "{case}: exposure count");

    // OpenImageIO: HDR pair (mean error = MAE, RMS error = RMSE), tonemapped pair (PSNR).
    let (mae, rms, _) = oiio_diff(&ip, &rp);
    let (o_mae, o_rms) = (num(&all["MAE"]).unwrap(), num(&all["RMSE"]).unwrap());
    assert!(
        (o_mae - mae).abs() <= 1e-5 * mae,
        "{case}: MAE {o_mae} vs oiiotool {mae}"
    );
    assert!(
        (o_rms - rms).abs() <= 1e-5 * rms,
        "{case}: RMSE {o_rms} vs oiiotool {rms}"
    );
    let (_, rms_ldr, psnr) = oiio_diff(&dir.join("image_ldr.exr"), &dir.join("reference_ldr.exr"));
    let o_psnr = num(&all["PSNR"]).unwrap();
    assert!(
        (o_psnr - psnr).abs() <= 1e-3,
        "{case}: PSNR {o_psnr} vs oiiotool {psnr}"
    );
    let from_rms = 20.0 * (1.0 / rms_ldr).log10();
    assert!(
        (o_psnr - from_rms).abs() <= 1e-3,
        "{case}: PSNR {o_psnr} vs 20 log10(1/RMS) {from_rms}"
    );
    eprintln!(
        "{case}: max |ours - reference| over masks: SSIM {:.1e}, FLIP {:.1e}, HDR-FLIP {:.1e}; \
         8-bit LDR-FLIP would be off by {:.1e}",
        worst[0],
        worst[1],
        worst[2],
        (num(&theirs["flip_8bit_mean"]).unwrap() - num(&theirs["flip_evaluator_mean"]).unwrap())
            .abs()
    );
    worst
}

#[test]
fn noise_agrees_with_reference_implementations() {
    check_case("noise");
}

#[test]
fn blur_and_bias_agree_with_reference_implementations() {
    check_case("blur_bias");
}

#[test]
fn clipped_tinted_highlights_agree_with_reference_implementations() {
    check_case("clip_tint");
}
