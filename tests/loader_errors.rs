//! Bad input: every case ends in a LoadError naming the file (or a warning and a usable
//! scene), never in a panic or an unbounded allocation.

mod loader_common;

use epbr::loader::{LoadError, load_gltf_from_slice, load_scene};
use loader_common::{Gltf, scratch};
use serde_json::json;

fn one_triangle() -> Gltf {
    let mut g = Gltf::new();
    let m = g.triangle(None);
    g.node(json!({"mesh": m}), true);
    g
}

#[test]
fn missing_scene_file() {
    let err = load_scene(std::path::Path::new("/nonexistent/room.gltf")).unwrap_err();
    assert!(
        matches!(&err, LoadError::NotFound { path, referenced_by: None } if path.ends_with("room.gltf")),
        "{err}"
    );
    assert!(err.to_string().contains("/nonexistent/room.gltf"));
}

#[test]
fn missing_buffer_and_texture_name_path_and_referrer() {
    let dir = scratch("missing");
    let p = one_triangle().write(&dir, "a");
    std::fs::remove_file(dir.join("a.bin")).unwrap();
    let err = load_scene(&p).unwrap_err();
    assert!(
        matches!(&err, LoadError::NotFound { path, referenced_by: Some(r) } if path.ends_with("a.bin") && r.ends_with("a.gltf")),
        "{err}"
    );
    assert!(err.to_string().contains("referenced by"), "{err}");

    let mut g = one_triangle();
    let t = g.texture("textures/wood.png", None);
    g.material(json!({"pbrMetallicRoughness": {"baseColorTexture": {"index": t}}}));
    let err = load_scene(&g.write(&dir, "b")).unwrap_err();
    assert!(
        matches!(&err, LoadError::NotFound { path, referenced_by: Some(r) } if path.ends_with("textures/wood.png") && r.ends_with("b.gltf")),
        "{err}"
    );
}

#[test]
fn uris_that_escape_or_are_absolute_are_refused() {
    let dir = scratch("escape");
    for uri in [
        "../../etc/passwd",
        "/etc/passwd",
        "%2E%2E/%2e%2e/etc/passwd",
        "file:///etc/passwd",
        "C:\\Windows\\win.ini",
        "sub/../../x.bin",
    ] {
        let mut g = one_triangle();
        let t = g.texture(uri, None);
        g.material(json!({"pbrMetallicRoughness": {"baseColorTexture": {"index": t}}}));
        let err = load_scene(&g.write(&dir, "t")).unwrap_err();
        assert!(
            matches!(&err, LoadError::UnsafePath { uri: u, .. } if u == uri),
            "{uri}: {err}"
        );
        // The same as a buffer URI.
        let g = one_triangle();
        let mut j = g.json.clone();
        j["buffers"] = json!([{"byteLength": g.bin.len(), "uri": uri}]);
        std::fs::write(dir.join("u.gltf"), serde_json::to_vec(&j).unwrap()).unwrap();
        assert!(
            matches!(
                load_scene(&dir.join("u.gltf")),
                Err(LoadError::UnsafePath { .. })
            ),
            "{uri}"
        );
    }
}

#[test]
fn malformed_json_and_garbage_bytes() {
    let dir = scratch("malformed");
    std::fs::write(
        dir.join("m.gltf"),
        b"{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [",
    )
    .unwrap();
    let err = load_scene(&dir.join("m.gltf")).unwrap_err();
    assert!(
        matches!(&err, LoadError::Invalid { file, .. } if file.ends_with("m.gltf")),
        "{err}"
    );
    for bytes in [
        &b""[..],
        b"glTF",
        b"glTF\x02\0\0\0\xff\xff\xff\xff",
        b"\xff\xfe\x00garbage",
        b"null",
        b"{}",
    ] {
        assert!(load_gltf_from_slice(bytes, None).is_err());
    }
    // A GLB cut in the middle.
    let glb = one_triangle().glb();
    for cut in [13, 20, glb.len() / 2, glb.len() - 5] {
        assert!(
            load_gltf_from_slice(&glb[..cut], None).is_err(),
            "cut at {cut}"
        );
    }
}

#[test]
fn truncated_bin() {
    let dir = scratch("truncated");
    let g = one_triangle();
    let p = g.write(&dir, "t");
    std::fs::write(dir.join("t.bin"), &g.bin[..g.bin.len() - 7]).unwrap();
    let err = load_scene(&p).unwrap_err();
    assert!(
        matches!(&err, LoadError::Invalid { file, message } if file.ends_with("t.bin") && message.contains("truncated")),
        "{err}"
    );
}

#[test]
fn accessor_out_of_range_and_absurd_counts() {
    let dir = scratch("accessor");
    let mut g = one_triangle();
    g.json["accessors"][0]["count"] = json!(4); // the view holds 3
    let err = load_scene(&g.write(&dir, "a")).unwrap_err();
    assert!(
        matches!(&err, LoadError::Invalid { message, .. } if message.contains("accessor 0")),
        "{err}"
    );

    g.json["accessors"][0]["count"] = json!(1_000_000_000u64);
    let err = load_scene(&g.write(&dir, "a")).unwrap_err();
    assert!(matches!(err, LoadError::TooLarge { .. }), "{err}");

    let mut g = one_triangle();
    g.json["accessors"][0]["byteOffset"] = json!(u32::MAX);
    assert!(load_scene(&g.write(&dir, "a")).is_err());

    let mut g = one_triangle();
    g.json["bufferViews"][0]["byteLength"] = json!(1u64 << 40);
    assert!(load_scene(&g.write(&dir, "a")).is_err());
}

