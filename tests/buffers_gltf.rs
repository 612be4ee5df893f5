//! The material buffers A, R, M, T, ior, ks follow the textures of a glTF scene (the common
//! complaint about dataset generators: roughness and metallic that ignore their textures).
//! A glTF quad with 4x4 base-colour (sRGB), metallic-roughness, transmission and specular
//! textures (nearest filtering) is written to a temporary folder, loaded with the loader and
//! rendered in pixel-centre mode; each pixel's buffers must equal the texel under its centre.

mod support;

use epbr::channels::off;
use epbr::render::RenderSettings;
use serde_json::json;
use std::path::{Path, PathBuf};
use support::*;

const TEX: u32 = 4;
const RES: u32 = 40;
/// The camera sees [-HALF, HALF]^2 of the quad [-1, 1]^2 at z = 0, from z = DIST.
const HALF: f64 = 0.9;
const DIST: f64 = 2.0;
const IOR: f64 = 1.45;

/// Deterministic texel bytes.
fn byte(seed: u32, i: u32) -> u8 {
    let mut x =
        (seed.wrapping_mul(0x9E37_79B9) ^ i.wrapping_mul(0x85EB_CA6B)).wrapping_add(0x1234_5678);
    x ^= x >> 15;
    x = x.wrapping_mul(0x2C1B_3C6D);
    x ^= x >> 12;
    (x >> 8) as u8
}

/// The texels of the four textures (RGBA bytes, row 0 = v 0 at the top).
struct Texels {
    base: Vec<[u8; 4]>,
    mr: Vec<[u8; 4]>,
    trans: Vec<[u8; 4]>,
    spec: Vec<[u8; 4]>,
}

fn texels() -> Texels {
    let n = TEX * TEX;
    Texels {
        base: (0..n)
            .map(|i| [byte(1, i), byte(2, i), byte(3, i), 255])
            .collect(),
        // G = roughness, B = metallic; half the texels fully metallic, a few exactly 0.
        mr: (0..n)
            .map(|i| {
                [
                    0,
                    byte(4, i),
                    if i % 2 == 0 {
                        255
                    } else if i % 5 == 0 {
                        0
                    } else {
                        byte(5, i)
                    },
                    255,
                ]
            })
            .collect(),
        // R = transmission: zero on a third of the texels (metals survive there), else > 0
        // (then m must read 0, the rule t > 0 => m = 0, whatever the metallic texel says).
        trans: (0..n)
            .map(|i| [if i % 3 == 0 { 0 } else { byte(6, i).max(1) }, 0, 0, 255])
            .collect(),
        // A = specular weight k_s.
        spec: (0..n).map(|i| [0, 0, 0, byte(7, i)]).collect(),
    }
}

