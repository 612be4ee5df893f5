//! `--half`: which channels are stored as half floats (the channel table's rule, and float32
//! where a view's values leave the half range), that the stored values are the float32 ones
//! rounded to half, and how far the buffer identity is off when it is computed from the half
//! files (the number the docs state).

mod support;

use epbr::app::render_job::{RenderJob, run_render};
use epbr::imageio::exr::{channel_types, read_exr};
use exr::meta::attribute::SampleType;
use std::path::{Path, PathBuf};
use support::identity_rhs;

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("epbr_half_{tag}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn render(scene: &str, out: &Path, half: bool, w: u32, h: u32) {
    run_render(&RenderJob {
        scene: Path::new(env!("CARGO_MANIFEST_DIR")).join(scene),
        spp: Some(4),
        width: Some(w),
        height: Some(h),
        max_depth: Some(6),
        out: Some(out.to_path_buf()),
        pixel_center: true,
        checkpoint_seconds: 1e6,
        half,
        quiet: true,
        ..Default::default()
    })
    .expect("render");
}

/// Identity errors |beauty - rhs| / max(beauty, floor) per pixel and channel, from files;
/// the floor is 1e-3 of the image's mean so that the darkest pixels (where half floats
/// become subnormal) do not dominate a relative measure.
fn identity_errors(dir: &Path) -> Vec<f64> {
    let x = read_exr(&dir.join("x.exr")).expect("x.exr");
    let beauty = read_exr(&dir.join("beauty.exr")).expect("beauty.exr");
    let n = x.width * x.height;
    let planes: Vec<&[f32]> = ["R", "G", "B"]
        .iter()
        .map(|c| beauty.channel(c).unwrap())
        .collect();
    let mean = planes
        .iter()
        .flat_map(|p| p.iter())
        .map(|&v| v as f64)
        .sum::<f64>()
        / (3 * n) as f64;
    let alpha = x.channel("alpha.A").unwrap();
    let mut rec = [0.0f32; epbr::channels::NX];
    let mut errs = Vec::new();
    for i in 0..n {
        if alpha[i] < 1.0 {
            continue;
        }
        for (k, name) in epbr::channels::CHANNELS.iter().enumerate() {
            rec[k] = x.channel(name).map_or(0.0, |c| c[i]);
        }
        let rhs = identity_rhs(&rec);
        for c in 0..3 {
            let b = planes[c][i] as f64;
            errs.push((b - rhs[c]).abs() / b.abs().max(1e-3 * mean));
        }
    }
    errs
}

fn stats(mut e: Vec<f64>) -> (f64, f64, f64) {
    e.sort_by(f64::total_cmp);
    let mean = e.iter().sum::<f64>() / e.len() as f64;
    (mean, e[(e.len() - 1) * 999 / 1000], *e.last().unwrap())
}

#[test]
fn half_storage_follows_the_channel_table_and_keeps_the_identity() {
    for scene in ["scenes/living-room", "scenes/kitchen"] {
        let tag = scene.rsplit('/').next().unwrap();
        let (full, half) = (
            temp_dir(&format!("{tag}_full")),
            temp_dir(&format!("{tag}_half")),
        );
        let (w, h) = (96, 54);
        render(scene, &full, false, w, h);
        render(scene, &half, true, w, h);

        // Types: the table's rule, except channels meta.json says stayed float32.
        let meta: serde_json::Value =
            serde_json::from_slice(&std::fs::read(half.join("meta.json")).unwrap()).unwrap();
        let listed: Vec<String> = meta["half_channels"]["x.exr"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_str().unwrap().to_string())
            .collect();
        assert!(meta["output"]["half"] == true);
        let fx = read_exr(&full.join("x.exr")).unwrap();
        let hx = read_exr(&half.join("x.exr")).unwrap();
        for (name, ty) in channel_types(&half.join("x.exr")).unwrap() {
            let allowed = epbr::channels::half_allowed(&name);
            let f = fx.channel(&name).unwrap();
            let fits = f.iter().all(|v| v.abs() <= 65504.0);
            let want = if name.ends_with(".I") {
                SampleType::U32
            } else if allowed && fits {
                SampleType::F16
            } else {
                SampleType::F32
            };
            assert_eq!(ty, want, "{scene}: channel {name}");
            assert_eq!(listed.contains(&name), want == SampleType::F16, "{name}");
            // Values: float32 rounded to half, or identical.
            let hv = hx.channel(&name).unwrap();
            for (a, b) in f.iter().zip(hv) {
                let r = if want == SampleType::F16 {
                    exr::prelude::f16::from_f32(*a).to_f32()
                } else {
                    *a
                };
                assert!(
                    r == *b || (r.is_nan() && b.is_nan()),
                    "{name}: {a} stored as {b}"
                );
            }
        }
        for keep in ["D.Z", "dist.Z", "var.R", "spp.Y"] {
            assert!(
                !listed.iter().any(|n| n == keep),
                "{keep} must stay float32"
            );
        }
        let size = |d: &Path| std::fs::metadata(d.join("x.exr")).unwrap().len();
        eprintln!(
            "{scene} {w}x{h}: x.exr {} bytes float32, {} bytes half",
            size(&full),
            size(&half)
        );
        assert!(size(&half) < size(&full));

        // The identity from the files: float32 to float rounding, half within its rounding.
        let (m32, p32, x32) = stats(identity_errors(&full));
        let (m16, p16, x16) = stats(identity_errors(&half));
        eprintln!(
            "{scene}: identity relative error from float32 files mean {m32:.2e} p99.9 {p32:.2e} max {x32:.2e}; from half files mean {m16:.2e} p99.9 {p16:.2e} max {x16:.2e}"
        );
        assert!(x32 < 1e-4, "{scene}: float32 identity {x32}");
        // Half: each stored factor is off by at most 2^-11 relative; a term multiplies up to
        // five of them, so about 5 * 4.9e-4 bounds the typical pixel.
        assert!(p16 < 2.5e-3, "{scene}: half identity p99.9 {p16}");
        assert!(m16 < 1e-3, "{scene}: half identity mean {m16}");
        let _ = std::fs::remove_dir_all(&full);
        let _ = std::fs::remove_dir_all(&half);
    }
}
