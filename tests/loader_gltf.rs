//! glTF loading: what was loaded, checked value by value on small generated files.

mod loader_common;

use epbr::loader::{LoadError, load_gltf_from_slice, load_scene};
use epbr::scene::texture::Filter;
use epbr::scene::{AlphaMode, Light, Mesh, Scene, WrapMode};
use glam::{Mat4, Quat, Vec2, Vec3, Vec4};
use loader_common::{Gltf, png8, png16, scratch};
use serde_json::json;

fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).length() < 1e-5
}

fn face_normal(m: &Mesh, t: usize) -> Vec3 {
    let [a, b, c] = m.indices[t];
    let (pa, pb, pc) = (
        m.positions[a as usize],
        m.positions[b as usize],
        m.positions[c as usize],
    );
    (pb - pa).cross(pc - pa).normalize()
}

fn load(g: &Gltf, test: &str) -> Scene {
    let dir = scratch(test);
    load_scene(&g.write(&dir, "scene")).unwrap()
}

#[test]
fn node_hierarchy_bakes_world_transforms_and_instances() {
    let mut g = Gltf::new();
    let mesh = g.triangle(None);
    let child = g.node(json!({"mesh": mesh, "rotation": Quat::from_rotation_z(std::f32::consts::FRAC_PI_2).to_array(), "scale": [2.0, 2.0, 2.0]}), false);
    g.node(
        json!({"translation": [10.0, 0.0, 0.0], "children": [child]}),
        true,
    );
    g.node(json!({"mesh": mesh, "matrix": Mat4::from_translation(Vec3::new(0.0, 0.0, -5.0)).to_cols_array()}), true);
    let s = load(&g, "hierarchy");
    assert_eq!(s.meshes.len(), 2);
    assert_eq!(s.unit, "m");
    assert_eq!(s.name, "scene");
    // T(10,0,0) * Rz(90) * S(2): (1,0,0) -> (10, 2, 0); (0,1,0) -> (8, 0, 0)
    let m = &s.meshes[0];
    assert!(close(m.positions[0], Vec3::new(10.0, 0.0, 0.0)));
    assert!(close(m.positions[1], Vec3::new(10.0, 2.0, 0.0)));
    assert!(close(m.positions[2], Vec3::new(8.0, 0.0, 0.0)));
    assert!(close(s.meshes[1].positions[1], Vec3::new(1.0, 0.0, -5.0)));
    // Normals were not given: flat shading.
    assert!(m.normals.is_empty());
    // No camera in the file: one framing the scene was made.
    assert_eq!(s.cameras.len(), 1);
    assert_eq!(s.cameras[0].name, "default");
}

#[test]
fn negative_determinant_keeps_the_front_face() {
    let mut g = Gltf::new();
    let mesh = g.triangle(None);
    g.node(json!({"mesh": mesh, "scale": [-1.0, 1.0, 1.0]}), true);
    let s = load(&g, "mirror");
    assert!(
        close(face_normal(&s.meshes[0], 0), Vec3::Z),
        "{:?}",
        s.meshes[0]
    );
}

#[test]
fn normals_transform_by_the_inverse_transpose() {
    let mut g = Gltf::new();
    let pos = g.floats(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0], 3);
    let s2 = 0.5f32.sqrt();
    let nrm = g.floats(&[s2, 0.0, s2, s2, 0.0, s2, s2, 0.0, s2], 3);
    let mesh = g.mesh(json!({"attributes": {"POSITION": pos, "NORMAL": nrm}}));
    g.node(json!({"mesh": mesh, "scale": [2.0, 1.0, 1.0]}), true);
    let s = load(&g, "normals");
    // inverse transpose of diag(2,1,1) is diag(0.5,1,1): (s2, 0, s2) -> normalize(0.5, 0, 1)
    let want = Vec3::new(0.5, 0.0, 1.0).normalize();
    assert!(
        close(s.meshes[0].normals[0], want),
        "{}",
        s.meshes[0].normals[0]
    );
}

