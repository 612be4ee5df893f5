//! glTF as tools ship it: quantised attributes (`KHR_mesh_quantization`), meshopt-compressed
//! buffers (`EXT_meshopt_compression`, files made here with meshoptimizer's encoder),
//! specular-glossiness materials, refused Draco/KTX2 with their conversion hints, the
//! no-light warning and `--env`.

mod loader_common;

use epbr::accel::Backend;
use epbr::loader::env_arg::{self, EnvSpec, NO_LIGHT_WARNING};
use epbr::loader::{LoadError, load_scene};
use epbr::render::camera::RayGen;
use epbr::render::film::Film;
use epbr::render::world::World;
use epbr::render::{RenderSettings, render_pass};
use glam::{Vec2, Vec3};
use loader_common::{Gltf, png8, scratch};
use serde_json::json;

fn close(a: Vec3, b: Vec3, tol: f32) -> bool {
    (a - b).length() < tol
}

#[test]
fn quantized_attributes_are_dequantized_by_the_node_transform() {
    let mut g = Gltf::new();
    g.extension("KHR_mesh_quantization", true);
    // int16 normalised positions, padded to a stride of 8 as the extension requires.
    let q = |x: f32| (x * 32767.0).round() as i16;
    let pos = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.5, -0.25]];
    let mut bytes = Vec::new();
    for p in pos {
        for c in p {
            bytes.extend_from_slice(&q(c).to_le_bytes());
        }
        bytes.extend_from_slice(&[0, 0]);
    }
    let pa = g.raw_accessor(
        &bytes,
        Some(8),
        json!({"componentType": 5122, "normalized": true, "count": 3, "type": "VEC3",
               "min": [0, 0, q(-0.25)], "max": [q(1.0), q(0.5), 0]}),
    );
    // int8 normalised normals (stride 4), all +Z.
    let na = g.raw_accessor(
        &[0, 0, 127, 0, 0, 0, 127, 0, 0, 0, 127, 0],
        Some(4),
        json!({"componentType": 5120, "normalized": true, "count": 3, "type": "VEC3"}),
    );
    // uint16 normalised texture coordinates.
    let uv: Vec<u8> = [0u16, 0, 65535, 0, 0, 32768]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let ta = g.raw_accessor(
        &uv,
        None,
        json!({"componentType": 5123, "normalized": true, "count": 3, "type": "VEC2"}),
    );
    let idx = g.indices(&[0, 1, 2]);
    let m = g.mesh(
        json!({"attributes": {"POSITION": pa, "NORMAL": na, "TEXCOORD_0": ta}, "indices": idx}),
    );
    // The dequantisation transform gltfpack writes: scale and offset on the node.
    g.node(
        json!({"mesh": m, "scale": [2.0, 2.0, 2.0], "translation": [1.0, 0.0, 0.0]}),
        true,
    );
    // Unnormalised uint8 positions too (also allowed by the extension).
    let pb = g.raw_accessor(
        &[0, 0, 0, 0, 4, 0, 0, 0, 0, 4, 0, 0],
        Some(4),
        json!({"componentType": 5121, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [4, 4, 0]}),
    );
    let m2 = g.mesh(json!({"attributes": {"POSITION": pb}}));
    g.node(
        json!({"mesh": m2, "scale": [0.25, 0.25, 0.25], "translation": [0.0, 0.0, 5.0]}),
        true,
    );
    let dir = scratch("quantized");
    let s = load_scene(&g.write(&dir, "q")).expect("quantised file loads");
    assert!(
        s.warnings
            .iter()
            .all(|w| !w.contains("KHR_mesh_quantization"))
    );
    let a = &s.meshes[0];
    let want = [
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(3.0, 0.0, 0.0),
        Vec3::new(1.0, 1.0, -0.5),
    ];
    for (p, w) in a.positions.iter().zip(want) {
        assert!(close(*p, w, 1e-4), "{p} vs {w}");
    }
    assert!(a.normals.iter().all(|n| close(*n, Vec3::Z, 1e-6)));
    assert!((a.uvs[1] - Vec2::new(1.0, 0.0)).length() < 1e-6);
    assert!((a.uvs[2].y - 32768.0 / 65535.0).abs() < 1e-6);
    let b = &s.meshes[1];
    assert!(close(b.positions[1], Vec3::new(1.0, 0.0, 5.0), 1e-6));
    assert!(close(b.positions[2], Vec3::new(0.0, 1.0, 5.0), 1e-6));
}

