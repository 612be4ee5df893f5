//! scenes/kitchen: a closed 4 x 3.5 x 2.6 m kitchen lit only by interior lights: an emissive
//! ceiling panel (emissive texture + KHR_materials_emissive_strength) and KHR_lights_punctual
//! spot and point lights. Glossy tiles, brushed and polished metal, rough glass cabinet doors.

use crate::geom::*;
use crate::gltf::{Doc, Mat};
use glam::{Vec2, Vec3};
use std::path::Path;

pub fn write(root: &Path) {
    let dir = root.join("kitchen");
    std::fs::create_dir_all(dir.join("textures")).unwrap();

    crate::kitchen_tex::write(&dir);

    // --- materials ------------------------------------------------------------------
    let mut doc = Doc::default();
    let (fs, fz) = (4.0 / 1.2, 3.5 / 1.2);
    let mut floor = Mat::new("floor_tiles", [1.0; 3], 1.0, 0.0);
    floor.base_tex = Some(
        doc.texture("textures/floor_tiles_basecolor.png")
            .tiled(fs, fz),
    );
    floor.mr_tex = Some(
        doc.texture("textures/floor_tiles_metal_rough.png")
            .tiled(fs, fz),
    );
    floor.normal_tex = Some(doc.texture("textures/floor_tiles_normal.png").tiled(fs, fz));
    floor.specular = Some(1.0);
    floor.specular_tex = Some(
        doc.texture("textures/floor_tiles_specular.png")
            .tiled(fs, fz),
    );
    let floor = doc.material(&floor);
    let bs = 3.2 / 0.6; // one 0.6 m repeat of 4 tiles along a 3.2 m backsplash
    let mut back = Mat::new("backsplash_tiles", [1.0; 3], 1.0, 0.0);
    back.base_tex = Some(
        doc.texture("textures/backsplash_basecolor.png")
            .tiled(bs, 1.0),
    );
    back.mr_tex = Some(
        doc.texture("textures/backsplash_metal_rough.png")
            .tiled(bs, 1.0),
    );
    back.normal_tex = Some(doc.texture("textures/backsplash_normal.png").tiled(bs, 1.0));
    let back = doc.material(&back);
    let lambert = |doc: &mut Doc, name: &str, c: [f32; 3]| {
        let mut m = Mat::new(name, c, 1.0, 0.0);
        m.specular = Some(0.0); // KHR_materials_specular 0: pure Lambert
        doc.material(&m)
    };
    let wall = lambert(&mut doc, "wall_paint", [0.78, 0.74, 0.66]);
    let ceiling = lambert(&mut doc, "ceiling_paint", [0.85, 0.85, 0.85]);
    let cab = doc.material(&Mat::new("cabinet_paint", [0.33, 0.42, 0.36], 0.45, 0.0));
    let cab_in = lambert(&mut doc, "cabinet_inside", [0.75, 0.72, 0.65]);
    let mut top = Mat::new("countertop_quartz", [1.0; 3], 0.12, 0.0);
    top.base_tex = Some(
        doc.texture("textures/countertop_basecolor.png")
            .tiled(2.0, 2.0),
    );
    top.ior = Some(1.7);
    let top = doc.material(&top);
    let mut steel = Mat::new("brushed_steel", [0.77, 0.77, 0.78], 0.35, 1.0);
    steel.mr_tex = Some(doc.texture("textures/brushed_metal_rough.png"));
    steel.double_sided = true;
    let steel = doc.material(&steel);
    let chrome = doc.material(&Mat::new("polished_chrome", [0.9, 0.9, 0.92], 0.05, 1.0));
    let copper = doc.material(&Mat::new("copper", [0.95, 0.64, 0.54], 0.15, 1.0));
    let cooktop = doc.material(&Mat::new(
        "black_glass_ceramic",
        [0.02, 0.02, 0.02],
        0.05,
        0.0,
    ));
    let mut door = Mat::glass("cabinet_door_glass", 0.2);
    door.transmission_tex = Some(doc.texture("textures/cabinet_door_transmission.png"));
    let door = doc.material(&door);
    let led = doc.material(&Mat::emitter("cabinet_led", [14.0, 12.5, 10.0]));
    let mut water = Mat::glass("water_jug", 0.0);
    water.ior = Some(1.33);
    let water = doc.material(&water);
    let mut jar = Mat::glass("jar_glass", 0.0);
    jar.ior = Some(1.5);
    let jar = doc.material(&jar);
    let mut panel = Mat::emitter("ceiling_panel", [12.0, 11.5, 10.5]);
    panel.emissive_tex = Some(doc.texture("textures/light_panel_emissive.png"));
    let panel = doc.material(&panel);

    // --- room -----------------------------------------------------------------------
    let (x0, x1, z0, z1, h) = (-2.0, 2.0, -1.75, 1.75, 2.6);
    let floor_m = quad(
        Vec3::new(x0, 0.0, z1),
        Vec3::X * 4.0,
        Vec3::NEG_Z * 3.5,
        Vec2::ONE,
    );
    doc.object("floor", &floor_m, floor, true);
    let ceil_m = quad(
        Vec3::new(x0, h, z0),
        Vec3::X * 4.0,
        Vec3::Z * 3.5,
        Vec2::ONE,
    );
    doc.object("ceiling", &ceil_m, ceiling, false);
    let walls = Mesh::merged(&[
        quad_tiled(Vec3::new(x0, 0.0, z0), Vec3::X * 4.0, Vec3::Y * h, 1.0),
        quad_tiled(Vec3::new(x1, 0.0, z1), Vec3::NEG_X * 4.0, Vec3::Y * h, 1.0),
        quad_tiled(Vec3::new(x1, 0.0, z0), Vec3::Z * 3.5, Vec3::Y * h, 1.0),
        quad_tiled(Vec3::new(x0, 0.0, z1), Vec3::NEG_Z * 3.5, Vec3::Y * h, 1.0),
    ]);
    doc.object("walls", &walls, wall, false);
    let splash = quad(
        Vec3::new(x0, 0.9, z0 + 0.002),
        Vec3::X * 3.2,
        Vec3::Y * 0.6,
        Vec2::ONE,
    );
    doc.object("backsplash", &splash, back, true);

    // --- counter run along the back wall, fridge, hood ------------------------------
    let base = Mesh::merged(&[
        cuboid(Vec3::new(x0, 0.1, z0), Vec3::new(1.2, 0.86, -1.15), 0.0),
        cuboid(Vec3::new(x0, 0.0, z0), Vec3::new(1.2, 0.1, -1.22), 0.0),
    ]);
    doc.object("base_cabinets", &base, cab, false);
    let mut handles = vec![];
    for i in 0..4 {
        let x = -1.6 + 0.8 * i as f32;
        handles.push(cuboid_c(
            Vec3::new(x, 0.78, -1.135),
            Vec3::new(0.07, 0.008, 0.015),
            0.0,
        ));
    }
    handles.push(cuboid_c(
        Vec3::new(1.32, 1.1, -1.03),
        Vec3::new(0.012, 0.35, 0.02),
        0.0,
    ));
    let faucet = Mesh::merged(&[
        cylinder(Vec3::new(-0.9, 0.0, -1.6), 0.022, 0.018, 0.9, 1.2, 24, true),
        cuboid(
            Vec3::new(-0.915, 1.18, -1.6),
            Vec3::new(-0.885, 1.205, -1.38),
            0.0,
        ),
    ]);
    doc.object(
        "chrome_handles_faucet",
        &Mesh::merged(&[Mesh::merged(&handles), faucet]),
        chrome,
        false,
    );
    let counter = cuboid(Vec3::new(x0, 0.86, z0), Vec3::new(1.22, 0.9, -1.12), 0.0);
    let island_top = cuboid(Vec3::new(-0.75, 0.86, 0.1), Vec3::new(0.75, 0.9, 0.9), 0.0);
    doc.object(
        "countertops",
        &Mesh::merged(&[counter, island_top]),
        top,
        false,
    );
    let island = cuboid(Vec3::new(-0.7, 0.0, 0.15), Vec3::new(0.7, 0.86, 0.85), 0.0);
    doc.object("island", &island, cab, false);
    let ct = quad(
        Vec3::new(0.25, 0.9015, -1.25),
        Vec3::X * 0.6,
        Vec3::NEG_Z * 0.4,
        Vec2::ONE,
    );
    doc.object("cooktop", &ct, cooktop, false);
    let steel_m = Mesh::merged(&[
        cuboid(Vec3::new(1.25, 0.0, z0), Vec3::new(1.95, 2.0, -1.05), 0.0), // fridge
        cuboid(Vec3::new(0.2, 1.65, z0), Vec3::new(0.9, 1.95, -1.3), 0.0),  // hood
        cuboid(Vec3::new(0.42, 1.95, z0), Vec3::new(0.68, h, -1.55), 0.0),  // chimney
        // Pendant shades over the island (open cones) and their cords.
        cylinder(Vec3::new(-0.4, 0.0, 0.5), 0.14, 0.05, 1.75, 1.95, 32, false),
        cylinder(Vec3::new(0.4, 0.0, 0.5), 0.14, 0.05, 1.75, 1.95, 32, false),
        cylinder(Vec3::new(-0.4, 0.0, 0.5), 0.006, 0.006, 1.95, h, 8, false),
        cylinder(Vec3::new(0.4, 0.0, 0.5), 0.006, 0.006, 1.95, h, 8, false),
    ]);
    doc.object("brushed_steel", &steel_m, steel, false);

    // --- wall cabinets with rough glass doors ---------------------------------------
    let (cx0, cx1, cy0, cy1, cz) = (-1.9, -0.1, 1.55, 2.3, -1.42);
    let th = 0.02;
    let carcass = Mesh::merged(&[
        cuboid(Vec3::new(cx0, cy0, z0), Vec3::new(cx1, cy0 + th, cz), 0.0),
        cuboid(Vec3::new(cx0, cy1 - th, z0), Vec3::new(cx1, cy1, cz), 0.0),
        cuboid(Vec3::new(cx0, cy0, z0), Vec3::new(cx0 + th, cy1, cz), 0.0),
        cuboid(Vec3::new(cx1 - th, cy0, z0), Vec3::new(cx1, cy1, cz), 0.0),
        cuboid(
            Vec3::new(-1.0 - th / 2.0, cy0, z0),
            Vec3::new(-1.0 + th / 2.0, cy1, cz),
            0.0,
        ),
        cuboid(
            Vec3::new(cx0, 1.915, z0),
            Vec3::new(cx1, 1.935, cz - 0.01),
            0.0,
        ),
    ]);
    doc.object("wall_cabinets", &carcass, cab_in, false);
    let doors = Mesh::merged(&[
        quad(
            Vec3::new(cx0, cy0, cz + 0.005),
            Vec3::X * 0.9,
            Vec3::Y * (cy1 - cy0),
            Vec2::ONE,
        ),
        quad(
            Vec3::new(-1.0, cy0, cz + 0.005),
            Vec3::X * 0.9,
            Vec3::Y * (cy1 - cy0),
            Vec2::ONE,
        ),
    ]);
    doc.object("cabinet_doors", &doors, door, false);
    let mut jars = vec![];
    let mut cups = vec![];
    for i in 0..4 {
        let x = -1.75 + 0.42 * i as f32;
        jars.push(cylinder(
            Vec3::new(x, 0.0, -1.6),
            0.05,
            0.05,
            1.935,
            2.1,
            24,
            true,
        ));
        cups.push(cylinder(
            Vec3::new(x + 0.2, 0.0, -1.58),
            0.04,
            0.045,
            cy0 + th,
            cy0 + th + 0.1,
            24,
            true,
        ));
    }
    doc.object("jars", &Mesh::merged(&jars), jar, false);
    // LED strips under the cabinet top and under the shelf, facing down (area emitters inside
    // the rough glass, so the cabinet interior is lit directly).
    let mut strips = vec![];
    for x in [cx0 + th + 0.04, -1.0 + th / 2.0 + 0.04] {
        for y in [cy1 - th - 0.001, 1.915 - 0.001] {
            strips.push(quad(
                Vec3::new(x, y, -1.495),
                Vec3::X * 0.78,
                Vec3::Z * 0.025,
                Vec2::ONE,
            ));
        }
    }
    doc.object("cabinet_led_strips", &Mesh::merged(&strips), led, false);
    doc.object("cups", &Mesh::merged(&cups), copper, false);

    // --- island props ------------------------------------------------------------------
    doc.object(
        "water_jug",
        &cylinder(Vec3::new(-0.35, 0.0, 0.45), 0.07, 0.06, 0.9, 1.14, 32, true),
        water,
        false,
    );
    doc.object(
        "copper_pot",
        &cylinder(Vec3::new(0.25, 0.0, 0.55), 0.13, 0.13, 0.9, 1.03, 32, true),
        copper,
        false,
    );
    doc.object(
        "chrome_sphere",
        &sphere(Vec3::new(-0.05, 0.98, 0.3), 0.08, 32, 16),
        chrome,
        false,
    );

    // --- lights --------------------------------------------------------------------------
    let housing = cuboid(
        Vec3::new(-0.63, 2.595, -0.53),
        Vec3::new(0.63, h, 0.13),
        0.0,
    );
    doc.object("panel_housing", &housing, ceiling, false);
    let pm = quad(
        Vec3::new(-0.6, 2.592, -0.5),
        Vec3::X * 1.2,
        Vec3::Z * 0.6,
        Vec2::ONE,
    );
    doc.object("ceiling_panel", &pm, panel, false);
    let warm = [1.0, 0.86, 0.7];
    doc.spot_light(
        "pendant_left",
        Vec3::new(-0.4, 1.74, 0.5),
        Vec3::NEG_Y,
        warm,
        900.0,
        25.0,
        40.0,
    );
    doc.spot_light(
        "pendant_right",
        Vec3::new(0.4, 1.74, 0.5),
        Vec3::NEG_Y,
        warm,
        900.0,
        25.0,
        40.0,
    );
    doc.spot_light(
        "hood_light",
        Vec3::new(0.55, 1.63, -1.52),
        Vec3::NEG_Y,
        [1.0, 0.95, 0.85],
        350.0,
        30.0,
        55.0,
    );
    doc.point_light(
        "corner_light",
        Vec3::new(1.5, 2.3, 1.3),
        [1.0, 0.9, 0.78],
        250.0,
    );

    // --- cameras -------------------------------------------------------------------------
    let a = 16.0 / 9.0;
    doc.camera(
        "main",
        Vec3::new(1.75, 1.65, 1.6),
        Vec3::new(-0.5, 1.0, -1.3),
        62.0,
        a,
    );
    doc.camera(
        "counter",
        Vec3::new(-0.3, 1.35, 0.0),
        Vec3::new(-0.7, 1.05, -1.75),
        55.0,
        a,
    );
    doc.camera(
        "cabinets",
        Vec3::new(0.2, 1.75, -0.3),
        Vec3::new(-1.0, 1.9, -1.6),
        50.0,
        a,
    );
    doc.camera(
        "island",
        Vec3::new(1.3, 1.3, 1.55),
        Vec3::new(0.0, 0.95, 0.5),
        45.0,
        a,
    );
    doc.write(&dir, "kitchen").unwrap();

    let toml = "# Generated by `cargo run --release --example make_scenes`; do not edit by hand.\n\
                name = \"kitchen\"\nunit = \"m\"\n\n[render]\nspp = 32\nmax_depth = 12\nseed = 0\nwidth = 640\nheight = 360\n\n\
                [[model]]\npath = \"kitchen.gltf\"\npunctual_scale = 1.0\n";
    std::fs::write(dir.join("scene.toml"), toml).unwrap();
}