#[test]
fn non_indexed_strips_fans_and_skipped_points() {
    let mut g = Gltf::new();
    // Non-indexed triangle list of 2 triangles.
    let pos = g.floats(
        &[
            0., 0., 0., 1., 0., 0., 0., 1., 0., 1., 0., 0., 1., 1., 0., 0., 1., 0.,
        ],
        3,
    );
    let list = g.mesh(json!({"attributes": {"POSITION": pos}}));
    // A strip of 4 vertices = 2 triangles, both facing +Z.
    let spos = g.floats(&[0., 0., 0., 1., 0., 0., 0., 1., 0., 1., 1., 0.], 3);
    let strip = g.mesh(json!({"attributes": {"POSITION": spos}, "mode": 5}));
    let fan = g.mesh(json!({"attributes": {"POSITION": spos}, "mode": 6}));
    let points = g.mesh(json!({"attributes": {"POSITION": spos}, "mode": 0}));
    for m in [list, strip, fan, points] {
        g.node(json!({"mesh": m}), true);
    }
    let s = load(&g, "modes");
    assert_eq!(s.meshes.len(), 3);
    assert_eq!(s.meshes[0].indices.len(), 2);
    assert_eq!(s.meshes[1].indices.len(), 2);
    for t in 0..2 {
        assert!(
            close(face_normal(&s.meshes[1], t), Vec3::Z),
            "strip winding alternates"
        );
    }
    assert_eq!(s.meshes[2].indices.len(), 2);
    assert!(
        s.warnings.iter().any(|w| w.contains("Points")),
        "{:?}",
        s.warnings
    );
}

#[test]
fn uv_sets_and_generated_tangents() {
    let dir = scratch("tangents");
    png8(&dir.join("n.png"), 1, 1, &[[128, 128, 255, 255]]);
    let mut g = Gltf::new();
    let pos = g.floats(&[0., 0., 0., 1., 0., 0., 0., 1., 0.], 3);
    let uv0 = g.floats(&[0., 1., 1., 1., 0., 0.], 2);
    let uv1 = g.floats(&[0.5, 0.5, 0.25, 0.5, 0.5, 0.25], 2);
    let tex = g.texture("n.png", None);
    let mat = g.material(json!({"normalTexture": {"index": tex, "scale": 0.5}}));
    let mesh = g.mesh(json!({"attributes": {"POSITION": pos, "TEXCOORD_0": uv0, "TEXCOORD_1": uv1}, "material": mat}));
    g.node(json!({"mesh": mesh}), true);
    let s = load_scene(&g.write(&dir, "t")).unwrap();
    let m = &s.meshes[0];
    assert_eq!(m.uvs[1], Vec2::new(1.0, 1.0));
    assert_eq!(m.uvs1[1], Vec2::new(0.25, 0.5));
    let mat = &s.materials[m.material as usize];
    assert_eq!(mat.normal_scale, 0.5);
    assert_eq!(m.tangents.len(), m.positions.len());
    assert_eq!(
        m.normals.len(),
        m.positions.len(),
        "a flat mesh gets its face normals for tangent space"
    );
    for (t, n) in m.tangents.iter().zip(&m.normals) {
        assert!(close(t.truncate(), Vec3::X), "tangent follows +u: {t}");
        assert!(
            close(n.cross(t.truncate()) * t.w, Vec3::Y),
            "bitangent toward decreasing v"
        );
    }
}