/// A file of two triangles whose positions, octahedral normals and indices are
/// meshopt-compressed into buffer 0, decoded into the fallback buffer 1.
fn meshopt_file(corrupt: bool) -> serde_json::Value {
    let pos: Vec<[f32; 3]> = vec![
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
    ];
    let nrm = vec![[0.0f32, 0.0, 1.0, 0.0]; 4];
    let idx: Vec<u32> = vec![0, 1, 2, 0, 2, 3];
    let pos_enc = meshopt::encode_vertex_buffer(&pos).unwrap();
    let oct: Vec<[i8; 4]> = meshopt::encoding::encode_filter_oct(&nrm, 8);
    let nrm_enc = meshopt::encode_vertex_buffer(&oct).unwrap();
    let idx_enc = meshopt::encode_index_buffer(&idx, 4).unwrap();
    let mut bin = Vec::new();
    let mut place = |b: &[u8]| {
        while bin.len() % 4 != 0 {
            bin.push(0);
        }
        let o = bin.len();
        bin.extend_from_slice(b);
        (o, b.len())
    };
    let (po, pl) = place(&pos_enc);
    let (no, nl) = place(&nrm_enc);
    let (io, il) = place(&idx_enc);
    if corrupt {
        for b in &mut bin[po + 1..po + pl] {
            *b = 0xff;
        }
    }
    let uri = format!(
        "data:application/octet-stream;base64,{}",
        loader_common::base64_encode(&bin)
    );
    let ext = |o: usize, l: usize, stride: usize, count: usize, mode: &str, filter: &str| {
        json!({"EXT_meshopt_compression": {"buffer": 0, "byteOffset": o, "byteLength": l,
            "byteStride": stride, "count": count, "mode": mode, "filter": filter}})
    };
    json!({
        "asset": {"version": "2.0"},
        "extensionsUsed": ["EXT_meshopt_compression"],
        "extensionsRequired": ["EXT_meshopt_compression"],
        "buffers": [
            {"byteLength": bin.len(), "uri": uri},
            {"byteLength": 48 + 16 + 12, "extensions": {"EXT_meshopt_compression": {"fallback": true}}}
        ],
        "bufferViews": [
            {"buffer": 1, "byteOffset": 0, "byteLength": 48, "byteStride": 12, "extensions": ext(po, pl, 12, 4, "ATTRIBUTES", "NONE")},
            {"buffer": 1, "byteOffset": 48, "byteLength": 16, "byteStride": 4, "extensions": ext(no, nl, 4, 4, "ATTRIBUTES", "OCTAHEDRAL")},
            {"buffer": 1, "byteOffset": 64, "byteLength": 12, "extensions": ext(io, il, 2, 6, "TRIANGLES", "NONE")}
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5120, "normalized": true, "count": 4, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"}
        ],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2}]}],
        "nodes": [{"mesh": 0}],
        "scenes": [{"nodes": [0]}],
        "scene": 0
    })
}

#[test]
fn meshopt_compressed_buffers_are_decoded() {
    let bytes = serde_json::to_vec(&meshopt_file(false)).unwrap();
    let s = epbr::loader::load_gltf_from_slice(&bytes, None).expect("meshopt file loads");
    let m = &s.meshes[0];
    assert_eq!(m.indices, vec![[0, 1, 2], [0, 2, 3]]);
    assert!(close(m.positions[2], Vec3::new(1.0, 1.0, 0.0), 1e-6));
    for n in &m.normals {
        assert!(close(*n, Vec3::Z, 1e-2), "octahedral normal {n}");
    }
    let bad = serde_json::to_vec(&meshopt_file(true)).unwrap();
    let err = epbr::loader::load_gltf_from_slice(&bad, None).unwrap_err();
    assert!(
        err.to_string()
            .contains("bufferView 0 (EXT_meshopt_compression)"),
        "{err}"
    );
}

