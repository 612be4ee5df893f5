//! scenes/living-room: a 6 x 5 x 2.7 m room lit through three glass windows by a Preetham sky
//! (sky.exr) and the sun as an analytic disk; glass coffee table, mirror, metal floor lamp
//! with emissive diffusers, textured floor and walls, four named cameras.

use crate::geom::*;
use crate::gltf::{Doc, Mat};
use crate::sky;
use crate::textures as tx;
use glam::{Vec2, Vec3};
use std::path::Path;

/// Exposure applied to sky and sun (the EXR and `sky::Sky` hold physical radiance).
pub const EXPOSURE: f32 = 0.1;
/// Sun elevation and azimuth (degrees; azimuth from +X toward +Z).
pub const SUN_ELEV: f32 = 32.0;
pub const SUN_AZIM: f32 = -25.0;
pub const TURBIDITY: f32 = 3.0;

pub fn sun_dir() -> Vec3 {
    let (e, a) = (SUN_ELEV.to_radians(), SUN_AZIM.to_radians());
    Vec3::new(e.cos() * a.cos(), e.sin(), e.cos() * a.sin())
}

/// Compute the sky once and write it into `dir/sky.exr`.
pub fn write_sky(dir: &Path) -> sky::Sky {
    let s = sky::preetham(512, 256, sun_dir(), TURBIDITY);
    s.write_exr(&dir.join("sky.exr"));
    s
}

pub fn sky_toml(s: &sky::Sky, exposure: f32) -> String {
    let d = s.sun_dir;
    let r = s.sun_radiance * exposure;
    format!(
        "# Preetham 1999 sky, turbidity {TURBIDITY}, sun elevation {SUN_ELEV} deg, azimuth {SUN_AZIM} deg;\n\
         # sky.exr holds physical radiance (W/(m^2 sr) at 683 lm/W); `scale` is the exposure.\n\
         [environment]\nmap = \"sky.exr\"\nrotation_deg = 0.0\nscale = {exposure}\n\n\
         # The sun (physical radiance x the same exposure).\n\
         [sun]\ndirection = [{:.5}, {:.5}, {:.5}]\nangular_diameter_deg = {}\nradiance = [{:.1}, {:.1}, {:.1}]\n",
        d.x,
        d.y,
        d.z,
        sky::SUN_DIAMETER_DEG,
        r.x,
        r.y,
        r.z
    )
}

/// Window frame bars inside a rectangular hole of a wall (hole corners `a` (low) and `b`
/// (high) in world space, wall normal `n`), with a vertical mullion.
fn window_frame(lo: Vec3, hi: Vec3, n: Vec3) -> Mesh {
    let (w, d) = (0.05, 0.06);
    let along = (hi - lo).with_y(0.0).normalize();
    let len = (hi - lo).with_y(0.0).length();
    let nd = n * d;
    let mut parts = vec![];
    let bar = |p0: Vec3, p1: Vec3| {
        let a = p0 - nd;
        let b = p1 + nd;
        cuboid(a.min(b), a.max(b), 0.0)
    };
    let h = hi.y - lo.y;
    let up = Vec3::Y;
    parts.push(bar(lo, lo + along * len + up * w)); // bottom
    parts.push(bar(lo + up * (h - w), lo + along * len + up * h)); // top
    parts.push(bar(lo, lo + along * w + up * h)); // side
    parts.push(bar(lo + along * (len - w), lo + along * len + up * h)); // side
    parts.push(bar(
        lo + along * (0.5 * len - 0.02),
        lo + along * (0.5 * len + 0.02) + up * h,
    )); // mullion
    // Interior sill.
    let s0 = lo - n * 0.02 - up * 0.04 - along * 0.05;
    let s1 = lo + along * (len + 0.05) + n * 0.18;
    parts.push(cuboid(s0.min(s1), s0.max(s1), 0.0));
    Mesh::merged(&parts)
}