fn srgb_decode(b: u8) -> f64 {
    let c = b as f64 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

fn write_png(path: &Path, t: &[[u8; 4]]) {
    let img = image::RgbaImage::from_fn(TEX, TEX, |x, y| image::Rgba(t[(y * TEX + x) as usize]));
    img.save(path).unwrap();
}

fn write_gltf(dir: &Path, t: &Texels) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    for (name, data) in [
        ("base.png", &t.base),
        ("mr.png", &t.mr),
        ("trans.png", &t.trans),
        ("spec.png", &t.spec),
    ] {
        write_png(&dir.join(name), data);
    }
    let mut bin: Vec<u8> = Vec::new();
    let f32s = |bin: &mut Vec<u8>, v: &[f32]| {
        v.iter()
            .for_each(|x| bin.extend_from_slice(&x.to_le_bytes()))
    };
    f32s(
        &mut bin,
        &[
            -1.0, -1.0, 0.0, 1.0, -1.0, 0.0, 1.0, 1.0, 0.0, -1.0, 1.0, 0.0,
        ],
    );
    f32s(
        &mut bin,
        &[0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0],
    );
    f32s(&mut bin, &[0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0]);
    for i in [0u16, 1, 2, 0, 2, 3] {
        bin.extend_from_slice(&i.to_le_bytes());
    }
    std::fs::write(dir.join("quad.bin"), &bin).unwrap();
    let yfov = 2.0 * (HALF / DIST).atan();
    let tex = |i: u32| json!({ "index": i });
    let doc = json!({
        "asset": { "version": "2.0" },
        "extensionsUsed": ["KHR_materials_transmission", "KHR_materials_specular", "KHR_materials_ior"],
        "scene": 0,
        "scenes": [{ "nodes": [0, 1] }],
        "nodes": [
            { "mesh": 0, "name": "quad" },
            { "camera": 0, "translation": [0.0, 0.0, DIST], "name": "cam" }
        ],
        "cameras": [{ "type": "perspective", "perspective": { "yfov": yfov, "aspectRatio": 1.0, "znear": 0.01 } }],
        "meshes": [{ "primitives": [{ "attributes": { "POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2 }, "indices": 3, "material": 0 }] }],
        "materials": [{
            "name": "textured",
            "pbrMetallicRoughness": {
                "baseColorFactor": [1.0, 1.0, 1.0, 1.0],
                "baseColorTexture": tex(0),
                "metallicFactor": 1.0,
                "roughnessFactor": 1.0,
                "metallicRoughnessTexture": tex(1)
            },
            "extensions": {
                "KHR_materials_transmission": { "transmissionFactor": 1.0, "transmissionTexture": tex(2) },
                "KHR_materials_specular": { "specularFactor": 1.0, "specularTexture": tex(3) },
                "KHR_materials_ior": { "ior": IOR }
            }
        }],
        "textures": [
            { "source": 0, "sampler": 0 }, { "source": 1, "sampler": 0 }, { "source": 2, "sampler": 0 }, { "source": 3, "sampler": 0 }
        ],
        "samplers": [{ "magFilter": 9728, "minFilter": 9728, "wrapS": 33071, "wrapT": 33071 }],
        "images": [{ "uri": "base.png" }, { "uri": "mr.png" }, { "uri": "trans.png" }, { "uri": "spec.png" }],
        "buffers": [{ "uri": "quad.bin", "byteLength": bin.len() }],
        "bufferViews": [
            { "buffer": 0, "byteOffset": 0, "byteLength": 48 },
            { "buffer": 0, "byteOffset": 48, "byteLength": 48 },
            { "buffer": 0, "byteOffset": 96, "byteLength": 32 },
            { "buffer": 0, "byteOffset": 128, "byteLength": 12 }
        ],
        "accessors": [
            { "bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-1.0, -1.0, 0.0], "max": [1.0, 1.0, 0.0] },
            { "bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3" },
            { "bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2" },
            { "bufferView": 3, "componentType": 5123, "count": 6, "type": "SCALAR" }
        ]
    });
    let path = dir.join("quad.gltf");
    std::fs::write(&path, serde_json::to_string_pretty(&doc).unwrap()).unwrap();
    path
}

#[test]
fn material_buffers_follow_gltf_textures() {
    let dir = std::env::temp_dir().join(format!("epbr_buffers_gltf_{}", std::process::id()));
    let t = texels();
    let path = write_gltf(&dir, &t);
    let mut sc = epbr::loader::load_scene(&path).expect("load the glTF");
    for w in &sc.warnings {
        eprintln!("loader warning: {w}");
    }
    assert_eq!(sc.cameras[0].name, "cam", "the glTF camera is used");
    // A sky so that the render is not black (the material buffers do not depend on it).
    sc.environment = Some(epbr::scene::Environment::constant(glam::Vec3::splat(0.5)));
    let film = render(
        &sc,
        &RenderSettings {
            spp: 2,
            max_depth: 3,
            width: RES,
            height: RES,
            pixel_center: true,
            ..Default::default()
        },
    );
    let (mut n, mut worst, mut metal_texels, mut rule_texels) =
        (0usize, [0.0f64; 6], 0usize, 0usize);
    let mut seen = std::collections::HashSet::new();
    for y in 0..RES {
        for x in 0..RES {
            // Where the pixel-centre ray meets z = 0, and the texel under it.
            let sx = (2.0 * (x as f64 + 0.5) / RES as f64 - 1.0) * HALF;
            let sy = (1.0 - 2.0 * (y as f64 + 0.5) / RES as f64) * HALF;
            let (u, v) = ((sx + 1.0) / 2.0, (1.0 - sy) / 2.0);
            let (tu, tv) = (u * TEX as f64, v * TEX as f64);
            // Skip centres within 2 % of a texel of a texel border (float rounding of the hit).
            let near = |a: f64| (a - a.round()).abs() < 0.02;
            if near(tu) || near(tv) {
                continue;
            }
            let k = (tv.floor() as u32 * TEX + tu.floor() as u32) as usize;
            seen.insert(k);
            let p = &film.pixels[(y * RES + x) as usize];
            assert_eq!(p.alpha(), 1.0);
            let xb = p.x_mean();
            let tt = t.trans[k][0] as f64 / 255.0;
            let mt = if tt > 0.0 {
                0.0
            } else {
                t.mr[k][2] as f64 / 255.0
            };
            let kst = t.spec[k][3] as f64 / 255.0;
            // ks.Y is the effective weight lerp(k_s, 1, m) (what multiplies F0 S1 + S2).
            let expected = [
                (off::A, srgb_decode(t.base[k][0])),
                (off::A + 1, srgb_decode(t.base[k][1])),
                (off::A + 2, srgb_decode(t.base[k][2])),
                (off::R, t.mr[k][1] as f64 / 255.0),
                (off::M, mt),
                (off::T, tt),
                (off::IOR, IOR),
                (off::KS, kst + (1.0 - kst) * mt),
            ];
            for (j, (o, e)) in expected.iter().enumerate() {
                let got = xb[*o] as f64;
                let slot = [0, 0, 0, 1, 2, 3, 4, 5][j];
                worst[slot] = f64::max(worst[slot], (got - e).abs());
                assert!(
                    (got - e).abs() < 1e-4,
                    "pixel ({x}, {y}) texel {k}: channel {} = {got}, texture says {e}",
                    epbr::channels::CHANNELS[*o]
                );
            }
            metal_texels += (mt > 0.5) as usize;
            rule_texels += (tt > 0.0 && t.mr[k][2] > 0) as usize;
            n += 1;
        }
    }
    eprintln!(
        "gltf: {n} pixels over {} texels; max |buffer - texel| A {:.1e} R {:.1e} M {:.1e} T {:.1e} ior {:.1e} ks {:.1e}; {metal_texels} metal pixels, {rule_texels} pixels where t > 0 zeroed a metallic texel",
        seen.len(),
        worst[0],
        worst[1],
        worst[2],
        worst[3],
        worst[4],
        worst[5]
    );
    assert_eq!(seen.len(), (TEX * TEX) as usize, "every texel is seen");
    // And the identity holds on every pixel of this textured glTF render (pixel-centre mode).
    let worst_identity = film
        .pixels
        .iter()
        .map(|p| identity_rel_error(p, 1e-6))
        .fold(0.0, f64::max);
    eprintln!("gltf: max relative identity error {worst_identity:.2e}");
    assert!(worst_identity < 1e-4, "identity error {worst_identity}");
    assert!(metal_texels > 50 && rule_texels > 50);
    let _ = std::fs::remove_dir_all(&dir);
}
