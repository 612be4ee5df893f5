//! WebP textures (`EXT_texture_webp`), as Blender's exporter writes them with its WebP image
//! option: the texture's only source is the extension's, and the extension is required. The
//! image is made here (lossless WebP, so its texels are known exactly).

use epbr::loader::load_scene;
use glam::Vec2;
use std::path::{Path, PathBuf};

/// A 4x2 RGBA image with distinct texels.
fn texels() -> Vec<[u8; 4]> {
    (0..8u32)
        .map(|i| [30 * i, 255 - 20 * i, (i * 97) % 256, 255 - i].map(|c| c as u8))
        .collect()
}

fn write_webp(path: &Path) {
    let raw: Vec<u8> = texels().concat();
    let f = std::fs::File::create(path).unwrap();
    image::codecs::webp::WebPEncoder::new_lossless(f)
        .encode(&raw, 4, 2, image::ExtendedColorType::Rgba8)
        .unwrap();
}

/// A one-quad glTF whose base colour texture comes from `EXT_texture_webp` only
/// (`fallback`: a PNG as the core source too, which the loader must not prefer).
fn write_gltf(dir: &Path, required: bool, fallback: bool) -> PathBuf {
    // Positions (4 x vec3), UVs (4 x vec2), indices (6 x u16), little-endian.
    let mut bin = Vec::new();
    for p in [
        [0.0f32, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
    ] {
        for c in p {
            bin.extend(c.to_le_bytes());
        }
    }
    for t in [[0.0f32, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]] {
        for c in t {
            bin.extend(c.to_le_bytes());
        }
    }
    for i in [0u16, 1, 2, 0, 2, 3] {
        bin.extend(i.to_le_bytes());
    }
    std::fs::write(dir.join("quad.bin"), &bin).unwrap();
    write_webp(&dir.join("tex.webp"));
    let mut images = vec![serde_json::json!({ "uri": "tex.webp", "mimeType": "image/webp" })];
    let mut texture = serde_json::json!({
        "sampler": 0,
        "extensions": { "EXT_texture_webp": { "source": 0 } }
    });
    if fallback {
        // A plain white PNG as the fallback source.
        let png = dir.join("white.png");
        image::RgbaImage::from_pixel(4, 2, image::Rgba([255, 255, 255, 255]))
            .save(&png)
            .unwrap();
        images.push(serde_json::json!({ "uri": "white.png" }));
        texture["source"] = serde_json::json!(1);
    }
    let mut doc = serde_json::json!({
        "asset": { "version": "2.0", "generator": "Khronos glTF Blender I/O (test imitation)" },
        "extensionsUsed": ["EXT_texture_webp"],
        "scene": 0,
        "scenes": [{ "nodes": [0] }],
        "nodes": [{ "mesh": 0 }],
        "meshes": [{ "primitives": [{
            "attributes": { "POSITION": 0, "TEXCOORD_0": 1 }, "indices": 2, "material": 0
        }] }],
        "materials": [{ "pbrMetallicRoughness": { "baseColorTexture": { "index": 0 } } }],
        "textures": [texture],
        "samplers": [{ "magFilter": 9728, "minFilter": 9728 }],
        "images": images,
        "accessors": [
            { "bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
              "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 0.0] },
            { "bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2" },
            { "bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR" }
        ],
        "bufferViews": [
            { "buffer": 0, "byteOffset": 0, "byteLength": 48 },
            { "buffer": 0, "byteOffset": 48, "byteLength": 32 },
            { "buffer": 0, "byteOffset": 80, "byteLength": 12 }
        ],
        "buffers": [{ "uri": "quad.bin", "byteLength": 92 }]
    });
    if required {
        doc["extensionsRequired"] = serde_json::json!(["EXT_texture_webp"]);
    }
    let path = dir.join("quad.gltf");
    std::fs::write(&path, serde_json::to_string_pretty(&doc).unwrap()).unwrap();
    path
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("epbr_webp_{tag}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn webp_textures_load_as_their_decoded_texels() {
    for (required, fallback) in [(true, false), (false, true)] {
        let dir = temp_dir(&format!("{required}_{fallback}"));
        let scene = load_scene(&write_gltf(&dir, required, fallback))
            .unwrap_or_else(|e| panic!("required={required} fallback={fallback}: {e}"));
        assert!(
            scene
                .warnings
                .iter()
                .all(|w| !w.contains("EXT_texture_webp")),
            "{:?}",
            scene.warnings
        );
        let m = &scene.materials[scene.meshes[0].material as usize];
        let tex = m.base_color_tex.as_ref().expect("a base colour texture");
        let t = &scene.textures[tex.texture as usize];
        assert_eq!((t.width, t.height), (4, 2));
        for (i, want) in texels().iter().enumerate() {
            let (x, y) = (i % 4, i / 4);
            // Nearest filtering at texel centres (row 0 at the top, v = 0).
            let got = t.sample(Vec2::new((x as f32 + 0.5) / 4.0, (y as f32 + 0.5) / 2.0));
            for c in 0..3 {
                let lin = epbr::math::color::srgb_to_linear(want[c] as f32 / 255.0);
                assert!(
                    (got[c] - lin).abs() < 1e-5,
                    "texel {i} channel {c}: {got} vs {lin}"
                );
            }
            assert!(
                (got[3] - want[3] as f32 / 255.0).abs() < 1e-5,
                "texel {i} alpha"
            );
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}

#[test]
fn a_broken_webp_is_an_error_naming_the_file() {
    let dir = temp_dir("broken");
    let gltf = write_gltf(&dir, true, false);
    std::fs::write(
        dir.join("tex.webp"),
        b"RIFF\x10\x00\x00\x00WEBPVP8L garbage",
    )
    .unwrap();
    let err = load_scene(&gltf)
        .expect_err("a broken WebP must not load")
        .to_string();
    assert!(
        err.contains("tex.webp") || err.contains("quad.gltf"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
