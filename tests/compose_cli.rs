//! `epbr compose` through the command line: layers reproduce the beauty on every pixel of
//! every bundled scene (default mode), exact does in pixel-centre mode; screen-space known
//! answers; the oracle; buffers from a mapping folder; and the compositor's place in the
//! architecture (it imports no renderer, scene, loader or acceleration code).

#[path = "common/render_dir.rs"]
mod render_dir;
mod support;

use epbr::app::render_job::{RenderJob, run_render};
use epbr::imageio::exr::read_exr;
use epbr::render::XExtra;
use glam::{Vec3, Vec4};
use std::path::{Path, PathBuf};
use std::process::Command;

fn tmp(tag: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("compose_cli")
        .join(tag);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Every bundled scene (folders and extra scene files), labelled.
fn bundled_scenes() -> Vec<(String, PathBuf)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut v = vec![];
    for e in std::fs::read_dir(dir).unwrap() {
        let d = e.unwrap().path();
        if !d.is_dir() {
            continue;
        }
        let name = d.file_name().unwrap().to_string_lossy().to_string();
        for f in std::fs::read_dir(&d).unwrap() {
            let f = f.unwrap().path();
            if f.extension().is_some_and(|x| x == "toml")
                && f.file_name().is_some_and(|n| n != "scene.toml")
            {
                let stem = f.file_stem().unwrap().to_string_lossy().to_string();
                v.push((format!("{name}-{stem}"), f));
            }
        }
        v.push((name, d));
    }
    v.sort();
    v
}

fn render(scene: &Path, out: &Path, pixel_center: bool, extra: Vec<XExtra>) {
    run_render(&RenderJob {
        scene: scene.to_path_buf(),
        spp: Some(4),
        width: Some(48),
        height: Some(32),
        max_depth: Some(5),
        out: Some(out.to_path_buf()),
        pixel_center,
        checkpoint_seconds: 1e6,
        quiet: true,
        x_extra: extra,
        ..Default::default()
    })
    .unwrap_or_else(|e| panic!("{}: {e}", scene.display()));
}

/// Run `epbr compose ARGS`; (success, stderr).
fn compose(args: &[&str]) -> (bool, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_epbr"))
        .arg("compose")
        .args(args)
        .output()
        .expect("run epbr");
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stderr).to_string(),
    )
}

fn rgb(path: &Path) -> Vec<Vec3> {
    let img = read_exr(path).unwrap_or_else(|e| panic!("{e}"));
    let c = |n: &str| img.channel(n).unwrap().to_vec();
    let (r, g, b) = (c("R"), c("G"), c("B"));
    (0..r.len()).map(|i| Vec3::new(r[i], g[i], b[i])).collect()
}

/// Largest per-channel relative difference, |a - b| / max(|b|, floor).
fn worst_rel(a: &[Vec3], b: &[Vec3], floor: f32) -> (f32, usize) {
    let mut w = (0.0f32, 0);
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        let e = ((*x - *y).abs() / y.abs().max(Vec3::splat(floor))).max_element();
        if !(e <= w.0) {
            w = (e, i);
        }
    }
    w
}

#[test]
fn layers_reproduce_the_beauty_and_exact_does_in_pixel_centre_mode() {
    let mut n = 0;
    for (name, scene) in bundled_scenes() {
        for pixel_center in [false, true] {
            let dir = tmp(&format!("{name}-{pixel_center}"));
            render(&scene, &dir, pixel_center, vec![]);
            let beauty = rgb(&dir.join("beauty.exr"));
            let modes: &[&str] = if pixel_center {
                &["layers", "exact"]
            } else {
                &["layers"]
            };
            for mode in modes {
                let out = dir.join(format!("{mode}.exr"));
                let (ok, err) = compose(&[
                    dir.to_str().unwrap(),
                    "--mode",
                    mode,
                    "--out",
                    out.to_str().unwrap(),
                ]);
                assert!(ok, "{name} {mode}: {err}");
                assert!(out.with_extension("png").is_file());
                assert!(out.with_extension("json").is_file());
                let (e, i) = worst_rel(&rgb(&out), &beauty, 1e-6);
                eprintln!(
                    "{name}, pixel centre {pixel_center}, {mode}: max relative difference to the beauty {e:.2e}"
                );
                let bound = if *mode == "layers" { 1e-5 } else { 1e-4 };
                assert!(
                    e < bound,
                    "{name} (pixel centre {pixel_center}) {mode}: {e:e} at pixel {i}"
                );
            }
        }
        n += 1;
    }
    assert!(n >= 6);
}

