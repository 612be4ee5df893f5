//! The Cornell box of `scenes/cornell-box` loads as `cbox_anchor.json` describes it.

use epbr::loader::load_scene;
use glam::Vec3;
use std::path::Path;

fn scene() -> epbr::scene::Scene {
    load_scene(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/cornell-box"))
        .expect("cornell box loads")
}

#[test]
fn geometry_and_materials() {
    let s = scene();
    assert_eq!(s.name, "cornell-box");
    assert_eq!(s.unit, "mm");
    assert_eq!(s.meshes.len(), 8);
    // walls 2 each (back, floor, green, red), ceiling 4 (two quads), luminaire 2, boxes 12 each
    assert_eq!(s.triangle_count(), 38);
    for m in &s.meshes {
        let mat = &s.materials[m.material as usize];
        assert_eq!(mat.specular, 0.0, "{} must be pure Lambert", mat.name);
        assert!(!mat.double_sided);
        assert!(mat.base_color_tex.is_none());
    }
    // The floor's unused vertices (box footprints) are gone.
    let floor = s
        .meshes
        .iter()
        .find(|m| m.positions.iter().all(|p| p.y == 0.0))
        .unwrap();
    assert_eq!(floor.positions.len(), 4);
    let red = s.materials.iter().find(|m| m.name == "red").unwrap();
    assert_eq!(
        red.base_color.truncate(),
        Vec3::new(0.49132, 0.0492281, 0.0509219)
    );
    assert_eq!(s.settings.max_depth, Some(8));
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    assert_eq!(
        (s.settings.width, s.settings.height),
        (Some(512), Some(512))
    );
}

#[test]
fn luminaire_faces_down_and_emits_one_sided() {
    let s = scene();
    let emissive: Vec<_> = s
        .meshes
        .iter()
        .filter(|m| s.materials[m.material as usize].is_emissive())
        .collect();
    assert_eq!(emissive.len(), 1);
    let lum = emissive[0];
    let mat = &s.materials[lum.material as usize];
    assert_eq!(mat.emission, Vec3::new(20.7108, 10.8546, 2.77115));
    assert!(!mat.emission_two_sided);
    for p in &lum.positions {
        assert!((p.y - 548.3).abs() < 1e-4, "translated by -0.5: {p}");
    }
    for &[a, b, c] in &lum.indices {
        let (pa, pb, pc) = (
            lum.positions[a as usize],
            lum.positions[b as usize],
            lum.positions[c as usize],
        );
        let n = (pb - pa).cross(pc - pa).normalize();
        assert!(
            (n - Vec3::NEG_Y).length() < 1e-6,
            "front face looks down: {n}"
        );
    }
}

#[test]
fn camera() {
    let s = scene();
    assert_eq!(s.cameras.len(), 1);
    let c = &s.cameras[0];
    assert_eq!(c.name, "main");
    assert_eq!((c.width, c.height), (512, 512));
    assert!((c.yfov.to_degrees() - 39.3077).abs() < 1e-4);
    assert!((c.origin() - Vec3::new(278.0, 273.0, -800.0)).length() < 1e-4);
    assert!((c.forward() - Vec3::Z).length() < 1e-6);
    // image-right is world -X for this look-at (the red wall at x ~ 550 is on the left)
    assert!((c.world_from_camera.x_axis.truncate() - Vec3::NEG_X).length() < 1e-6);
}