#[test]
fn specular_glossiness_becomes_metallic_roughness() {
    let dir = scratch("specgloss");
    let mut g = Gltf::new();
    g.extension("KHR_materials_pbrSpecularGlossiness", false);
    // A dielectric (specular 0.04) and a metal (black diffuse, gold specular), factors only.
    let plastic = g.material(json!({"name": "plastic", "extensions": {"KHR_materials_pbrSpecularGlossiness": {
        "diffuseFactor": [0.8, 0.2, 0.1, 1.0], "specularFactor": [0.04, 0.04, 0.04], "glossinessFactor": 0.75}}}));
    let gold = g.material(json!({"name": "gold", "extensions": {"KHR_materials_pbrSpecularGlossiness": {
        "diffuseFactor": [0.0, 0.0, 0.0, 1.0], "specularFactor": [1.0, 0.78, 0.34], "glossinessFactor": 0.9}}}));
    // Textured: the left texel a dielectric, the right one a metal.
    png8(
        &dir.join("diffuse.png"),
        2,
        1,
        &[[255, 255, 255, 255], [0, 0, 0, 255]],
    );
    png8(
        &dir.join("sg.png"),
        2,
        1,
        &[[56, 56, 56, 128], [255, 255, 255, 255]],
    );
    let dt = g.texture("diffuse.png", Some(json!({"magFilter": 9728})));
    let st = g.texture("sg.png", Some(json!({"magFilter": 9728})));
    let textured = g.material(
        json!({"name": "textured", "extensions": {"KHR_materials_pbrSpecularGlossiness": {
        "diffuseTexture": {"index": dt}, "specularGlossinessTexture": {"index": st}}}}),
    );
    for (i, m) in [plastic, gold, textured].into_iter().enumerate() {
        let mesh = g.triangle(Some(m));
        g.node(
            json!({"mesh": mesh, "translation": [0.0, 0.0, i as f32]}),
            true,
        );
    }
    let s = load_scene(&g.write(&dir, "sg")).unwrap();
    let get = |n: &str| s.materials.iter().find(|m| m.name == n).unwrap();
    let p = get("plastic");
    assert!(p.metallic.abs() < 1e-6 && (p.roughness - 0.25).abs() < 1e-6);
    assert!(close(
        p.base_color.truncate(),
        Vec3::new(0.8, 0.2, 0.1),
        1e-5
    ));
    let au = get("gold");
    assert!((au.metallic - 1.0).abs() < 1e-4 && (au.roughness - 0.1).abs() < 1e-6);
    assert!(close(
        au.base_color.truncate(),
        Vec3::new(1.0, 0.78, 0.34),
        1e-3
    ));
    let t = get("textured");
    let uv = |x: f32| [Vec2::new(x, 0.5), Vec2::ZERO];
    let left = t.eval(&s.textures, &uv(0.25)).params;
    let right = t.eval(&s.textures, &uv(0.75)).params;
    // sRGB 56/255 = 0.0395 linear: just below 0.04, so a dielectric; gloss 128/255.
    assert!(left.metallic < 1e-6, "{left:?}");
    assert!((left.roughness - (1.0 - 128.0 / 255.0)).abs() < 1e-4);
    assert!((right.metallic - 1.0).abs() < 1e-4, "{right:?}");
    assert!(right.roughness < 1e-6);
    assert!(
        s.warnings
            .iter()
            .any(|w| w.contains("textured") && w.contains("approximation"))
    );
}

#[test]
fn draco_and_ktx2_are_refused_with_a_way_to_convert() {
    let mut g = Gltf::new();
    let mesh = g.triangle(None);
    g.node(json!({"mesh": mesh}), true);
    g.extension("KHR_draco_mesh_compression", true);
    let dir = scratch("draco");
    let err = load_scene(&g.write(&dir, "d")).unwrap_err();
    assert!(matches!(err, LoadError::UnsupportedExtension { .. }));
    let msg = err.to_string();
    assert!(
        msg.contains("d.gltf") && msg.contains("gltf-transform meshopt"),
        "{msg}"
    );

    let mut g = Gltf::new();
    g.extension("KHR_texture_basisu", true);
    let dir = scratch("basisu");
    let msg = load_scene(&g.write(&dir, "b")).unwrap_err().to_string();
    assert!(msg.contains("KTX2") && msg.contains("ktx extract"), "{msg}");

    // A KTX2 file where an image is expected (a fallback-less file that only lists the
    // extension as used).
    let dir = scratch("ktx2");
    let mut ktx = vec![
        0xAB, 0x4B, 0x54, 0x58, 0x20, 0x32, 0x30, 0xBB, 0x0D, 0x0A, 0x1A, 0x0A,
    ];
    ktx.extend_from_slice(&[0; 64]);
    std::fs::write(dir.join("t.ktx2"), ktx).unwrap();
    let mut g = Gltf::new();
    let t = g.texture("t.ktx2", None);
    let m = g.material(json!({"pbrMetallicRoughness": {"baseColorTexture": {"index": t}}}));
    let mesh = g.triangle(Some(m));
    g.node(json!({"mesh": mesh}), true);
    let msg = load_scene(&g.write(&dir, "k")).unwrap_err().to_string();
    assert!(msg.contains("t.ktx2") && msg.contains("KTX2"), "{msg}");
}

#[test]
fn a_scene_without_light_is_warned_about_and_env_lights_it() {
    let mut g = Gltf::new();
    let mesh = g.triangle(None);
    g.node(json!({"mesh": mesh}), true);
    let dir = scratch("nolight");
    let path = g.write(&dir, "bare");
    let mut s = load_scene(&path).unwrap();
    let w: Vec<&String> = s
        .warnings
        .iter()
        .filter(|w| w.contains(NO_LIGHT_WARNING))
        .collect();
    assert_eq!(w.len(), 1, "{:?}", s.warnings);
    assert!(w[0].contains("bare.gltf") && w[0].contains("--env"));
    env_arg::apply(&mut s, &"constant:0.5,1,2".parse().unwrap()).unwrap();
    assert!(s.warnings.iter().all(|w| !w.contains(NO_LIGHT_WARNING)));
    assert!(close(
        s.environment.as_ref().unwrap().radiance(Vec3::Y),
        Vec3::new(0.5, 1.0, 2.0),
        1e-6
    ));

    // An emissive material in use counts as light; one no mesh uses does not.
    let mut g = Gltf::new();
    let lit = g.material(json!({"emissiveFactor": [1.0, 1.0, 1.0]}));
    let mesh = g.triangle(Some(lit));
    g.node(json!({"mesh": mesh}), true);
    let s = load_scene(&g.write(&dir, "lit")).unwrap();
    assert!(s.warnings.iter().all(|w| !w.contains(NO_LIGHT_WARNING)));
}