fn crc32(data: &[u8]) -> u32 {
    let mut c = 0xffff_ffffu32;
    for &b in data {
        c ^= b as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 {
                0xedb8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
    }
    !c
}

#[test]
fn absurd_texture_size_is_refused_before_allocation() {
    let dir = scratch("huge-texture");
    // A PNG whose header claims 100000 x 100000 RGBA pixels (160 GB as floats).
    let mut ihdr = b"IHDR".to_vec();
    ihdr.extend(100_000u32.to_be_bytes());
    ihdr.extend(100_000u32.to_be_bytes());
    ihdr.extend([8, 6, 0, 0, 0]);
    let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
    png.extend(13u32.to_be_bytes());
    png.extend(&ihdr);
    png.extend(crc32(&ihdr).to_be_bytes());
    let idat = b"IDAT\x78\x9c\x03\x00\x00\x00\x00\x01";
    png.extend(8u32.to_be_bytes());
    png.extend(idat);
    png.extend(crc32(idat).to_be_bytes());
    png.extend(0u32.to_be_bytes());
    png.extend(b"IEND");
    png.extend(crc32(b"IEND").to_be_bytes());
    std::fs::write(dir.join("huge.png"), &png).unwrap();
    let mut g = one_triangle();
    let t = g.texture("huge.png", None);
    g.material(json!({"pbrMetallicRoughness": {"baseColorTexture": {"index": t}}}));
    let err = load_scene(&g.write(&dir, "h")).unwrap_err();
    assert!(
        matches!(&err, LoadError::TooLarge { file, .. } if file.ends_with("huge.png")),
        "{err}"
    );
    // A texture file that is not an image at all.
    std::fs::write(dir.join("huge.png"), b"not an image").unwrap();
    assert!(matches!(
        load_scene(&dir.join("h.gltf")),
        Err(LoadError::Invalid { .. })
    ));
}

/// Two triangles plus `bad` appended as a third.
fn with_bad_triangle(bad: [f32; 9], test: &str) -> epbr::scene::Scene {
    let mut g = Gltf::new();
    let mut pos = vec![
        0., 0., 0., 1., 0., 0., 0., 1., 0., 1., 0., 0., 1., 1., 0., 0., 1., 0.,
    ];
    pos.extend(bad);
    let a = g.floats(&pos, 3);
    let m = g.mesh(json!({"attributes": {"POSITION": a}}));
    g.node(json!({"mesh": m}), true);
    load_scene(&g.write(&scratch(test), "s")).unwrap()
}

#[test]
fn nan_and_infinite_positions_drop_their_triangles() {
    let s = with_bad_triangle([f32::NAN, 0., 0., 1., 0., 0., 0., 1., 0.], "nan");
    assert_eq!(s.triangle_count(), 2);
    assert!(
        s.warnings
            .iter()
            .any(|w| w.contains("1 with a NaN or infinite position")),
        "{:?}",
        s.warnings
    );
    let s = with_bad_triangle([f32::INFINITY, 0., 0., 1., 0., 0., 0., 1., 0.], "inf");
    assert_eq!(s.triangle_count(), 2);
}

#[test]
fn degenerate_triangles_are_dropped_and_counted() {
    let s = with_bad_triangle([0., 0., 0., 1., 1., 1., 2., 2., 2.], "degenerate");
    assert_eq!(s.triangle_count(), 2);
    assert!(
        s.warnings.iter().any(|w| w.contains("1 degenerate")),
        "{:?}",
        s.warnings
    );
}

#[test]
fn index_past_the_vertices_is_dropped() {
    let mut g = Gltf::new();
    let a = g.floats(&[0., 0., 0., 1., 0., 0., 0., 1., 0.], 3);
    let i = g.indices(&[0, 1, 2, 0, 1, 60000]);
    let m = g.mesh(json!({"attributes": {"POSITION": a}, "indices": i}));
    g.node(json!({"mesh": m}), true);
    let s = load_scene(&g.write(&scratch("bad-index"), "s")).unwrap();
    assert_eq!(s.triangle_count(), 1);
    assert!(
        s.warnings
            .iter()
            .any(|w| w.contains("1 with an index past")),
        "{:?}",
        s.warnings
    );
}

#[test]
fn empty_and_zero_area_scenes_are_nothing_to_render() {
    let dir = scratch("empty");
    let err = load_scene(&Gltf::new().write(&dir, "e")).unwrap_err();
    assert!(matches!(err, LoadError::Empty { .. }), "{err}");
    let mut g = Gltf::new();
    let a = g.floats(
        &[
            0.,
            0.,
            0.,
            1.,
            0.,
            0.,
            2.,
            0.,
            0.,
            f32::NAN,
            0.,
            0.,
            1.,
            0.,
            0.,
            0.,
            1.,
            0.,
        ],
        3,
    );
    let m = g.mesh(json!({"attributes": {"POSITION": a}}));
    g.node(json!({"mesh": m}), true);
    let err = load_scene(&g.write(&dir, "z")).unwrap_err();
    assert!(
        matches!(&err, LoadError::Empty { reason, .. } if reason.contains("warnings")),
        "{err}"
    );
    // A transform that scales everything to zero.
    let mut g = Gltf::new();
    let m = g.triangle(None);
    g.node(json!({"mesh": m, "scale": [0.0, 0.0, 0.0]}), true);
    assert!(matches!(
        load_scene(&g.write(&dir, "s")),
        Err(LoadError::Empty { .. })
    ));
}

#[test]
fn node_cycles_and_bad_indices_are_errors() {
    let dir = scratch("cycle");
    let mut g = one_triangle();
    g.json["nodes"][0]["children"] = json!([0]);
    assert!(load_scene(&g.write(&dir, "c")).is_err());
    let mut g = one_triangle();
    g.json["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = json!(99);
    assert!(matches!(
        load_scene(&g.write(&dir, "i")),
        Err(LoadError::Invalid { .. })
    ));
}

#[test]
fn non_finite_transform_and_sparse_accessor() {
    let dir = scratch("misc");
    let mut g = one_triangle();
    let m = g.triangle(None);
    g.node(
        json!({"mesh": m, "translation": [1e38, 0.0, 0.0], "scale": [1e38, 1e38, 1e38]}),
        true,
    );
    let s = load_scene(&g.write(&dir, "t")).unwrap();
    assert!(s.triangle_count() >= 1);
    let mut g = one_triangle();
    g.json["accessors"][0]["sparse"] = json!({"count": 1, "indices": {"bufferView": 0, "componentType": 5125}, "values": {"bufferView": 0}});
    let err = load_scene(&g.write(&dir, "sp")).unwrap_err();
    assert!(err.to_string().contains("sparse"), "{err}");
}

#[test]
fn exponential_node_dag_is_bounded() {
    // Four levels of 64 references each would be 16.7 million instances of one triangle.
    let mut g = Gltf::new();
    let m = g.triangle(None);
    let mut child = g.node(json!({"mesh": m}), false);
    for level in 0..4 {
        child = g.node(json!({"children": vec![child; 64]}), level == 3);
    }
    let err = load_scene(&g.write(&scratch("dag"), "d")).unwrap_err();
    assert!(matches!(err, LoadError::TooLarge { .. }), "{err}");
}

/// Documents that the `gltf` crate's accessors trust its validation would panic on: each must
/// be an error (or a warning), never a panic.
#[test]
fn shapes_the_gltf_crate_would_unwrap() {
    let base = one_triangle();
    let cases: Vec<(&str, serde_json::Value)> = vec![
        (
            "image view without mimeType",
            json!({"images": [{"bufferView": 0}], "textures": [{"source": 0}],
            "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]}),
        ),
        (
            "light without the root extension",
            json!({"nodes": [{"mesh": 0, "extensions": {"KHR_lights_punctual": {"light": 3}}}]}),
        ),
        (
            "perspective camera without perspective",
            json!({"cameras": [{"type": "perspective"}], "nodes": [{"mesh": 0, "camera": 0}]}),
        ),
        (
            "spot without spot",
            json!({"extensions": {"KHR_lights_punctual": {"lights": [{"type": "spot"}]}},
            "nodes": [{"mesh": 0, "extensions": {"KHR_lights_punctual": {"light": 0}}}]}),
        ),
        (
            "bad texture index",
            json!({"materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 7}}}]}),
        ),
        ("bad scene node", json!({"scenes": [{"nodes": [42]}]})),
        ("bad default scene", json!({"scene": 5})),
        (
            "bad buffer view buffer",
            json!({"bufferViews": [{"buffer": 9, "byteLength": 4}]}),
        ),
    ];
    for (what, patch) in cases {
        let mut j = base.json.clone();
        let uri = format!(
            "data:application/octet-stream;base64,{}",
            loader_common::base64_encode(&base.bin)
        );
        j["buffers"] = json!([{"byteLength": base.bin.len(), "uri": uri}]);
        for (k, v) in patch.as_object().unwrap() {
            j[k] = v.clone();
        }
        let bytes = serde_json::to_vec(&j).unwrap();
        let r = std::panic::catch_unwind(|| load_gltf_from_slice(&bytes, None).map(|_| ()));
        assert!(r.is_ok(), "{what}: panicked");
    }
}

#[test]
fn glb_header_shorter_than_itself() {
    // Found by the gltf_load fuzz target: a GLB declaring a total length below 12 bytes.
    let mut glb = one_triangle().glb();
    glb[8..12].copy_from_slice(&3u32.to_le_bytes());
    let err = load_gltf_from_slice(&glb, None).unwrap_err();
    assert!(err.to_string().contains("GLB"), "{err}");
}
