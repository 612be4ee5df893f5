//! The per-lobe layers `Lem + Ld + Ls + Lt = beauty` on every pixel of every bundled scene
//! (default and pixel-centre mode, read back from the files), the material's own `ksm`, the
//! names of materials and objects in meta.json, and known answers of the mirror-direction
//! radiance `Lm` (`--x-extra mirror`).

mod support;

use epbr::app::render_job::{RenderJob, run_render};
use epbr::channels::off;
use epbr::imageio::exr::{ExrImage, read_exr};
use epbr::render::{RenderSettings, XExtra};
use epbr::scene::Material;
use glam::{Vec3, Vec4};
use std::path::{Path, PathBuf};
use support::*;

/// Every bundled scene: each folder of scenes/ and each extra scene file beside a
/// scene.toml (e.g. cornell-box-glass/scene-rough.toml), with a label.
fn bundled_scenes() -> Vec<(String, PathBuf)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut v = vec![];
    for e in std::fs::read_dir(dir).expect("scenes/ exists") {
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

fn out_dir(tag: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("buffers_layers")
        .join(tag);
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn job(scene: &Path, out: &Path, pixel_center: bool) -> RenderJob {
    RenderJob {
        scene: scene.to_path_buf(),
        spp: Some(3),
        width: Some(40),
        height: Some(30),
        max_depth: Some(4),
        out: Some(out.to_path_buf()),
        pixel_center,
        checkpoint_seconds: 1e6,
        quiet: true,
        ..Default::default()
    }
}

fn channel<'a>(img: &'a ExrImage, name: &str, file: &Path) -> &'a [f32] {
    img.channel(name)
        .unwrap_or_else(|| panic!("{} lacks {name}", file.display()))
}

/// Worst relative error of `beauty = Lem + Ld + Ls + Lt` over every pixel and channel of a
/// render folder, and the number of pixels with partial coverage (silhouettes).
fn layer_sum_error(dir: &Path) -> (f64, String, usize) {
    let (bp, xp) = (dir.join("beauty.exr"), dir.join("x.exr"));
    let beauty = read_exr(&bp).expect("beauty.exr");
    let x = read_exr(&xp).expect("x.exr");
    let (mut worst, mut at) = (0.0f64, String::new());
    for (c, ch) in ["R", "G", "B"].iter().enumerate() {
        let b = channel(&beauty, ch, &bp);
        let layers: Vec<&[f32]> = ["Lem", "Ld", "Ls", "Lt"]
            .iter()
            .map(|l| channel(&x, &format!("{l}.{ch}"), &xp))
            .collect();
        for i in 0..b.len() {
            let sum: f64 = layers.iter().map(|l| l[i] as f64).sum();
            let e = (b[i] as f64 - sum).abs() / (b[i] as f64).abs().max(1e-6);
            if e > worst || e.is_nan() {
                worst = e;
                at = format!(
                    "channel {c} pixel {i}: beauty {} layers {:?}",
                    b[i],
                    layers.iter().map(|l| l[i]).collect::<Vec<_>>()
                );
            }
        }
    }
    let alpha = channel(&x, "alpha.A", &xp);
    let partial = alpha.iter().filter(|&&a| a > 0.0 && a < 1.0).count();
    (worst, at, partial)
}

#[test]
fn layers_sum_to_the_beauty_on_every_pixel_of_every_bundled_scene() {
    let mut silhouettes = 0;
    let mut scenes = 0;
    for (name, dir) in bundled_scenes() {
        for pixel_center in [false, true] {
            let out = out_dir(&format!("{name}-{pixel_center}"));
            run_render(&job(&dir, &out, pixel_center))
                .unwrap_or_else(|e| panic!("{name}: render failed: {e}"));
            let (worst, at, partial) = layer_sum_error(&out);
            eprintln!(
                "{name}, pixel centre {pixel_center}: max relative |beauty - (Lem+Ld+Ls+Lt)| {worst:.2e}; {partial} partially covered pixels"
            );
            assert!(
                worst < 1e-5,
                "{name} (pixel centre {pixel_center}): layers do not sum to the beauty: {worst:e} at {at}"
            );
            if !pixel_center {
                silhouettes += partial;
            }
            let _ = std::fs::remove_dir_all(&out);
        }
        scenes += 1;
    }
    assert!(scenes >= 6, "only {scenes} bundled scenes");
    assert!(silhouettes > 0, "no silhouette pixel was checked");
}

