//! The Mitsuba exporter against the reader: export -> import gives the same scene within float
//! precision (geometry, materials, cameras, lights, environment), and `epbr export mitsuba`
//! works from the command line.

mod loader_common;

use epbr::export::mitsuba::{ExportOptions, export};
use epbr::loader::load_scene;
use epbr::scene::environment::EnvironmentKind;
use epbr::scene::{AlphaMode, Environment, Light, Material, Scene, TexRef, Texture};
use glam::{Vec2, Vec3, Vec4};
use loader_common::scratch;
use std::path::Path;

fn close(a: Vec3, b: Vec3, tol: f32) -> bool {
    (a - b).length() <= tol
}

/// The Cornell box plus one material of each export kind, textures, every light, a map.
fn rich_scene() -> Scene {
    let mut s =
        load_scene(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/cornell-box")).unwrap();
    let tex = |name: &str, w: u32, h: u32, f: &dyn Fn(u32, u32) -> Vec4| Texture {
        name: name.into(),
        width: w,
        height: h,
        texels: (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .map(|(x, y)| f(x, y))
            .collect::<Vec<_>>()
            .into(),
        wrap_s: epbr::scene::WrapMode::Repeat,
        wrap_t: epbr::scene::WrapMode::Repeat,
        filter: epbr::scene::texture::Filter::Nearest,
    };
    s.textures.push(tex("albedo", 4, 2, &|x, y| {
        Vec4::new(x as f32 / 4.0, y as f32 / 2.0, 0.5, 1.0)
    }));
    s.textures.push(tex("mr", 2, 2, &|x, y| {
        Vec4::new(0.0, 0.2 + 0.3 * x as f32, 0.25 + 0.5 * y as f32, 1.0)
    }));
    let (ta, tmr) = (s.textures.len() as u32 - 2, s.textures.len() as u32 - 1);
    let mut tr = TexRef::new(ta);
    (tr.offset, tr.scale, tr.rotation) = (Vec2::new(0.25, 0.5), Vec2::new(2.0, 3.0), 0.4);
    let mats = [
        Material {
            name: "plastic".into(),
            base_color: Vec4::new(0.2, 0.4, 0.6, 1.0),
            roughness: 0.3,
            specular: 0.5,
            ior: 1.6,
            double_sided: false,
            ..Default::default()
        },
        Material {
            name: "textured_metal".into(),
            base_color: Vec4::new(0.9, 0.8, 0.7, 1.0),
            base_color_tex: Some(tr),
            metallic: 0.8,
            roughness: 0.6,
            metallic_roughness_tex: Some(TexRef::new(tmr)),
            ior: 1.45,
            ..Default::default()
        },
        Material {
            name: "pane".into(),
            transmission: 0.9,
            roughness: 0.1,
            ior: 1.5,
            ..Default::default()
        },
        Material {
            name: "smooth_plastic".into(),
            roughness: 0.0,
            specular: 1.0,
            ior: 1.33,
            ..Default::default()
        },
        Material {
            name: "veil".into(),
            base_color: Vec4::new(0.8, 0.8, 0.8, 0.3),
            specular: 0.0,
            alpha_mode: AlphaMode::Blend,
            ..Default::default()
        },
    ];
    let first = s.materials.len() as u32;
    s.materials.extend(mats);
    // Re-use the Cornell box meshes for the new materials (one each).
    for (k, m) in s.meshes.iter_mut().take(5).enumerate() {
        m.material = first + k as u32;
        if k == 1 {
            m.uvs = (0..m.positions.len())
                .map(|i| Vec2::new(i as f32 * 0.1, 0.3))
                .collect();
        }
    }
    s.lights = vec![
        Light::Point {
            position: Vec3::new(1.0, 2.0, 3.0),
            intensity: Vec3::new(4.0, 5.0, 6.0),
        },
        Light::Spot {
            position: Vec3::new(0.0, 500.0, 0.0),
            direction: Vec3::new(0.3, -1.0, 0.1).normalize(),
            intensity: Vec3::splat(1e4),
            inner_cone: 0.2,
            outer_cone: 0.5,
        },
        Light::Directional {
            direction: Vec3::new(0.0, -1.0, 0.2).normalize(),
            irradiance: Vec3::new(1.0, 2.0, 3.0),
        },
    ];
    s.environment = Some(Environment {
        kind: EnvironmentKind::Map {
            width: 8,
            height: 4,
            texels: (0..32).map(|i| Vec3::new(i as f32, 1.0, 0.5)).collect(),
        },
        rotation_y: 0.7,
        scale: 1.5,
    });
    s.settings.max_depth = Some(7);
    s
}

fn params(s: &Scene, mesh: usize, uv: Vec2) -> epbr::bsdf::BsdfParams {
    let m = &s.materials[s.meshes[mesh].material as usize];
    m.eval(&s.textures, &[uv, Vec2::ZERO]).params
}

#[test]
fn export_then_import_gives_the_same_scene() {
    let a = rich_scene();
    let dir = scratch("mts-export");
    let report = export(&a, &dir, &ExportOptions::default()).expect("export");
    assert_eq!(report.meshes, a.meshes.len());
    let b = load_scene(&report.xml).expect("the export loads back");
    // Geometry, mesh by mesh, bit-identical (float32 PLY).
    assert_eq!(a.meshes.len(), b.meshes.len());
    for (ma, mb) in a.meshes.iter().zip(&b.meshes) {
        assert_eq!(ma.positions, mb.positions, "{}", ma.name);
        assert_eq!(ma.indices, mb.indices, "{}", ma.name);
        // Normals are renormalised on load (the last bit may change).
        assert_eq!(ma.normals.len(), mb.normals.len());
        assert!(
            ma.normals
                .iter()
                .zip(&mb.normals)
                .all(|(x, y)| close(*x, *y, 1e-6)),
            "{}",
            ma.name
        );
        assert_eq!(ma.uvs, mb.uvs, "{}", ma.name);
    }
    // Materials, evaluated where the textures vary.
    for i in 0..a.meshes.len() {
        for uv in [
            Vec2::new(0.1, 0.2),
            Vec2::new(0.6, 0.7),
            Vec2::new(0.9, 0.35),
        ] {
            let (pa, pb) = (params(&a, i, uv), params(&b, i, uv));
            let what = format!(
                "mesh {i} ({}) at {uv}",
                a.materials[a.meshes[i].material as usize].name
            );
            assert!(
                close(pa.albedo, pb.albedo, 1e-6),
                "{what}: albedo {} vs {}",
                pa.albedo,
                pb.albedo
            );
            for (x, y, n) in [
                (pa.roughness, pb.roughness, "roughness"),
                (pa.metallic, pb.metallic, "metallic"),
                (pa.transparency, pb.transparency, "transmission"),
                (pa.ior, pb.ior, "ior"),
                (pa.specular, pb.specular, "k_s"),
            ] {
                assert!(
                    (x - y).abs() <= 2e-6 * x.abs().max(1.0),
                    "{what}: {n} {x} vs {y}"
                );
            }
        }
        let (ma, mb) = (
            &a.materials[a.meshes[i].material as usize],
            &b.materials[b.meshes[i].material as usize],
        );
        assert_eq!(ma.emission, mb.emission);
        assert_eq!(ma.double_sided, mb.double_sided, "{}", ma.name);
        assert_eq!(ma.base_color.w, mb.base_color.w);
        assert_eq!(
            ma.alpha_mode == AlphaMode::Opaque,
            mb.alpha_mode == AlphaMode::Opaque
        );
    }
    // Cameras.
    for (ca, cb) in a.cameras.iter().zip(&b.cameras) {
        assert!((ca.yfov - cb.yfov).abs() < 1e-6);
        assert_eq!((ca.width, ca.height), (cb.width, cb.height));
        assert!(
            ca.world_from_camera.abs_diff_eq(cb.world_from_camera, 1e-5),
            "{} vs {}",
            ca.world_from_camera,
            cb.world_from_camera
        );
    }
    // Lights and environment.
    assert_eq!(a.lights.len(), b.lights.len());
    for (la, lb) in a.lights.iter().zip(&b.lights) {
        match (la, lb) {
            (
                Light::Spot {
                    direction: d1,
                    inner_cone: i1,
                    outer_cone: o1,
                    ..
                },
                Light::Spot {
                    direction: d2,
                    inner_cone: i2,
                    outer_cone: o2,
                    ..
                },
            ) => {
                assert!(close(*d1, *d2, 1e-6) && (i1 - i2).abs() < 1e-6 && (o1 - o2).abs() < 1e-6);
            }
            _ => assert_eq!(la, lb),
        }
    }
    let (ea, eb) = (
        a.environment.as_ref().unwrap(),
        b.environment.as_ref().unwrap(),
    );
    for d in [
        Vec3::X,
        -Vec3::Z,
        Vec3::new(0.3, 0.5, -0.7).normalize(),
        Vec3::new(-0.2, -0.6, 0.4).normalize(),
    ] {
        assert!(
            close(ea.radiance(d), eb.radiance(d), 1e-5),
            "environment at {d}"
        );
    }
    assert_eq!(b.settings.max_depth, Some(7));
}

#[test]
fn export_from_the_command_line() {
    let dir = scratch("mts-export-cli");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_epbr"))
        .args(["export", "mitsuba"])
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/kitchen"))
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let s = load_scene(&dir.join("scene.xml")).expect("the kitchen's export loads");
    let k = load_scene(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/kitchen")).unwrap();
    assert_eq!(s.triangle_count(), k.triangle_count());
    assert_eq!(s.lights.len(), k.lights.len());
}

/// What Mitsuba 3.9 refuses to load, found by rendering exports in Mitsuba
/// (scripts/mitsuba_check.py): a `<rotate>` without an axis ("rotation axis cannot be zero")
/// and a `twosided` around a transmissive BSDF ("Only materials without a transmission
/// component can be nested").
#[test]
fn export_avoids_what_mitsuba_refuses() {
    let a = rich_scene();
    let dir = scratch("mts-export-valid");
    let report = export(&a, &dir, &ExportOptions::default()).expect("export");
    let xml = std::fs::read_to_string(&report.xml).unwrap();
    let doc = roxmltree::Document::parse(&xml).expect("the export is well-formed XML");
    let mut rotates = 0;
    for n in doc.descendants().filter(|n| n.has_tag_name("rotate")) {
        rotates += 1;
        assert!(
            ["x", "y", "z"].iter().any(|k| n.attribute(*k).is_some()),
            "<rotate> without an axis: {:?}",
            n.range()
        );
    }
    assert!(rotates > 0, "the rich scene has a rotated texture and map");
    let transmissive = [
        "principledthin",
        "thindielectric",
        "dielectric",
        "roughdielectric",
    ];
    for n in doc
        .descendants()
        .filter(|n| n.has_tag_name("bsdf") && n.attribute("type") == Some("twosided"))
    {
        for d in n.descendants().filter(|d| d.has_tag_name("bsdf")) {
            let ty = d.attribute("type").unwrap_or("");
            assert!(
                !transmissive.contains(&ty),
                "twosided wraps the transmissive `{ty}`"
            );
        }
    }
}
