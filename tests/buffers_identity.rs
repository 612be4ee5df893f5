//! The identity that ties the intrinsic buffers X to the image,
//! `beauty = Le + (1-T)(1-M) A E + ks (F0 S1 + S2) + T (1-F0) Q`, `F0 = lerp(F0_eta, A, M)`,
//! checked with every factor read back from the buffers (as a compositor would), on the
//! Cornell box (through the loader) and on a scene built in code with metal, rough and smooth
//! glass, textures, a normal map, an environment and an emissive quad.

mod support;

use epbr::render::film::Film;
use epbr::render::{Integrator, RenderSettings};
use epbr::scene::texture::Filter;
use epbr::scene::{Environment, Material, Scene, TexRef, Texture, WrapMode};
use glam::{Vec3, Vec4};
use support::*;

/// Floor of the denominator of the relative error (radiance units): pixels darker than this
/// are compared in absolute terms (1e-10 there).
const EPS: f64 = 1e-6;

fn texture(name: &str, w: u32, h: u32, texels: Vec<Vec4>, filter: Filter) -> Texture {
    Texture {
        name: name.into(),
        width: w,
        height: h,
        texels: texels.into(),
        wrap_s: WrapMode::Repeat,
        wrap_t: WrapMode::Repeat,
        filter,
    }
}

/// A small deterministic pseudo-random sequence in [0, 1) (no RNG dependency in tests).
fn hash01(i: u32) -> f32 {
    let mut x = i.wrapping_mul(0x9E37_79B9) ^ 0x85EB_CA6B;
    x ^= x >> 16;
    x = x.wrapping_mul(0x7FEB_352D);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846C_A68B);
    x ^= x >> 16;
    (x >> 8) as f32 / (1u32 << 24) as f32
}

/// Materials of the mixed scene, by index.
mod mat {
    pub const FLOOR_TEXTURED: u32 = 0;
    pub const METAL: u32 = 1;
    pub const ROUGH_GLASS: u32 = 2;
    pub const SMOOTH_GLASS: u32 = 3;
    pub const NORMAL_MAPPED: u32 = 4;
    pub const EMITTER: u32 = 5;
    pub const HALF_METAL_LOW_KS: u32 = 6;
    pub const PLASTIC: u32 = 7;
    pub const COUNT: usize = 8;
}

/// Which materials carry textures (the default-mode identity excludes them).
fn textured(m: &Material) -> bool {
    m.base_color_tex.is_some()
        || m.metallic_roughness_tex.is_some()
        || m.normal_tex.is_some()
        || m.transmission_tex.is_some()
        || m.specular_tex.is_some()
        || m.emission_tex.is_some()
}