pub fn write(root: &Path) {
    let dir = root.join("living-room");
    std::fs::create_dir_all(dir.join("textures")).unwrap();
    let sky = write_sky(&dir);
    let t = |name: &str| dir.join("textures").join(name);

    // --- textures -------------------------------------------------------------------
    let n = 512;
    let (wood, wood_r, wood_h) = tx::planks(n, 8, 11);
    tx::save_srgb(&t("floor_basecolor.png"), n, &wood);
    let mr: Vec<Vec3> = wood_r.iter().map(|r| Vec3::new(0.0, *r, 0.0)).collect();
    tx::save_linear(&t("floor_metal_rough.png"), n, &mr);
    tx::save_linear(
        &t("floor_normal.png"),
        n,
        &tx::normal_map(n, &wood_h, 2.0, 1.0),
    );
    let n2 = 256;
    let (pl, pl_h) = tx::plaster(n2, Vec3::new(0.80, 0.76, 0.70), 21);
    tx::save_srgb(&t("wall_basecolor.png"), n2, &pl);
    tx::save_linear(
        &t("wall_normal.png"),
        n2,
        &tx::normal_map(n2, &pl_h, 1.0, 1.0),
    );
    let rug = tx::field(n2, |u, v| {
        let e = u.min(1.0 - u).min(v.min(1.0 - v));
        let border = tx::smoothstep(0.06, 0.07, e) * (1.0 - tx::smoothstep(0.10, 0.11, e));
        let diamond = (((u - 0.5).abs() + (v - 0.5).abs()) * 14.0).fract();
        let weave = 0.9 + 0.1 * tx::fbm(u, v, 64, 2, 31);
        let field = Vec3::new(0.55, 0.12, 0.10).lerp(
            Vec3::new(0.65, 0.45, 0.25),
            tx::smoothstep(0.4, 0.6, diamond),
        );
        let c = if e < 0.06 {
            Vec3::new(0.1, 0.12, 0.25)
        } else {
            field
        };
        c.lerp(Vec3::new(0.85, 0.8, 0.65), border) * weave
    });
    tx::save_srgb(&t("rug_basecolor.png"), n2, &rug);
    let brushed: Vec<Vec3> = tx::brushed(n2, 1.0, 41)
        .iter()
        .map(|r| Vec3::new(0.0, *r, 1.0))
        .collect();
    tx::save_linear(&t("brushed_metal_rough.png"), n2, &brushed);

    // --- materials ------------------------------------------------------------------
    let mut doc = Doc::default();
    let mut floor = Mat::new("floor_wood", [1.0; 3], 1.0, 0.0);
    floor.base_tex = Some(doc.texture("textures/floor_basecolor.png"));
    floor.mr_tex = Some(doc.texture("textures/floor_metal_rough.png"));
    floor.normal_tex = Some(doc.texture("textures/floor_normal.png"));
    let floor = doc.material(&floor);
    let mut wall = Mat::new("wall_plaster", [1.0; 3], 0.9, 0.0);
    wall.base_tex = Some(doc.texture("textures/wall_basecolor.png"));
    wall.normal_tex = Some(doc.texture("textures/wall_normal.png"));
    wall.specular = Some(0.5);
    let wall = doc.material(&wall);
    let mut ceil = Mat::new("ceiling_paint", [0.85, 0.85, 0.83], 1.0, 0.0);
    ceil.specular = Some(0.0);
    let ceiling = doc.material(&ceil);
    let window = doc.material(&Mat::glass("window_glass", 0.0));
    let frame = doc.material(&Mat::new("frame_paint", [0.85, 0.85, 0.85], 0.4, 0.0));
    let table_glass = doc.material(&Mat::glass("table_glass", 0.0));
    let mut steel = Mat::new("brushed_steel", [0.78, 0.78, 0.80], 0.35, 1.0);
    steel.mr_tex = Some(doc.texture("textures/brushed_metal_rough.png"));
    steel.double_sided = true; // the lamp shade is an open surface (seen from outside)
    let steel = doc.material(&steel);
    let brass = doc.material(&Mat::new("polished_brass", [0.91, 0.78, 0.42], 0.12, 1.0));
    let chrome = doc.material(&Mat::new("chrome", [0.9, 0.9, 0.92], 0.04, 1.0));
    let mirror = doc.material(&Mat::new("mirror", [0.95, 0.95, 0.95], 0.0, 1.0));
    let walnut = doc.material(&Mat::new("walnut", [0.18, 0.10, 0.06], 0.5, 0.0));
    let bulb = doc.material(&Mat::emitter("lamp_diffuser", [12.0, 10.0, 7.2]));
    let mut fabric = Mat::new("sofa_fabric", [0.20, 0.27, 0.36], 1.0, 0.0);
    fabric.specular = Some(0.0);
    let fabric = doc.material(&fabric);
    let mut rugm = Mat::new("rug", [1.0; 3], 1.0, 0.0);
    rugm.base_tex = Some(doc.texture("textures/rug_basecolor.png"));
    rugm.specular = Some(0.0);
    let rug = doc.material(&rugm);

    // --- the room (inward-facing, closed except the window openings) ----------------
    let (x0, x1, z0, z1, h) = (-3.0, 3.0, -2.5, 2.5, 2.7);
    let floor_m = quad_tiled(
        Vec3::new(x0, 0.0, z1),
        Vec3::X * 6.0,
        Vec3::NEG_Z * 5.0,
        2.0,
    );
    doc.object("floor", &floor_m, floor, true);
    let ceil_m = quad_tiled(Vec3::new(x0, h, z0), Vec3::X * 6.0, Vec3::Z * 5.0, 2.0);
    doc.object("ceiling", &ceil_m, ceiling, false);
    // Right wall (x = 3): two windows; back wall (z = -2.5): one wide window.
    let right_holes = [[0.6, 0.75, 2.1, 2.4], [2.9, 0.75, 4.4, 2.4]];
    let back_holes = [[1.8, 0.6, 4.2, 2.4]];
    let walls = Mesh::merged(&[
        wall_with_holes(
            Vec3::new(x0, 0.0, z0),
            Vec3::X * 6.0,
            Vec3::Y * h,
            &back_holes,
            1.0,
        ),
        wall_with_holes(
            Vec3::new(x1, 0.0, z1),
            Vec3::NEG_X * 6.0,
            Vec3::Y * h,
            &[],
            1.0,
        ),
        wall_with_holes(
            Vec3::new(x1, 0.0, z0),
            Vec3::Z * 5.0,
            Vec3::Y * h,
            &right_holes,
            1.0,
        ),
        wall_with_holes(
            Vec3::new(x0, 0.0, z1),
            Vec3::NEG_Z * 5.0,
            Vec3::Y * h,
            &[],
            1.0,
        ),
    ]);
    doc.object("walls", &walls, wall, true);
    let mut panes = vec![];
    let mut frames = vec![];
    for hh in right_holes {
        let lo = Vec3::new(x1, hh[1], z0 + hh[0]);
        let hi = Vec3::new(x1, hh[3], z0 + hh[2]);
        panes.push(quad(
            lo,
            Vec3::Z * (hh[2] - hh[0]),
            Vec3::Y * (hh[3] - hh[1]),
            Vec2::ONE,
        ));
        frames.push(window_frame(lo, hi, Vec3::NEG_X));
    }
    for hh in back_holes {
        let lo = Vec3::new(x0 + hh[0], hh[1], z0);
        let hi = Vec3::new(x0 + hh[2], hh[3], z0);
        panes.push(quad(
            lo,
            Vec3::X * (hh[2] - hh[0]),
            Vec3::Y * (hh[3] - hh[1]),
            Vec2::ONE,
        ));
        frames.push(window_frame(lo, hi, Vec3::Z));
    }
    doc.object("window_panes", &Mesh::merged(&panes), window, false);
    doc.object("window_frames", &Mesh::merged(&frames), frame, false);

    // --- furniture --------------------------------------------------------------------
    let tc = Vec3::new(0.5, 0.0, 0.3); // coffee table centre on the floor
    let rug_m = quad(
        tc + Vec3::new(-1.3, 0.004, 0.85),
        Vec3::X * 2.6,
        Vec3::NEG_Z * 1.7,
        Vec2::ONE,
    );
    doc.object("rug", &rug_m, rug, false);
    let top = cuboid_c(tc + Vec3::Y * 0.43, Vec3::new(0.6, 0.01, 0.35), 0.0);
    doc.object("coffee_table_top", &top, table_glass, false);
    let legs: Vec<Mesh> = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
        .iter()
        .map(|(sx, sz)| {
            cylinder(
                tc + Vec3::new(sx * 0.52, 0.0, sz * 0.28),
                0.018,
                0.018,
                0.004,
                0.42,
                16,
                true,
            )
        })
        .collect();
    doc.object("coffee_table_legs", &Mesh::merged(&legs), steel, false);
    doc.object(
        "chrome_ball",
        &sphere(tc + Vec3::new(-0.2, 0.44 + 0.07, 0.05), 0.07, 32, 16),
        chrome,
        false,
    );
    let bowl = cylinder(
        tc + Vec3::new(0.25, 0.44, -0.08),
        0.05,
        0.11,
        0.0,
        0.07,
        32,
        true,
    );
    doc.object("brass_bowl", &bowl, brass, false);

    // Sofa against the left wall, facing +x; mirror above it.
    let sofa = Mesh::merged(&[
        cuboid(
            Vec3::new(-2.85, 0.0, -1.05),
            Vec3::new(-2.15, 0.1, 1.05),
            0.0,
        ),
        cuboid(Vec3::new(-2.9, 0.1, -1.1), Vec3::new(-2.05, 0.45, 1.1), 0.0),
        cuboid(Vec3::new(-2.95, 0.1, -1.1), Vec3::new(-2.72, 0.9, 1.1), 0.0),
        cuboid(
            Vec3::new(-2.95, 0.1, -1.28),
            Vec3::new(-2.05, 0.62, -1.1),
            0.0,
        ),
        cuboid(
            Vec3::new(-2.95, 0.1, 1.1),
            Vec3::new(-2.05, 0.62, 1.28),
            0.0,
        ),
    ]);
    doc.object("sofa", &sofa, fabric, false);
    let mirror_m = quad(
        Vec3::new(x0 + 0.025, 1.15, 0.8),
        Vec3::NEG_Z * 1.6,
        Vec3::Y * 0.9,
        Vec2::ONE,
    );
    doc.object("mirror", &mirror_m, mirror, false);
    let mframe = cuboid(
        Vec3::new(x0, 1.1, -0.85),
        Vec3::new(x0 + 0.02, 2.1, 0.85),
        0.0,
    );
    doc.object("mirror_frame", &mframe, walnut, false);

    // Floor lamp in the back-left corner: brass base, brushed pole and shade, emissive diffusers.
    let lp = Vec3::new(-2.4, 0.0, -1.95);
    doc.object(
        "lamp_base",
        &cylinder(lp, 0.17, 0.15, 0.0, 0.03, 32, true),
        brass,
        false,
    );
    let shade = cylinder(lp, 0.22, 0.13, 1.32, 1.6, 32, false);
    let metal = Mesh::merged(&[cylinder(lp, 0.014, 0.014, 0.03, 1.42, 12, true), shade]);
    doc.object("lamp_pole_shade", &metal, steel, false);
    // The "bulb": two emissive diffusers closing the shade, facing down and up. Large, dim
    // emitters that light sampling finds directly (a tiny bright bulb inside a shade lights
    // the room only through the shade, as fireflies).
    let diffusers = Mesh::merged(&[
        disk(lp + Vec3::Y * 1.325, 0.216, 32, false),
        disk(lp + Vec3::Y * 1.595, 0.128, 32, true),
    ]);
    doc.object("lamp_diffusers", &diffusers, bulb, false);

    // --- cameras (16:9) -------------------------------------------------------------------
    let a = 16.0 / 9.0;
    doc.camera(
        "main",
        Vec3::new(2.55, 1.45, 2.25),
        Vec3::new(-0.9, 0.75, -1.3),
        62.0,
        a,
    );
    doc.camera(
        "table",
        Vec3::new(1.9, 0.95, 1.55),
        Vec3::new(0.45, 0.4, 0.25),
        45.0,
        a,
    );
    doc.camera(
        "mirror",
        Vec3::new(0.4, 1.55, 1.9),
        Vec3::new(-3.0, 1.5, -0.3),
        50.0,
        a,
    );
    doc.camera(
        "windows",
        Vec3::new(-2.0, 1.35, 2.0),
        Vec3::new(3.0, 1.3, -0.6),
        58.0,
        a,
    );
    doc.write(&dir, "living-room").unwrap();

    let toml = format!(
        "# Generated by `cargo run --release --example make_scenes`; do not edit by hand.\n\
         name = \"living-room\"\nunit = \"m\"\n\n[render]\nspp = 64\nmax_depth = 12\nseed = 0\nwidth = 640\nheight = 360\n\n\
         [[model]]\npath = \"living-room.gltf\"\n\n{}",
        sky_toml(&sky, EXPOSURE)
    );
    std::fs::write(dir.join("scene.toml"), toml).unwrap();
}