/// A plane in front of a constant sky, default mode: on pixels no sample hit, Lem is the sky
/// and the other layers are 0; on silhouette pixels Lem mixes the sky and the (black) plane's
/// emission by coverage while `Le` stays coverage-normalised (the plane's own 0).
#[test]
fn silhouettes_against_the_sky_split_by_coverage() {
    let sky = Vec3::new(0.2, 0.3, 0.4);
    let sc = scene(
        vec![quad(Vec3::ZERO, Vec3::X, Vec3::Y, 0)],
        vec![lambert(0.5)],
        camera(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, 50.0),
        Some(sky),
    );
    let film = render_with_ids(
        &sc,
        &RenderSettings {
            spp: 16,
            max_depth: 3,
            width: 32,
            height: 32,
            ..Default::default()
        },
    );
    let (mut partial, mut misses) = (0, 0);
    for p in &film.pixels {
        let x = p.x_mean();
        let lem = p.lem();
        let a = p.alpha();
        for (c, &lem_c) in lem.iter().enumerate() {
            let want = (1.0 - a) * sky[c];
            assert!(
                (lem_c - want).abs() < 1e-6,
                "alpha {a}: Lem {lem_c}, expected (1-alpha) sky = {want}"
            );
            if a > 0.0 {
                assert_eq!(x[off::LE + c], 0.0, "Le of the plane");
            }
        }
        if a == 0.0 {
            misses += 1;
            for o in [off::LD, off::LS, off::LT, off::KSM, off::LM] {
                assert_eq!(x[o], 0.0, "layer at offset {o} on a miss");
            }
        }
        partial += (a > 0.0 && a < 1.0) as usize;
    }
    assert!(
        partial > 10 && misses > 100,
        "partial {partial} misses {misses}"
    );
}

fn material(albedo: f32, metallic: f32, roughness: f32, specular: f32) -> Material {
    Material {
        name: "m".into(),
        base_color: Vec4::new(albedo, albedo, albedo, 1.0),
        metallic,
        roughness,
        specular,
        ..Default::default()
    }
}

/// ksm is the material's own k_s; ks the effective `lerp(k_s, 1, m)`.
#[test]
fn ksm_is_the_materials_own_specular_weight() {
    let sc = scene(
        vec![quad(Vec3::ZERO, Vec3::X * 3.0, Vec3::Y * 3.0, 0)],
        vec![material(0.5, 0.5, 0.4, 0.3)],
        camera(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, 30.0),
        Some(Vec3::ONE),
    );
    let film = render_with_ids(&sc, &settings(2, 2));
    for p in &film.pixels {
        let x = p.x_mean();
        assert!((x[off::KSM] - 0.3).abs() < 1e-6, "ksm {}", x[off::KSM]);
        assert!((x[off::KS] - 0.65).abs() < 1e-6, "ks {}", x[off::KS]);
    }
}

fn mirror_settings(spp: u32, max_depth: u32) -> RenderSettings {
    RenderSettings {
        x_extra: vec![XExtra::Mirror],
        pixel_center: true,
        ..settings(spp, max_depth)
    }
}

/// Under a uniform sky, the radiance arriving along any upward direction is the sky: Lm is
/// the sky on every pixel of the plane, whatever its material (a diffuse plane and a mirror),
/// with no noise (the mirror ray escapes at once). Lm is 0 on misses and with max depth 1.
#[test]
fn mirror_radiance_under_a_uniform_sky_is_the_sky() {
    let sky = Vec3::new(0.2, 0.5, 0.8);
    for (label, m) in [
        ("diffuse plane", lambert(0.5)),
        ("mirror", material(1.0, 1.0, 0.0, 1.0)),
        ("rough plastic", material(0.3, 0.0, 0.6, 1.0)),
    ] {
        let sc = scene(
            vec![floor_quad(2.0, 0)],
            vec![m],
            camera(Vec3::new(0.0, 1.5, 3.0), Vec3::ZERO, 60.0),
            Some(sky),
        );
        let film = render_with_ids(&sc, &mirror_settings(4, 4));
        let (mut hits, mut misses) = (0, 0);
        for (i, p) in film.pixels.iter().enumerate() {
            let lm = Vec3::from_slice(&p.x_mean()[off::LM..off::LM + 3]);
            if film.material_id[i] == 0 {
                misses += 1;
                assert_eq!(lm, Vec3::ZERO, "{label}: Lm on a miss");
            } else {
                hits += 1;
                assert!(
                    (lm - sky).abs().max_element() < 1e-6,
                    "{label}: pixel {i}: Lm {lm}, sky {sky}"
                );
            }
        }
        assert!(
            hits > 50 && misses > 20,
            "{label}: {hits} hits {misses} misses"
        );
        let film = render_with_ids(&sc, &mirror_settings(2, 1));
        assert!(
            film.pixels
                .iter()
                .all(|p| p.x_mean()[off::LM..off::LM + 3] == [0.0; 3]),
            "{label}: Lm with max depth 1 must be 0"
        );
    }
}