/// Metal (m = 1, r = 0.3), rough glass (t = 1, r = 0.3), a smooth pane (t = 1, r = 0), a
/// floor with a checker base colour and a roughness/metal texture, a normal-mapped back wall,
/// a half-metal with k_s = 0.3, a plastic sphere, an emissive quad, under a coloured sky.
/// The half-metal is the regression case of the `ks.Y` bug: the BSDF scales the specular lobe
/// by the effective weight `lerp(k_s, 1, m)` (0.65 here), and `ks.Y` used to hold the raw
/// k_s (0.3), so the identity composed from the buffers was 40 % low on it.
fn mixed_scene() -> Scene {
    let mut mats = vec![Material::default(); mat::COUNT];
    // Textured floor: 8x8 checker base colour (nearest) and a 4x4 bilinear roughness/metal map.
    let checker: Vec<Vec4> = (0..64)
        .map(|i| {
            if (i % 8 + i / 8) % 2 == 0 {
                Vec4::new(0.8, 0.7, 0.2, 1.0)
            } else {
                Vec4::new(0.1, 0.3, 0.9, 1.0)
            }
        })
        .collect();
    let mr: Vec<Vec4> = (0..16)
        .map(|i| {
            Vec4::new(
                1.0,
                0.1 + 0.9 * hash01(i),
                if hash01(100 + i) < 0.5 {
                    0.0
                } else {
                    hash01(200 + i)
                },
                1.0,
            )
        })
        .collect();
    let normals: Vec<Vec4> = (0..16)
        .map(|i| {
            let n = Vec3::new(
                0.6 * (hash01(300 + i) - 0.5),
                0.6 * (hash01(400 + i) - 0.5),
                1.0,
            )
            .normalize();
            (n * 0.5 + Vec3::splat(0.5)).extend(1.0)
        })
        .collect();
    let textures = vec![
        texture("checker", 8, 8, checker, Filter::Nearest),
        texture("mr", 4, 4, mr, Filter::Bilinear),
        texture("normals", 4, 4, normals, Filter::Bilinear),
    ];
    mats[mat::FLOOR_TEXTURED as usize] = Material {
        name: "floor".into(),
        base_color_tex: Some(TexRef::new(0)),
        metallic: 1.0,
        roughness: 1.0,
        metallic_roughness_tex: Some(TexRef::new(1)),
        ..Default::default()
    };
    mats[mat::METAL as usize] = Material {
        name: "metal".into(),
        base_color: Vec4::new(0.95, 0.64, 0.54, 1.0),
        metallic: 1.0,
        roughness: 0.3,
        ..Default::default()
    };
    mats[mat::ROUGH_GLASS as usize] = Material {
        name: "rough glass".into(),
        transmission: 1.0,
        roughness: 0.3,
        ..Default::default()
    };
    mats[mat::SMOOTH_GLASS as usize] = Material {
        name: "pane".into(),
        transmission: 1.0,
        roughness: 0.0,
        ior: 1.6,
        ..Default::default()
    };
    mats[mat::NORMAL_MAPPED as usize] = Material {
        name: "bumpy".into(),
        base_color: Vec4::new(0.6, 0.6, 0.5, 1.0),
        roughness: 0.5,
        normal_tex: Some(TexRef::new(2)),
        ..Default::default()
    };
    mats[mat::EMITTER as usize] = Material {
        name: "emitter".into(),
        base_color: Vec4::new(0.2, 0.2, 0.2, 1.0),
        emission: Vec3::new(6.0, 5.0, 4.0),
        ..Default::default()
    };
    mats[mat::HALF_METAL_LOW_KS as usize] = Material {
        name: "half metal".into(),
        base_color: Vec4::new(0.3, 0.8, 0.4, 1.0),
        metallic: 0.5,
        roughness: 0.4,
        specular: 0.3,
        ..Default::default()
    };
    mats[mat::PLASTIC as usize] = Material {
        name: "plastic".into(),
        base_color: Vec4::new(0.7, 0.2, 0.2, 1.0),
        roughness: 0.2,
        ior: 1.4,
        ..Default::default()
    };
    let meshes = vec![
        floor_quad(4.0, mat::FLOOR_TEXTURED),
        translated(
            sphere(0.6, 24, 48, mat::METAL, false),
            Vec3::new(-1.3, 0.6, 0.0),
        ),
        translated(
            sphere(0.6, 24, 48, mat::ROUGH_GLASS, false),
            Vec3::new(0.0, 0.6, 0.3),
        ),
        quad(
            Vec3::new(0.55, 0.6, 1.5),
            Vec3::new(0.3, 0.0, 0.1),
            Vec3::new(0.0, 0.6, 0.0),
            mat::SMOOTH_GLASS,
        ),
        quad(
            Vec3::new(0.0, 2.0, -1.5),
            Vec3::new(3.0, 0.0, 0.0),
            Vec3::new(0.0, 2.0, 0.0),
            mat::NORMAL_MAPPED,
        ),
        quad(
            Vec3::new(1.8, 1.4, -0.5),
            Vec3::new(0.0, 0.0, 0.4),
            Vec3::new(0.0, 0.4, 0.0),
            mat::EMITTER,
        ),
        translated(
            sphere(0.45, 16, 32, mat::HALF_METAL_LOW_KS, false),
            Vec3::new(1.3, 0.45, -0.2),
        ),
        translated(
            sphere(0.35, 16, 32, mat::PLASTIC, false),
            Vec3::new(-0.4, 0.35, 1.3),
        ),
    ];
    // (The emitter quad faces -x: toward the scene and the camera.)
    let mut sc = scene(
        meshes,
        mats,
        camera(Vec3::new(0.3, 2.0, 4.5), Vec3::new(0.0, 0.6, 0.0), 55.0),
        None,
    );
    sc.textures = textures;
    sc.environment = Some(Environment::constant(Vec3::new(0.4, 0.5, 0.7)));
    sc
}

