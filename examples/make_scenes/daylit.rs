//! `daylit-room`: the light-sampling benchmark scene (issue 12), everything in one glTF so that
//! Blender's importer sees the same scene as epbr: a 5 x 4 x 2.7 m room whose right wall has
//! two open window holes (no panes: Cycles' shadow rays stop at glass), a sun as a
//! `KHR_lights_punctual` directional light shining through them, a point light (a bare bulb
//! over the sofa), a spot light over the table, an emissive ceiling panel, and a planked
//! floor texture. Every material is Lambert (specular 0, roughness 1, metallic 0) and double
//! sided, so both renderers treat thin walls alike; the room is open only at the windows.

use crate::geom::{Mesh, cuboid, quad_tiled, wall_with_holes};
use crate::gltf::{Doc, Mat};
use crate::textures as tx;
use glam::Vec3;
use std::path::Path;

fn lambert(name: &str, rgb: [f32; 3]) -> Mat {
    let mut m = Mat::new(name, rgb, 1.0, 0.0);
    m.specular = Some(0.0);
    m.double_sided = true;
    m
}

pub fn write(root: &Path) {
    let dir = root.join("daylit-room");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("textures")).unwrap();

    // A small plank texture (128 px, 4 planks across, repeated every metre).
    let n = 128;
    let (wood, _, _) = tx::planks(n, 4, 12);
    let wood: Vec<Vec3> = wood.iter().map(|c| *c * 1.4).collect();
    tx::save_srgb(&dir.join("textures/floor_basecolor.png"), n, &wood);

    let mut doc = Doc::default();
    let mut floor = lambert("floor_planks", [1.0; 3]);
    floor.base_tex = Some(doc.texture("textures/floor_basecolor.png"));
    let floor = doc.material(&floor);
    let wall = doc.material(&lambert("wall_paint", [0.78, 0.76, 0.72]));
    let ceiling = doc.material(&lambert("ceiling_paint", [0.85, 0.85, 0.85]));
    let sofa = doc.material(&lambert("sofa_fabric", [0.22, 0.30, 0.45]));
    let wood_dark = doc.material(&lambert("table_wood", [0.35, 0.22, 0.12]));
    let shelf = doc.material(&lambert("shelf_white", [0.70, 0.70, 0.68]));
    let rug = doc.material(&lambert("rug_red", [0.55, 0.15, 0.12]));
    let mut panel = Mat::emitter("ceiling_panel", [24.0, 22.4, 20.0]);
    panel.base = Vec3::splat(0.8).extend(1.0);
    panel.specular = Some(0.0);
    let panel = doc.material(&panel);

    // --- the room: x in [0, 5], y in [0, 2.7], z in [0, 4]; windows in the wall x = 5 ----
    let (lx, lz, h) = (5.0, 4.0, 2.7);
    doc.object(
        "floor",
        &quad_tiled(Vec3::new(0.0, 0.0, lz), Vec3::X * lx, Vec3::NEG_Z * lz, 1.0),
        floor,
        false,
    );
    doc.object(
        "ceiling",
        &quad_tiled(Vec3::new(0.0, h, 0.0), Vec3::X * lx, Vec3::Z * lz, 1.0),
        ceiling,
        false,
    );
    // Window holes along the wall x = 5 (s runs along +z from z = 0, t up from the floor).
    let holes = [[0.5, 0.9, 1.6, 2.3], [2.2, 0.9, 3.3, 2.3]];
    let walls = Mesh::merged(&[
        wall_with_holes(Vec3::ZERO, Vec3::X * lx, Vec3::Y * h, &[], 1.0),
        wall_with_holes(
            Vec3::new(lx, 0.0, lz),
            Vec3::NEG_X * lx,
            Vec3::Y * h,
            &[],
            1.0,
        ),
        wall_with_holes(
            Vec3::new(lx, 0.0, 0.0),
            Vec3::Z * lz,
            Vec3::Y * h,
            &holes,
            1.0,
        ),
        wall_with_holes(
            Vec3::new(0.0, 0.0, lz),
            Vec3::NEG_Z * lz,
            Vec3::Y * h,
            &[],
            1.0,
        ),
    ]);
    doc.object("walls", &walls, wall, false);

    // --- furniture -------------------------------------------------------------------
    let sofa_m = Mesh::merged(&[
        cuboid(Vec3::new(0.3, 0.0, 1.2), Vec3::new(1.2, 0.45, 3.2), 0.0),
        cuboid(Vec3::new(0.1, 0.0, 1.2), Vec3::new(0.3, 0.9, 3.2), 0.0),
        cuboid(Vec3::new(0.1, 0.0, 1.0), Vec3::new(1.2, 0.65, 1.2), 0.0),
        cuboid(Vec3::new(0.1, 0.0, 3.2), Vec3::new(1.2, 0.65, 3.4), 0.0),
    ]);
    doc.object("sofa", &sofa_m, sofa, false);
    let mut table = vec![cuboid(
        Vec3::new(2.2, 0.70, 1.4),
        Vec3::new(3.4, 0.75, 2.4),
        0.0,
    )];
    for (x, z) in [(2.25, 1.45), (3.3, 1.45), (2.25, 2.3), (3.3, 2.3)] {
        table.push(cuboid(
            Vec3::new(x, 0.0, z),
            Vec3::new(x + 0.05, 0.70, z + 0.05),
            0.0,
        ));
    }
    doc.object("table", &Mesh::merged(&table), wood_dark, false);
    let shelf_m = Mesh::merged(&[
        cuboid(Vec3::new(1.5, 0.0, 0.0), Vec3::new(3.0, 0.05, 0.35), 0.0),
        cuboid(Vec3::new(1.5, 0.9, 0.0), Vec3::new(3.0, 0.95, 0.35), 0.0),
        cuboid(Vec3::new(1.5, 1.8, 0.0), Vec3::new(3.0, 1.85, 0.35), 0.0),
        cuboid(Vec3::new(1.5, 0.0, 0.0), Vec3::new(1.55, 1.85, 0.35), 0.0),
        cuboid(Vec3::new(2.95, 0.0, 0.0), Vec3::new(3.0, 1.85, 0.35), 0.0),
    ]);
    doc.object("shelf", &shelf_m, shelf, false);
    doc.object(
        "rug",
        &cuboid(Vec3::new(1.6, 0.0, 1.0), Vec3::new(4.0, 0.01, 2.8), 0.0),
        rug,
        false,
    );
    // The emissive panel: 0.6 x 0.6 m, 1 cm below the ceiling, facing down.
    doc.object(
        "ceiling_panel",
        &quad_tiled(
            Vec3::new(1.2, h - 0.01, 2.9),
            Vec3::X * 0.6,
            Vec3::Z * 0.6,
            0.6,
        ),
        panel,
        false,
    );

    // --- lights: the sun through the windows, a bulb, a spot over the table -------------
    // The sun travels toward -x, down and slightly toward +z: elevation 30 degrees.
    let sun = Vec3::new(-0.82, -0.5, 0.28).normalize();
    doc.directional_light(
        "sun",
        Vec3::new(6.0, 3.0, 2.0),
        sun,
        [1.0, 0.95, 0.88],
        10000.0,
    );
    doc.point_light("bulb", Vec3::new(0.7, 1.7, 0.6), [1.0, 0.85, 0.65], 240.0);
    doc.spot_light(
        "table_spot",
        Vec3::new(2.8, 2.6, 1.9),
        Vec3::NEG_Y,
        [1.0, 0.95, 0.9],
        1600.0,
        20.0,
        35.0,
    );

    doc.camera(
        "main",
        Vec3::new(0.35, 1.55, 3.75),
        Vec3::new(4.2, 0.8, 1.0),
        55.0,
        16.0 / 9.0,
    );
    doc.write(&dir, "daylit-room").unwrap();
}