/// A floor in front of a tall emitting wall (black, k_s = 0, so it reflects nothing): every
/// mirror ray from the floor meets the wall, so Lm on the floor is the wall's emission
/// exactly, although the floor itself is diffuse and its E is something else.
#[test]
fn mirror_radiance_finds_the_wall_behind() {
    let le = Vec3::new(3.0, 2.0, 1.0);
    let mut wall = material(0.0, 0.0, 0.5, 0.0);
    wall.emission = le;
    let sc = scene(
        vec![
            floor_quad(50.0, 0),
            // Faces +z (toward the camera), from y = 0 to 100.
            quad(
                Vec3::new(0.0, 50.0, -2.0),
                Vec3::X * 50.0,
                Vec3::Y * 50.0,
                1,
            ),
        ],
        vec![lambert(0.5), wall],
        camera(Vec3::new(0.0, 1.0, 3.0), Vec3::ZERO, 40.0),
        Some(Vec3::new(0.1, 0.1, 0.1)),
    );
    let film = render_with_ids(&sc, &mirror_settings(4, 5));
    let mut floor = 0;
    for (i, p) in film.pixels.iter().enumerate() {
        if film.material_id[i] != 1 {
            continue;
        }
        floor += 1;
        let x = p.x_mean();
        let lm = Vec3::from_slice(&x[off::LM..off::LM + 3]);
        assert!(
            (lm - le).abs().max_element() < 1e-5,
            "floor pixel {i}: Lm {lm}, wall emission {le}"
        );
    }
    assert!(floor > 60, "only {floor} floor pixels");
}

/// Asking for Lm adds the three channels to x.exr and its list in meta.json, and leaves the
/// beauty and every other buffer bit-identical (it has its own random stream). meta.json
/// names every material and object with the ids of x.exr.
#[test]
fn mirror_channels_are_written_only_when_asked_and_change_nothing_else() {
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/cornell-box");
    let plain = out_dir("plain");
    let with = out_dir("mirror");
    run_render(&RenderJob {
        spp: Some(2),
        ..job(&scene, &plain, false)
    })
    .expect("render");
    run_render(&RenderJob {
        spp: Some(2),
        x_extra: vec![XExtra::Mirror],
        ..job(&scene, &with, false)
    })
    .expect("render with Lm");
    let (xa, xb) = (
        read_exr(&plain.join("x.exr")).unwrap(),
        read_exr(&with.join("x.exr")).unwrap(),
    );
    assert!(
        xa.channel("Lm.G").is_none(),
        "Lm written without --x-extra mirror"
    );
    let lm = xb.channel("Lm.G").expect("Lm.G with --x-extra mirror");
    assert!(
        lm.iter().any(|&v| v > 0.0),
        "Lm is all zero in the Cornell box"
    );
    for (name, v) in &xa.channels {
        assert_eq!(
            Some(v.as_slice()),
            xb.channel(name),
            "{name} changed with Lm"
        );
    }
    let (ba, bb) = (
        read_exr(&plain.join("beauty.exr")).unwrap(),
        read_exr(&with.join("beauty.exr")).unwrap(),
    );
    assert_eq!(ba.channels, bb.channels, "beauty changed with Lm");
    let meta: serde_json::Value =
        serde_json::from_slice(&std::fs::read(with.join("meta.json")).unwrap()).unwrap();
    let listed: Vec<&str> = meta["channels"]["x.exr"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert!(listed.contains(&"Lm.R") && listed.contains(&"Lem.R") && listed.contains(&"ksm.Y"));
    assert_eq!(meta["settings"]["x_extra"], serde_json::json!(["mirror"]));

    let loaded = epbr::loader::load_scene(&scene).unwrap();
    let mats = meta["materials"].as_array().expect("materials");
    let objs = meta["objects"].as_array().expect("objects");
    assert_eq!(mats.len(), loaded.materials.len());
    assert_eq!(objs.len(), loaded.meshes.len());
    for (i, m) in loaded.materials.iter().enumerate() {
        assert_eq!(mats[i]["id"], i + 1);
        assert_eq!(mats[i]["name"], m.name.as_str());
    }
    for (i, m) in loaded.meshes.iter().enumerate() {
        assert_eq!(objs[i]["id"], i + 1);
        assert_eq!(objs[i]["name"], m.name.as_str());
        assert_eq!(objs[i]["material_id"], m.material + 1);
    }
    // Every id in x.exr is listed.
    for (ch, list) in [("object_id.I", objs), ("material_id.I", mats)] {
        for &id in xb.channel(ch).unwrap() {
            assert!(
                id == 0.0 || (id as usize) <= list.len(),
                "{ch} {id} not in meta.json"
            );
        }
    }
    let _ = std::fs::remove_dir_all(&plain);
    let _ = std::fs::remove_dir_all(&with);
}
