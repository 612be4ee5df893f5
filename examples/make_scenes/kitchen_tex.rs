//! The kitchen's procedural textures (tiles, stone, brushed metal, light panel, door glass).

use crate::textures as tx;
use glam::Vec3;
use std::path::Path;

/// The kitchen's procedural textures, written to `dir/textures`.
pub fn write(dir: &Path) {
    let t = |name: &str| dir.join("textures").join(name);
    // --- textures -------------------------------------------------------------------
    let n = 256;
    // Floor: 3 x 3 stone tiles per texture repeat.
    let (fc, fm, fh) = tx::tiles(
        n,
        3,
        Vec3::new(0.42, 0.40, 0.37),
        Vec3::new(0.16, 0.15, 0.14),
        51,
    );
    tx::save_srgb(&t("floor_tiles_basecolor.png"), n, &fc);
    let mr: Vec<Vec3> = fm
        .iter()
        .map(|m| Vec3::new(0.0, 0.9 - 0.55 * m, 0.0))
        .collect();
    tx::save_linear(&t("floor_tiles_metal_rough.png"), n, &mr);
    tx::save_linear(
        &t("floor_tiles_normal.png"),
        n,
        &tx::normal_map(n, &fh, 1.2, 1.0),
    );
    // Specular weight (A channel): glazed tile 1, porous grout 0.1.
    let spec_a: Vec<f32> = fm.iter().map(|m| 0.1 + 0.9 * m).collect();
    tx::save_linear_rgba(
        &t("floor_tiles_specular.png"),
        n,
        &vec![Vec3::ONE; spec_a.len()],
        &spec_a,
    );
    // Backsplash: 4 x 4 (0.15 m) glossy glazed tiles per repeat.
    let (bc, bm, bh) = tx::tiles(
        n,
        4,
        Vec3::new(0.55, 0.72, 0.68),
        Vec3::new(0.42, 0.42, 0.40),
        61,
    );
    tx::save_srgb(&t("backsplash_basecolor.png"), n, &bc);
    let mr: Vec<Vec3> = bm
        .iter()
        .map(|m| Vec3::new(0.0, 0.8 - 0.72 * m, 0.0))
        .collect();
    tx::save_linear(&t("backsplash_metal_rough.png"), n, &mr);
    tx::save_linear(
        &t("backsplash_normal.png"),
        n,
        &tx::normal_map(n, &bh, 0.6, 1.0),
    );
    let stone = tx::field(n, |u, v| {
        let a = tx::fbm(u, v, 8, 5, 71);
        let speck = if tx::hash((u * 256.0) as i32, (v * 256.0) as i32, 72) > 0.93 {
            0.5
        } else {
            1.0
        };
        Vec3::new(0.80, 0.78, 0.74) * (0.85 + 0.2 * a) * speck
    });
    tx::save_srgb(&t("countertop_basecolor.png"), n, &stone);
    let brushed: Vec<Vec3> = tx::brushed(n, 1.0, 81)
        .iter()
        .map(|r| Vec3::new(0.0, *r, 1.0))
        .collect();
    tx::save_linear(&t("brushed_metal_rough.png"), n, &brushed);
    // Ceiling panel: 2 x 4 diffuser cells in a dim frame (emissive, sRGB).
    let panel = tx::field(n, |u, v| {
        // 4 x 2 cells of 0.3 x 0.3 m on the 1.2 x 0.6 m panel; 15 mm frames between them.
        let (fx, fy) = ((u * 4.0).fract(), (v * 2.0).fract());
        let e = (fx.min(1.0 - fx) * 0.3).min(fy.min(1.0 - fy) * 0.3);
        Vec3::splat(0.12 + 0.88 * tx::smoothstep(0.012, 0.02, e))
    });
    tx::save_srgb(&t("light_panel_emissive.png"), n, &panel);
    // Cabinet doors: clear glass (R = 1) in an opaque frame with one horizontal muntin (R = 0).
    let door = tx::field(n, |u, v| {
        let e = u.min(1.0 - u).min(v.min(1.0 - v));
        let frame = e < 0.08 || (v - 0.5).abs() < 0.025;
        Vec3::splat(if frame { 0.0 } else { 1.0 })
    });
    tx::save_linear(&t("cabinet_door_transmission.png"), n, &door);
}
