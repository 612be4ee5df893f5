//! The Cornell box written as Mitsuba 3 XML (refs/cornell-box/mitsuba/cbox_anchor.xml, the
//! team's anchor scene) against the project's OBJ/TOML version and Mitsuba's own reference:
//! the same camera and materials, and renders within noise of both.

use epbr::accel::Backend;
use epbr::imageio::exr::read_exr;
use epbr::math::sampler::SamplerKind;
use epbr::render::camera::RayGen;
use epbr::render::film::Film;
use epbr::render::world::World;
use epbr::render::{RenderSettings, render_pass};
use epbr::scene::Scene;
use std::path::Path;

fn xml_scene() -> Scene {
    epbr::loader::load_scene(Path::new("refs/cornell-box/mitsuba/cbox_anchor.xml"))
        .expect("the Mitsuba Cornell box loads")
}

fn render(scene: &Scene, w: u32, spp: u32) -> Film {
    let s = RenderSettings {
        spp,
        max_depth: scene.settings.max_depth.unwrap(),
        width: w,
        height: w,
        sampler: SamplerKind::Independent,
        want_x: false,
        ..Default::default()
    };
    let world = World::new(scene, Backend::Bvh);
    let rays = RayGen::new(&scene.cameras[0], w, w);
    let mut film = Film::new(w, w);
    render_pass(&world, &rays, &s, &mut film, 0, spp, &|_| {});
    film
}

#[test]
fn the_xml_scene_is_the_toml_scene() {
    let x = xml_scene();
    let t = epbr::loader::load_scene(Path::new("scenes/cornell-box")).unwrap();
    assert_eq!(x.settings.max_depth, Some(8));
    assert_eq!(
        (x.settings.width, x.settings.height, x.settings.spp),
        (Some(512), Some(512), Some(64))
    );
    let (cx, ct) = (&x.cameras[0], &t.cameras[0]);
    assert!(
        (cx.yfov - ct.yfov).abs() < 1e-6,
        "{} vs {}",
        cx.yfov,
        ct.yfov
    );
    assert!(
        cx.world_from_camera.abs_diff_eq(ct.world_from_camera, 1e-6),
        "{} vs {}",
        cx.world_from_camera,
        ct.world_from_camera
    );
    assert_eq!(x.triangle_count(), t.triangle_count());
    // Mesh by mesh (both keep the file order): same positions, same albedo, emission, sides.
    assert_eq!(x.meshes.len(), t.meshes.len());
    for (mx, mt) in x.meshes.iter().zip(&t.meshes) {
        assert_eq!(mx.positions, mt.positions, "{}", mx.name);
        let (a, b) = (
            &x.materials[mx.material as usize],
            &t.materials[mt.material as usize],
        );
        assert!(
            (a.base_color - b.base_color).abs().max_element() < 1e-6,
            "{}: {} vs {}",
            mx.name,
            a.base_color,
            b.base_color
        );
        assert_eq!(
            (a.emission, a.specular, a.double_sided),
            (b.emission, b.specular, b.double_sided),
            "{}",
            mx.name
        );
    }
    assert!(
        x.warnings.iter().all(|w| !w.contains("not used")),
        "{:?}",
        x.warnings
    );
}

/// 128x128 at 64 independent spp against the project's per-pixel reference of the TOML scene
/// (refs/cornell-box/epbr_cbox_128_ref.exr, the z-test of tests/cornell_box_reference.rs), and
/// its channel means against Mitsuba's 4096-spp reference.
#[test]
fn the_xml_scene_renders_within_noise_of_both_references() {
    let scene = xml_scene();
    let spp = 64;
    let film = render(&scene, 128, spp);
    let r = read_exr(Path::new("refs/cornell-box/epbr_cbox_128_ref.exr")).unwrap();
    let n_ref = r.channel("spp.Y").unwrap()[0] as f64;
    let (mut pass, mut total, mut zsum) = (0usize, 0usize, 0.0f64);
    for c in 0..3 {
        let mu = r.channel(["R", "G", "B"][c]).unwrap();
        let s2 = r.channel(["sR", "sG", "sB"][c]).unwrap();
        for (i, p) in film.pixels.iter().enumerate() {
            let var = s2[i] as f64 * (1.0 / spp as f64 + 1.0 / n_ref);
            let d = p.mean()[c] as f64 - mu[i] as f64;
            total += 1;
            if var <= 0.0 {
                pass += (d.abs() <= 1e-5 * (mu[i] as f64).abs().max(1e-3)) as usize;
                continue;
            }
            let z = d / var.sqrt();
            zsum += z;
            pass += (z.abs() < 4.0) as usize;
        }
    }
    let (rate, mean_z, se) = (
        pass as f64 / total as f64,
        zsum / total as f64,
        1.0 / (total as f64).sqrt(),
    );
    eprintln!(
        "XML vs TOML reference: |z| < 4 on {rate:.5} of pixels, mean z {mean_z:.4} (se {se:.4})"
    );
    assert!(rate >= 0.995, "pass rate {rate}");
    assert!(
        mean_z.abs() < 5.0 * se,
        "mean z {mean_z}: the XML scene renders differently"
    );

    // Mitsuba's means (refs/cornell-box/cbox_ref.json, 512x512 x 4096 spp): the 128x128 image
    // covers the same area with a box filter, so its mean has the same expectation.
    let j: serde_json::Value =
        serde_json::from_slice(&std::fs::read("refs/cornell-box/cbox_ref.json").unwrap()).unwrap();
    let n = film.pixels.len() as f64;
    for c in 0..3 {
        let ours = film.pixels.iter().map(|p| p.mean()[c] as f64).sum::<f64>() / n;
        let theirs = j["mean_rgb"][c].as_f64().unwrap();
        eprintln!(
            "channel {c}: mean {ours:.6}, Mitsuba {theirs:.6}, ratio {:.5}",
            ours / theirs
        );
        assert!(
            (ours / theirs - 1.0).abs() < 0.005,
            "channel {c}: {ours} vs Mitsuba {theirs}"
        );
    }
}