#[test]
fn cameras_by_name_with_resolution_and_pose() {
    let mut g = Gltf::new();
    let mesh = g.triangle(None);
    g.node(json!({"mesh": mesh}), true);
    let c0 = g.camera(json!({"name": "wide", "type": "perspective", "perspective": {"yfov": 1.0, "aspectRatio": 2.0, "znear": 0.1}}));
    let c1 = g.camera(json!({"name": "square", "type": "perspective", "perspective": {"yfov": 0.5, "znear": 0.1}}));
    let c2 = g.camera(json!({"type": "orthographic", "orthographic": {"xmag": 1.0, "ymag": 1.0, "znear": 0.1, "zfar": 10.0}}));
    let rot = Quat::from_rotation_y(std::f32::consts::FRAC_PI_2);
    g.node(json!({"camera": c0, "translation": [1.0, 2.0, 3.0], "rotation": rot.to_array(), "scale": [3.0, 3.0, 3.0]}), true);
    let parent_child = g.node(json!({"camera": c1}), false);
    g.node(
        json!({"translation": [0.0, 5.0, 0.0], "children": [parent_child]}),
        true,
    );
    g.node(json!({"camera": c2}), true);
    let s = load(&g, "cameras");
    assert_eq!(s.cameras.len(), 2);
    let w = &s.cameras[s.camera_index("wide").unwrap()];
    assert_eq!((w.width, w.height), (1440, 720));
    assert_eq!(w.yfov, 1.0);
    assert!(close(w.origin(), Vec3::new(1.0, 2.0, 3.0)));
    // Rotated 90 degrees about +Y, the camera's -Z looks down world -X; the scale is removed.
    assert!(close(w.forward(), Vec3::NEG_X));
    assert!((w.world_from_camera.x_axis.truncate().length() - 1.0).abs() < 1e-5);
    let q = &s.cameras[s.camera_index("square").unwrap()];
    assert!(close(q.origin(), Vec3::new(0.0, 5.0, 0.0)));
    assert_eq!(q.height, 720);
    assert!(s.warnings.iter().any(|w| w.contains("orthographic")));
}