fn pixel_centre_settings(w: u32, h: u32, spp: u32, max_depth: u32) -> RenderSettings {
    RenderSettings {
        spp,
        max_depth,
        width: w,
        height: h,
        pixel_center: true,
        ..Default::default()
    }
}

/// Max and count-above-threshold of the identity's relative error over `pixels`.
fn identity_stats(film: &Film, pixels: impl Iterator<Item = usize>) -> (f64, usize, usize, usize) {
    let (mut worst, mut worst_i, mut bad, mut n) = (0.0f64, 0, 0, 0);
    for i in pixels {
        let e = identity_rel_error(&film.pixels[i], EPS);
        n += 1;
        if e > worst || e.is_nan() {
            worst = e;
            worst_i = i;
        }
        if !(e < 1e-4) {
            bad += 1;
        }
    }
    (worst, worst_i, bad, n)
}

fn describe(film: &Film, i: usize) -> String {
    let p = &film.pixels[i];
    format!(
        "pixel ({}, {}) beauty {:?} rhs {:?} x {:?}",
        i % film.width as usize,
        i / film.width as usize,
        p.mean(),
        identity_rhs(&p.x_mean()),
        p.x_mean()
    )
}

#[test]
fn identity_pixel_centre_cornell_box_every_pixel() {
    for integrator in [Integrator::Path, Integrator::Wavefront] {
        identity_pixel_centre_cornell_box_with(integrator);
    }
}

fn identity_pixel_centre_cornell_box_with(integrator: Integrator) {
    let sc = cornell_box();
    let s = RenderSettings {
        integrator,
        ..pixel_centre_settings(64, 64, 8, 6)
    };
    let film = render_with_ids(&sc, &s);
    let (worst, wi, bad, n) = identity_stats(&film, 0..film.pixels.len());
    eprintln!(
        "cornell box, pixel centre, {integrator:?}: max relative identity error {worst:.3e} over {n} pixels"
    );
    assert_eq!(
        bad,
        0,
        "{bad} of {n} pixels break the identity by > 1e-4; worst {worst:e} at {}",
        describe(&film, wi)
    );
    // The light buffers are not trivially zero: the walls are lit and the luminaire is seen.
    let lit = film
        .pixels
        .iter()
        .filter(|p| p.x_mean()[epbr::channels::off::E + 1] > 0.01)
        .count();
    assert!(lit > n / 2, "only {lit} pixels with E > 0.01");
}

#[test]
fn identity_pixel_centre_mixed_materials_every_pixel() {
    for integrator in [Integrator::Path, Integrator::Wavefront] {
        identity_pixel_centre_mixed_materials_with(integrator);
    }
}

fn identity_pixel_centre_mixed_materials_with(integrator: Integrator) {
    let sc = mixed_scene();
    let s = RenderSettings {
        integrator,
        ..pixel_centre_settings(72, 64, 8, 6)
    };
    let film = render_with_ids(&sc, &s);
    // Every material of the scene is visible, so every kind of surface is checked.
    for m in 0..mat::COUNT as u32 {
        let count = film.material_id.iter().filter(|&&id| id == m + 1).count();
        assert!(
            count >= 3,
            "material {} ({}) covers only {count} pixel centres",
            m,
            sc.materials[m as usize].name
        );
    }
    let mut worst_all = 0.0f64;
    for m in 0..=mat::COUNT as u32 {
        let (worst, wi, bad, n) = identity_stats(
            &film,
            (0..film.pixels.len()).filter(|&i| film.material_id[i] == m),
        );
        let name = if m == 0 {
            "(environment)"
        } else {
            sc.materials[m as usize - 1].name.as_str()
        };
        eprintln!(
            "mixed scene, pixel centre, {name}: {n} pixels, max relative identity error {worst:.3e}, {bad} above 1e-4"
        );
        assert_eq!(
            bad,
            0,
            "{name}: {bad} of {n} pixels break the identity by > 1e-4; worst {worst:e} at {}",
            describe(&film, wi)
        );
        worst_all = worst_all.max(worst);
    }
    eprintln!("mixed scene, pixel centre: max relative identity error {worst_all:.3e}");
}