/// `--env FILE:ROT` turns the map as the scene file's `rotation_deg` does: a camera looking
/// down -Z sees the map's centre (yellow) at 0 degrees, and what was at +X (red) at +90.
#[test]
fn env_map_rotation_follows_the_scene_file_convention() {
    let dir = scratch("env-rot");
    std::fs::copy("tests/data/env/directions.exr", dir.join("directions.exr")).unwrap();
    std::fs::write(
        dir.join("speck.obj"),
        "v 0 -100 0\nv 1 -100 0\nv 0 -100 1\nf 1 2 3\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("scene.toml"),
        "[[model]]\npath = \"speck.obj\"\n[[camera]]\norigin = [0.0, 0.0, 0.0]\ntarget = [0.0, 0.0, -1.0]\nyfov_deg = 10.0\n",
    )
    .unwrap();
    let map = dir.join("directions.exr");
    for (rot, want) in [
        (0.0, Vec3::new(1.0, 1.0, 0.0)),
        (90.0, Vec3::new(1.0, 0.0, 0.0)),
        (-90.0, Vec3::new(0.0, 1.0, 1.0)),
        (180.0, Vec3::new(0.0, 0.0, 1.0)),
    ] {
        let mut scene = load_scene(&dir).unwrap();
        let spec: EnvSpec = format!("{}:{rot}:2", map.display()).parse().unwrap();
        env_arg::apply(&mut scene, &spec).unwrap();
        // The same rotation written in a scene file gives the same environment.
        let toml_env = format!(
            "[[model]]\npath = \"speck.obj\"\n[environment]\nmap = \"directions.exr\"\nrotation_deg = {rot:.1}\nscale = 2.0\n"
        );
        std::fs::write(dir.join("env.toml"), toml_env).unwrap();
        let from_file = load_scene(&dir.join("env.toml")).unwrap();
        let (a, b) = (
            scene.environment.as_ref().unwrap(),
            from_file.environment.as_ref().unwrap(),
        );
        assert_eq!((a.rotation_y, a.scale), (b.rotation_y, b.scale));
        let world = World::new(&scene, Backend::Bvh);
        let s = RenderSettings {
            spp: 4,
            width: 5,
            height: 5,
            max_depth: 2,
            want_x: false,
            ..Default::default()
        };
        let mut film = Film::new(5, 5);
        let rays = RayGen::new(&scene.cameras[0], 5, 5);
        render_pass(&world, &rays, &s, &mut film, 0, s.spp, &|_| {});
        let m = film.pixels[12].mean();
        let got = Vec3::new(m[0] as f32, m[1] as f32, m[2] as f32);
        assert!(
            close(got, 2.0 * want, 1e-3),
            "rotation {rot}: {got}, want 2 x {want}"
        );
    }
}

#[test]
fn env_from_the_command_line() {
    let dir = scratch("env-cli");
    std::fs::write(
        dir.join("tri.obj"),
        "v 0 0 -5\nv 1 0 -5\nv 0 1 -5\nf 1 2 3\n",
    )
    .unwrap();
    let out = dir.join("out");
    let run = |env: &str| {
        std::process::Command::new(env!("CARGO_BIN_EXE_epbr"))
            .args([
                "render", "--spp", "1", "--width", "8", "--height", "8", "--no-x",
            ])
            .args(["--env", env, "--out"])
            .arg(&out)
            .arg(dir.join("tri.obj"))
            .output()
            .unwrap()
    };
    let ok = run("constant:0.25,0.5,1");
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    assert!(!String::from_utf8_lossy(&ok.stderr).contains(NO_LIGHT_WARNING));
    let img = epbr::imageio::exr::read_exr(&out.join("beauty.exr")).unwrap();
    // The corner pixel misses the triangle and sees the sky.
    let (r, b) = (img.channel("R").unwrap()[0], img.channel("B").unwrap()[0]);
    assert_eq!((r, b), (0.25, 1.0));
    let bad = run("constant:1,2");
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("constant:R,G,B"));
    let missing = run("nowhere.exr:90");
    assert!(!missing.status.success());
    assert!(String::from_utf8_lossy(&missing.stderr).contains("nowhere.exr"));
}