#[test]
fn materials_factors_textures_and_extensions() {
    let dir = scratch("materials");
    // 2x1 texture: left texel sRGB 0.5 grey, right texel white; alpha 128.
    png8(
        &dir.join("base.png"),
        2,
        1,
        &[[128, 128, 128, 128], [255, 255, 255, 255]],
    );
    png8(&dir.join("mr.png"), 1, 1, &[[0, 51, 102, 255]]);
    png16(&dir.join("spec16.png"), 1, 1, &[[65535, 32768, 0]]);
    let mut g = Gltf::new();
    for e in [
        "KHR_materials_transmission",
        "KHR_materials_ior",
        "KHR_materials_specular",
        "KHR_materials_emissive_strength",
        "KHR_texture_transform",
        "KHR_materials_volume",
    ] {
        g.extension(e, false);
    }
    let base = g.texture(
        "base.png",
        Some(json!({"magFilter": 9728, "wrapS": 33071, "wrapT": 33648})),
    );
    let mr = g.texture("mr.png", None);
    let spec = g.texture("spec16.png", None);
    let mat = g.material(json!({
        "name": "glassy",
        "pbrMetallicRoughness": {
            "baseColorFactor": [0.5, 1.0, 1.0, 1.0],
            "baseColorTexture": {"index": base, "texCoord": 0,
                "extensions": {"KHR_texture_transform": {"offset": [0.25, 0.5], "rotation": 0.5, "scale": [2.0, 3.0]}}},
            "metallicFactor": 0.5, "roughnessFactor": 0.8,
            "metallicRoughnessTexture": {"index": mr}
        },
        "emissiveFactor": [1.0, 0.5, 0.25],
        "doubleSided": false,
        "alphaMode": "MASK", "alphaCutoff": 0.3,
        "extensions": {
            "KHR_materials_emissive_strength": {"emissiveStrength": 4.0},
            "KHR_materials_transmission": {"transmissionFactor": 0.7, "transmissionTexture": {"index": mr}},
            "KHR_materials_ior": {"ior": 1.33},
            "KHR_materials_specular": {"specularFactor": 0.25, "specularTexture": {"index": spec}, "specularColorFactor": [1.0, 0.5, 0.5]},
            "KHR_materials_volume": {"thicknessFactor": 0.1}
        }
    }));
    let lambert = g.material(json!({"name": "lambert", "alphaMode": "BLEND",
        "extensions": {"KHR_materials_specular": {"specularFactor": 0.0}}}));
    let m0 = g.triangle(Some(mat));
    let m1 = g.triangle(Some(lambert));
    g.node(json!({"mesh": m0}), true);
    g.node(json!({"mesh": m1, "translation": [0.0, 0.0, 1.0]}), true);
    let s = load_scene(&g.write(&dir, "m")).unwrap();

    let m = s.materials.iter().find(|m| m.name == "glassy").unwrap();
    assert_eq!(m.base_color, Vec4::new(0.5, 1.0, 1.0, 1.0));
    assert_eq!((m.metallic, m.roughness), (0.5, 0.8));
    assert_eq!(m.emission, Vec3::new(4.0, 2.0, 1.0));
    assert_eq!(m.transmission, 0.7);
    assert_eq!(m.ior, 1.33);
    assert_eq!(m.specular, 0.25);
    assert!(!m.double_sided);
    assert_eq!(m.alpha_mode, AlphaMode::Mask(0.3));
    let tr = m.base_color_tex.as_ref().unwrap();
    assert_eq!(
        (tr.offset, tr.rotation, tr.scale),
        (Vec2::new(0.25, 0.5), 0.5, Vec2::new(2.0, 3.0))
    );

    // Base colour texture: sRGB-decoded colour, linear alpha, sampler state.
    let bt = &s.textures[tr.texture as usize];
    assert_eq!((bt.width, bt.height), (2, 1));
    assert!(
        (bt.texels.get(0).x - 0.2158605).abs() < 1e-4,
        "sRGB 128/255 -> linear: {}",
        bt.texels.get(0).x
    );
    assert!(
        (bt.texels.get(0).w - 128.0 / 255.0).abs() < 1e-6,
        "alpha stays linear"
    );
    assert_eq!(
        (bt.wrap_s, bt.wrap_t, bt.filter),
        (
            WrapMode::ClampToEdge,
            WrapMode::MirroredRepeat,
            Filter::Nearest
        )
    );
    // Metallic-roughness texture: linear, G = roughness, B = metallic.
    let mt = &s.textures[m.metallic_roughness_tex.as_ref().unwrap().texture as usize];
    assert!((mt.texels.get(0).y - 0.2).abs() < 1e-6 && (mt.texels.get(0).z - 0.4).abs() < 1e-6);
    assert_eq!(
        m.transmission_tex.as_ref().unwrap().texture,
        m.metallic_roughness_tex.as_ref().unwrap().texture
    );
    // 16-bit specular texture, linear.
    let st = &s.textures[m.specular_tex.as_ref().unwrap().texture as usize];
    assert!((st.texels.get(0).y - 32768.0 / 65535.0).abs() < 1e-6);
    // The evaluated parameters at uv where the transform maps to the left texel.
    // uv (0, 0) maps to offset (0.25, 0.5): the left texel, nearest filter.
    let sp = m.eval(&s.textures, &[Vec2::ZERO, Vec2::ZERO]);
    assert!(
        (sp.params.albedo.x - 0.5 * 0.2158605).abs() < 1e-4,
        "{}",
        sp.params.albedo
    );
    assert!((sp.params.roughness - 0.8 * 0.2).abs() < 1e-5);
    assert!((sp.params.transparency - 0.7 * 0.0).abs() < 1e-6);
    assert!(
        (sp.params.specular - 0.25).abs() < 1e-6,
        "specular x texture A (opaque)"
    );
    assert!((sp.emission - Vec3::new(4.0, 2.0, 1.0)).length() < 1e-6);

    let l = s.materials.iter().find(|m| m.name == "lambert").unwrap();
    assert_eq!(
        l.specular, 0.0,
        "specularFactor 0 is a pure Lambertian surface"
    );
    assert_eq!(l.alpha_mode, AlphaMode::Blend);
    assert_eq!(l.metallic, 1.0, "glTF's default metallicFactor");

    let warns = s.warnings.join("\n");
    for needle in [
        "specularColor",
        "KHR_materials_volume",
        "tints transmitted light",
        "BLEND",
    ] {
        assert!(
            warns.contains(needle),
            "missing warning about {needle}: {warns}"
        );
    }
}