/// Default (jittered) mode. Beauty and buffers come from the same samples, and the weights
/// `(1-T)(1-M)A`, `ks`, `F0`, `T(1-F0)` depend on the material parameters only (not on the
/// position or the normal), so on a pixel whose samples all hit one untextured material the
/// pixel mean of the per-sample identity *is* the identity of the pixel means, by linearity:
/// the difference is float rounding, not noise. That is what we assert (relative 1e-4 on
/// every such pixel). The weaker statement of the issue, |beauty - composed| within 4.5
/// sigma of `var`, follows and is checked too (pass rate >= 99 %), but it alone would let a
/// real inconsistency of a few percent hide in the noise of a 16-spp pixel.
///
/// The selection: alpha = 1, the same material at the pixel centre and at its 8
/// neighbours' centres, and an untextured material. On textured pixels (the checker floor,
/// the normal map) the average of products differs from the product of averages: a bias
/// the identity cannot absorb, which is why the pixel-centre mode exists; the test checks
/// that this bias is really visible there (otherwise the selection would prove nothing).
#[test]
fn identity_default_mode_untextured_single_surface_pixels() {
    for (label, sc, w, h) in [
        ("cornell box", cornell_box(), 64u32, 64u32),
        ("mixed scene", mixed_scene(), 72, 64),
    ] {
        let film = render_with_ids(
            &sc,
            &RenderSettings {
                spp: 16,
                max_depth: 6,
                width: w,
                height: h,
                ..Default::default()
            },
        );
        let interior = interior_mask(&film.material_id, w as usize, h as usize);
        let (mut n, mut exact, mut within_noise, mut worst) = (0usize, 0usize, 0usize, 0.0f64);
        let (mut n_tex, mut tex_biased) = (0usize, 0usize);
        for i in 0..film.pixels.len() {
            let p = &film.pixels[i];
            let mid = film.material_id[i];
            if !interior[i] || mid == 0 || p.alpha() != 1.0 {
                continue;
            }
            let e = identity_rel_error(p, EPS);
            if textured(&sc.materials[mid as usize - 1]) {
                n_tex += 1;
                tex_biased += (e > 1e-3) as usize;
                continue;
            }
            n += 1;
            worst = worst.max(e);
            exact += (e < 1e-4) as usize;
            let (b, r, v) = (p.mean(), identity_rhs(&p.x_mean()), p.var_of_mean());
            within_noise += (0..3).all(|c| {
                (b[c] as f64 - r[c]).abs()
                    <= 4.5 * (v[c] as f64).sqrt() + 1e-6 * (b[c] as f64).abs().max(EPS)
            }) as usize;
        }
        eprintln!(
            "{label}, default mode: {n} untextured single-surface pixels, max relative error {worst:.3e}, {exact} below 1e-4, {within_noise} within 4.5 sigma; textured interior pixels with error > 1e-3: {tex_biased} of {n_tex}"
        );
        assert!(
            n > (w * h) as usize / 10,
            "{label}: only {n} pixels selected"
        );
        assert_eq!(
            exact,
            n,
            "{label}: the identity fails beyond float rounding on {} of {n} untextured pixels (worst {worst:e})",
            n - exact
        );
        assert!(
            within_noise as f64 >= 0.99 * n as f64,
            "{label}: only {within_noise} of {n} within 4.5 sigma"
        );
        if n_tex > 0 {
            assert!(
                tex_biased > 0,
                "{label}: textured pixels show no averaging bias; the pixel-centre mode would be pointless"
            );
        }
    }
}