/// A rough dielectric and a rough metal plane under a uniform sky, nothing else: the
/// incident radiance is the sky from every direction, so the split-sum is exact and the
/// screen-space composition (every reflection ray escapes: the sky at its vanishing point, or
/// the fallback E, which is the sky here) must equal the traced image within its noise.
#[test]
fn screen_space_is_exact_under_a_uniform_sky() {
    let sky = Vec3::new(0.6, 0.8, 1.0);
    for (label, metallic, roughness) in [("plastic", 0.0f32, 0.4f32), ("metal", 1.0, 0.5)] {
        let dir = tmp(&format!("sky-{label}"));
        let mat = epbr::scene::Material {
            name: label.into(),
            base_color: Vec4::new(0.7, 0.4, 0.2, 1.0),
            metallic,
            roughness,
            ..Default::default()
        };
        let sc = support::scene(
            vec![support::floor_quad(50.0, 0)],
            vec![mat],
            support::camera(Vec3::new(0.0, 1.0, 2.0), Vec3::new(0.0, 0.0, -2.0), 50.0),
            Some(sky),
        );
        write_scene_render(&sc, &dir, 256);
        let (ok, err) = compose(&[dir.to_str().unwrap(), "--mode", "screen-space"]);
        assert!(ok, "{err}");
        let composed = rgb(&dir.join("composed-screen-space.exr"));
        let beauty = rgb(&dir.join("beauty.exr"));
        let x = read_exr(&dir.join("x.exr")).unwrap();
        let alpha = x.channel("alpha.A").unwrap();
        let var = x.channel("var.G").unwrap();
        let (mut n, mut within, mut sum_c, mut sum_b) = (0, 0, 0.0f64, 0.0f64);
        for i in 0..beauty.len() {
            if alpha[i] < 1.0 {
                continue;
            }
            n += 1;
            let d = (composed[i].y - beauty[i].y).abs();
            within += (d <= 4.0 * var[i].sqrt() + 1e-3 * beauty[i].y) as usize;
            sum_c += composed[i].y as f64;
            sum_b += beauty[i].y as f64;
        }
        let rel = (sum_c - sum_b).abs() / sum_b;
        eprintln!(
            "{label}: {n} plane pixels, {within} within 4 sigma; image means composed {:.5} traced {:.5} (relative {rel:.2e})",
            sum_c / n as f64,
            sum_b / n as f64
        );
        assert!(n > 200, "{label}: {n} plane pixels");
        assert!(
            within as f64 >= 0.97 * n as f64,
            "{label}: only {within} of {n} within 4 sigma"
        );
        assert!(rel < 5e-3, "{label}: means differ by {rel}");
    }
}

/// Render a scene built in code into a render folder (64x48, max depth 4, with Lm).
fn write_scene_render(sc: &epbr::scene::Scene, dir: &Path, spp: u32) {
    let s = epbr::render::RenderSettings {
        spp,
        max_depth: 4,
        width: 64,
        height: 48,
        x_extra: vec![XExtra::Mirror],
        ..Default::default()
    };
    render_dir::write_render_dir(sc, dir, &s);
}

/// On a smooth mirror the split-sum is exact and the filter is the identity, so the oracle
/// composition equals the traced image within noise, while the screen-space march (which
/// here sees a wall beside the mirror) is close but not the same as the oracle.
#[test]
fn oracle_on_a_mirror_matches_the_traced_image() {
    let dir = tmp("mirror-oracle");
    let mirror = epbr::scene::Material {
        name: "mirror".into(),
        base_color: Vec4::new(0.9, 0.9, 0.9, 1.0),
        metallic: 1.0,
        roughness: 0.0,
        ..Default::default()
    };
    let mut wall = support::lambert(0.6);
    wall.name = "wall".into();
    let sc = support::scene(
        vec![
            support::floor_quad(3.0, 0),
            support::wall_quad(3.0, -2.0, 1),
        ],
        vec![mirror, wall],
        support::camera(Vec3::new(0.0, 1.0, 2.5), Vec3::new(0.0, 0.3, -2.0), 55.0),
        Some(Vec3::new(0.3, 0.4, 0.5)),
    );
    write_scene_render(&sc, &dir, 64);
    let (ok, err) = compose(&[dir.to_str().unwrap(), "--mode", "screen-space", "--oracle"]);
    assert!(ok, "{err}");
    let oracle = rgb(&dir.join("composed-screen-space-oracle.exr"));
    let beauty = rgb(&dir.join("beauty.exr"));
    let x = read_exr(&dir.join("x.exr")).unwrap();
    let mid = x.channel("material_id.I").unwrap();
    let alpha = x.channel("alpha.A").unwrap();
    let (mut n, mut sum_o, mut sum_b) = (0, 0.0f64, 0.0f64);
    for i in 0..beauty.len() {
        if mid[i] == 1.0 && alpha[i] == 1.0 {
            n += 1;
            sum_o += oracle[i].y as f64;
            sum_b += beauty[i].y as f64;
        }
    }
    let rel = (sum_o - sum_b).abs() / sum_b;
    eprintln!(
        "mirror: {n} pixels, oracle mean {:.5} traced {:.5}",
        sum_o / n as f64,
        sum_b / n as f64
    );
    assert!(n > 100, "{n} mirror pixels");
    assert!(rel < 0.02, "oracle on the mirror differs by {rel}");
}

/// The compositor needs only images: no file of src/compose imports the renderer, the scene,
/// the loaders, the acceleration structures, the output layer or the jobs.
#[test]
fn compose_module_imports_no_renderer_code() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/compose");
    let mut files = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        let text = std::fs::read_to_string(&p).unwrap();
        for bad in ["render", "scene", "loader", "accel", "output", "app"] {
            assert!(
                !text.contains(&format!("crate::{bad}")),
                "{} uses crate::{bad}",
                p.display()
            );
        }
        files += 1;
    }
    assert!(files >= 8);
}