#[test]
fn punctual_lights_convert_at_683_lm_per_w() {
    let mut g = Gltf::new();
    g.extension("KHR_lights_punctual", false);
    let mesh = g.triangle(None);
    g.node(json!({"mesh": mesh}), true);
    g.json["extensions"] = json!({"KHR_lights_punctual": {"lights": [
        {"type": "point", "intensity": 683.0, "color": [1.0, 0.5, 0.25]},
        {"type": "spot", "intensity": 1366.0, "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.4}},
        {"type": "directional", "intensity": 68.3}
    ]}});
    for (i, t) in [
        (0, [1.0, 2.0, 3.0]),
        (1, [0.0, 3.0, 0.0]),
        (2, [0.0, 0.0, 0.0]),
    ] {
        let rot = if i == 0 {
            Quat::IDENTITY
        } else {
            Quat::from_rotation_x(-std::f32::consts::FRAC_PI_2)
        };
        g.node(json!({"translation": t, "rotation": rot.to_array(), "extensions": {"KHR_lights_punctual": {"light": i}}}), true);
    }
    let s = load(&g, "lights");
    assert_eq!(s.lights.len(), 3);
    let Light::Point {
        position,
        intensity,
    } = s.lights[0]
    else {
        panic!()
    };
    assert!(close(position, Vec3::new(1.0, 2.0, 3.0)));
    assert!(
        close(intensity, Vec3::new(1.0, 0.5, 0.25)),
        "683 cd = 1 W/sr"
    );
    let Light::Spot {
        position,
        direction,
        intensity,
        inner_cone,
        outer_cone,
    } = s.lights[1]
    else {
        panic!()
    };
    assert!(close(position, Vec3::new(0.0, 3.0, 0.0)));
    assert!(
        close(direction, Vec3::NEG_Y),
        "a spot points along its local -Z: {direction}"
    );
    assert!(close(intensity, Vec3::splat(2.0)));
    assert_eq!((inner_cone, outer_cone), (0.2, 0.4));
    let Light::Directional {
        direction,
        irradiance,
    } = s.lights[2]
    else {
        panic!()
    };
    assert!(close(direction, Vec3::NEG_Y));
    assert!(close(irradiance, Vec3::splat(0.1)), "68.3 lux = 0.1 W/m^2");
}

#[test]
fn extensions_required_and_used() {
    let mut g = Gltf::new();
    let mesh = g.triangle(None);
    g.node(json!({"mesh": mesh}), true);
    g.extension("EXT_fancy_thing", false);
    let s = load(&g, "ext-used");
    assert!(s.warnings.iter().any(|w| w.contains("EXT_fancy_thing")));
    g.extension("KHR_draco_mesh_compression", true);
    let dir = scratch("ext-required");
    let err = load_scene(&g.write(&dir, "e")).unwrap_err();
    assert!(
        matches!(&err, LoadError::UnsupportedExtension { name, .. } if name == "KHR_draco_mesh_compression"),
        "{err}"
    );
    assert!(err.to_string().contains("e.gltf"));
}

#[test]
fn glb_and_embedded_buffers() {
    let mut g = Gltf::new();
    let mesh = g.triangle(None);
    g.node(json!({"mesh": mesh}), true);
    let dir = scratch("glb");
    let glb = dir.join("model.glb");
    std::fs::write(&glb, g.glb()).unwrap();
    let s = load_scene(&glb).unwrap();
    assert_eq!(s.triangle_count(), 1);
    // In memory, without a folder.
    assert_eq!(
        load_gltf_from_slice(&g.glb(), None)
            .unwrap()
            .triangle_count(),
        1
    );
    // A data: URI buffer.
    let mut j = g.json.clone();
    let b64 = loader_common::base64_encode(&g.bin);
    j["buffers"] = json!([{"byteLength": g.bin.len(), "uri": format!("data:application/octet-stream;base64,{b64}")}]);
    let s = load_gltf_from_slice(&serde_json::to_vec(&j).unwrap(), None).unwrap();
    assert!(close(s.meshes[0].positions[1], Vec3::X));
    // A folder holding one glTF is a scene, named after the folder.
    let s = load_scene(&dir).unwrap();
    assert_eq!(s.name, dir.file_name().unwrap().to_str().unwrap());
}

#[test]
fn texture_transform_on_normal_texture_and_uv_evaluation() {
    let dir = scratch("tt");
    png8(&dir.join("n.png"), 1, 1, &[[128, 128, 255, 255]]);
    png8(
        &dir.join("c.png"),
        2,
        2,
        &[
            [255, 0, 0, 255],
            [0, 255, 0, 255],
            [0, 0, 255, 255],
            [255, 255, 255, 255],
        ],
    );
    let mut g = Gltf::new();
    g.extension("KHR_texture_transform", false);
    let n = g.texture("n.png", None);
    let c = g.texture("c.png", Some(json!({"magFilter": 9728})));
    let mat = g.material(json!({
        "normalTexture": {"index": n, "extensions": {"KHR_texture_transform": {"offset": [0.5, 0.0], "scale": [4.0, 4.0], "texCoord": 1}}},
        "pbrMetallicRoughness": {"baseColorTexture": {"index": c, "extensions": {"KHR_texture_transform": {"offset": [0.5, 0.0]}}}}
    }));
    let pos = g.floats(&[0., 0., 0., 1., 0., 0., 0., 1., 0.], 3);
    let uv = g.floats(&[0., 0., 1., 0., 0., 1.], 2);
    let mesh = g.mesh(json!({"attributes": {"POSITION": pos, "TEXCOORD_0": uv, "TEXCOORD_1": uv}, "material": mat}));
    g.node(json!({"mesh": mesh}), true);
    let s = load_scene(&g.write(&dir, "tt")).unwrap();
    let m = &s.materials[0];
    let nt = m.normal_tex.as_ref().unwrap();
    assert_eq!(
        (nt.offset, nt.scale, nt.texcoord),
        (Vec2::new(0.5, 0.0), Vec2::splat(4.0), 1)
    );
    // uv (0.25, 0.25) + offset (0.5, 0) lands in the top-right texel (green), nearest filter.
    let a = m.eval(&s.textures, &[Vec2::new(0.25, 0.25), Vec2::ZERO]);
    assert_eq!(a.params.albedo, Vec3::new(0.0, 1.0, 0.0));
    assert!(a.normal_ts.is_some());
    let t = &s.textures[m.base_color_tex.as_ref().unwrap().texture as usize];
    let uv = m
        .base_color_tex
        .as_ref()
        .unwrap()
        .transform_uv(Vec2::new(0.25, 0.25));
    assert_eq!(t.sample(uv), Vec4::new(0.0, 1.0, 0.0, 1.0));
}

#[test]
fn fuzz_seeds_load_in_memory() {
    let seeds = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/seeds/gltf_load");
    for name in ["tri.gltf", "rich.gltf", "rich.glb"] {
        let bytes = std::fs::read(seeds.join(name)).unwrap();
        let s = load_gltf_from_slice(&bytes, None).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(s.triangle_count() >= 1, "{name}");
        if name.starts_with("rich") {
            assert_eq!(s.triangle_count(), 2);
            assert_eq!(
                s.textures.len(),
                2,
                "{name}: sRGB base colour; MR and normal share one linear decode"
            );
            assert_eq!(s.lights.len(), 1);
            assert_eq!((s.cameras[0].width, s.cameras[0].height), (1080, 720));
        }
    }
}
