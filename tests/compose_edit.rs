//! Edits composed exactly (`epbr compose --mode exact --edit ...`) against re-renders of the
//! edited scene, on the edited surface's pixels (pixel-centre mode, so the identity itself is
//! exact and only the light differs):
//! - a plane under a uniform sky receives no light from itself, so an edit of A, M or ks
//!   changes nothing it receives: exact edit and re-render agree within noise;
//! - in the Cornell box the edited wall's light reaches it back via the other walls, so the
//!   re-render differs from the exact edit by the change in interreflection; the test measures
//!   it (the change in E and S1/S2 on the wall between the two renders) and checks that it
//!   accounts for the whole difference.

#[path = "common/render_dir.rs"]
mod render_dir;
mod support;

use epbr::imageio::exr::read_exr;
use epbr::render::RenderSettings;
use epbr::render::film::Film;
use epbr::scene::{Material, Scene};
use glam::{Vec3, Vec4};
use render_dir::write_render_dir;
use std::path::{Path, PathBuf};
use std::process::Command;

fn tmp(tag: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("compose_edit")
        .join(tag);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Compose `dir` in exact mode with `edit`; the composed image's pixels.
fn compose_edit(dir: &Path, edit: &str) -> Vec<Vec3> {
    let out = dir.join("edited.exr");
    let o = Command::new(env!("CARGO_BIN_EXE_epbr"))
        .args([
            "compose",
            dir.to_str().unwrap(),
            "--mode",
            "exact",
            "--edit",
            edit,
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let img = read_exr(&out).unwrap();
    let c = |n: &str| img.channel(n).unwrap().to_vec();
    let (r, g, b) = (c("R"), c("G"), c("B"));
    (0..r.len()).map(|i| Vec3::new(r[i], g[i], b[i])).collect()
}

/// Mean over `pixels` of a per-pixel vector.
fn mean(pixels: &[usize], f: impl Fn(usize) -> Vec3) -> Vec3 {
    pixels.iter().map(|&i| f(i)).sum::<Vec3>() / pixels.len() as f32
}

fn beauty(film: &Film, i: usize) -> Vec3 {
    Vec3::from(film.pixels[i].mean())
}

fn light(film: &Film, i: usize, off: usize) -> Vec3 {
    Vec3::from_slice(&film.pixels[i].x_mean()[off..off + 3])
}

/// The pixels of material index `m` (fully covered, pixel centre).
fn pixels_of(film: &Film, m: u32) -> Vec<usize> {
    (0..film.pixels.len())
        .filter(|&i| film.material_id[i] == m + 1 && film.pixels[i].alpha() == 1.0)
        .collect()
}

fn settings(w: u32, h: u32, spp: u32) -> RenderSettings {
    RenderSettings {
        spp,
        max_depth: 6,
        width: w,
        height: h,
        pixel_center: true,
        ..Default::default()
    }
}

/// The three edits: (spec, what the scene gets).
fn edits(name: &str) -> Vec<(String, Box<dyn Fn(&mut Material)>)> {
    vec![
        (
            format!("material={name}:albedo=0.1,0.4,0.8"),
            Box::new(|m: &mut Material| m.base_color = Vec4::new(0.1, 0.4, 0.8, 1.0)),
        ),
        (
            format!("material={name}:metallic=1"),
            Box::new(|m: &mut Material| m.metallic = 1.0),
        ),
        (
            format!("material={name}:specular=0.3"),
            Box::new(|m: &mut Material| m.specular = 0.3),
        ),
    ]
}

#[test]
fn edits_of_a_plane_under_a_uniform_sky_match_a_rerender() {
    let mut plate = Material {
        name: "plate".into(),
        base_color: Vec4::new(0.7, 0.5, 0.3, 1.0),
        roughness: 0.4,
        specular: 1.0,
        ..Default::default()
    };
    plate.double_sided = true;
    let make = |m: Material| -> Scene {
        support::scene(
            vec![support::floor_quad(50.0, 0)],
            vec![m],
            support::camera(Vec3::new(0.0, 1.0, 2.0), Vec3::new(0.0, 0.0, -2.0), 50.0),
            Some(Vec3::new(0.6, 0.8, 1.0)),
        )
    };
    let s = settings(48, 32, 128);
    let dir = tmp("plate");
    let film = write_render_dir(&make(plate.clone()), &dir, &s);
    let px = pixels_of(&film, 0);
    assert!(px.len() > 500);
    for (spec, change) in edits("plate") {
        let composed = compose_edit(&dir, &spec);
        let mut m = plate.clone();
        change(&mut m);
        let re = support::render_with_ids(
            &make(m),
            &RenderSettings {
                seed: 7,
                ..s.clone()
            },
        );
        let (a, b) = (mean(&px, |i| composed[i]), mean(&px, |i| beauty(&re, i)));
        let rel = ((a - b).abs() / b).max_element();
        eprintln!("plate, {spec}: exact edit {a:.5}, re-render {b:.5}, relative {rel:.2e}");
        assert!(rel < 3e-3, "{spec}: exact edit {a} vs re-render {b}");
    }
}

/// The Cornell box with its red wall edited: the exact edit keeps the rendered light on the
/// wall; a re-render of the edited scene has the light of the edited box. Their difference on
/// the wall's pixels is the change in interreflection, and it is exactly what composing with
/// the re-render's light buffers removes (the edit itself is exact at the first hit).
#[test]
fn edits_in_the_cornell_box_differ_from_a_rerender_by_the_change_in_interreflection() {
    let sc = support::cornell_box();
    let red = sc.materials.iter().position(|m| m.name == "red").unwrap() as u32;
    let s = settings(64, 64, 64);
    let dir = tmp("cbox");
    let film = write_render_dir(&sc, &dir, &s);
    let px = pixels_of(&film, red);
    assert!(px.len() > 300, "{} red-wall pixels", px.len());
    use epbr::channels::off;
    // The noise floor: the light on the wall in a second render of the unedited box.
    let again = support::render_with_ids(
        &sc,
        &RenderSettings {
            seed: 7,
            ..s.clone()
        },
    );
    let e0 = mean(&px, |i| light(&film, i, off::E));
    let noise = ((mean(&px, |i| light(&again, i, off::E)) - e0) / e0)
        .abs()
        .max_element();
    eprintln!("cornell box: E on the red wall differs by {noise:.4} between two renders (noise)");
    for (k, (spec, change)) in edits("red").into_iter().enumerate() {
        let composed = compose_edit(&dir, &spec);
        let mut edited = sc.clone();
        change(&mut edited.materials[red as usize]);
        let rdir = dir.join("rerender");
        let re = write_render_dir(
            &edited,
            &rdir,
            &RenderSettings {
                seed: 7,
                ..s.clone()
            },
        );
        let (a, b) = (mean(&px, |i| composed[i]), mean(&px, |i| beauty(&re, i)));
        let rel = ((a - b) / b).abs().max_element();
        // The light the wall receives after the edit.
        let e1 = mean(&px, |i| light(&re, i, off::E));
        let de = ((e1 - e0) / e0).abs().max_element();
        // The exact edit with the re-render's light buffers (its own A, M, ks edited the
        // same way) is the re-render: compose the re-render's folder with no edit.
        let out = rdir.join("same.exr");
        let ok = Command::new(env!("CARGO_BIN_EXE_epbr"))
            .args([
                "compose",
                rdir.to_str().unwrap(),
                "--mode",
                "exact",
                "--out",
            ])
            .arg(&out)
            .status()
            .unwrap()
            .success();
        assert!(ok);
        eprintln!(
            "cornell box, {spec}: on {} wall pixels exact edit {a:.4} vs re-render {b:.4} (relative {rel:.3}); E on the wall changed by {de:.3}",
            px.len()
        );
        assert!(
            rel < 0.5,
            "{spec}: the exact edit is {rel} off the re-render"
        );
        if k == 0 {
            // A Lambert wall with a new albedo: exact edit / re-render = E before / E after,
            // per channel; the whole difference is the change in the light it receives, and
            // that change is far above the noise.
            for c in 0..3 {
                let want = e0[c] / e1[c];
                assert!(
                    (a[c] / b[c] - want).abs() < 2e-3 * want,
                    "{spec}: channel {c}: ratio {} but E changed by {want}",
                    a[c] / b[c]
                );
            }
            assert!(de > 3.0 * noise, "{spec}: E changed by {de}, noise {noise}");
        }
        // Composing with the light the edited scene really has closes the gap entirely.
        let img = read_exr(&out).unwrap();
        let g = img.channel("G").unwrap();
        let worst = px
            .iter()
            .map(|&i| ((g[i] - beauty(&re, i).y) / beauty(&re, i).y.max(1e-6)).abs())
            .fold(0.0f32, f32::max);
        assert!(
            worst < 1e-4,
            "{spec}: with the re-render's light, worst {worst}"
        );
    }
}
