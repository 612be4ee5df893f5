//! Mitsuba 3 XML import: every plugin of the mapping table on small generated scenes, the
//! orientation conventions (camera, envmap), the pre-2.0 upgrade, and each kind of bad input
//! as an error naming file and line.

mod loader_common;

use epbr::loader::load_scene;
use epbr::scene::environment::EnvironmentKind;
use epbr::scene::{AlphaMode, Light, Scene};
use glam::{Vec2, Vec3};
use loader_common::{exr, png8, scratch};
use std::io::Write;
use std::path::{Path, PathBuf};

fn close(a: Vec3, b: Vec3, tol: f32) -> bool {
    (a - b).length() < tol
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// A Mitsuba `.serialized` file (format 4) holding one triangle.
fn serialized(path: &Path) {
    let mut body = Vec::new();
    body.extend_from_slice(&0x1000u32.to_le_bytes()); // single precision, no normals
    body.extend_from_slice(b"tri\0");
    body.extend_from_slice(&3u64.to_le_bytes());
    body.extend_from_slice(&1u64.to_le_bytes());
    for v in [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0] {
        body.extend_from_slice(&v.to_le_bytes());
    }
    for i in [0u32, 1, 2] {
        body.extend_from_slice(&i.to_le_bytes());
    }
    let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
    z.write_all(&body).unwrap();
    let mut out = vec![0x1C, 0x04, 4, 0];
    out.extend(z.finish().unwrap());
    out.extend_from_slice(&0u64.to_le_bytes());
    out.extend_from_slice(&1u32.to_le_bytes());
    std::fs::write(path, out).unwrap();
}

fn mesh<'a>(s: &'a Scene, name: &str) -> &'a epbr::scene::Mesh {
    s.meshes
        .iter()
        .find(|m| m.name == name)
        .unwrap_or_else(|| panic!("no mesh {name}"))
}

fn material_of<'a>(s: &'a Scene, mesh_name: &str) -> &'a epbr::scene::Material {
    &s.materials[mesh(s, mesh_name).material as usize]
}

#[test]
fn every_plugin_of_the_table_maps_as_documented() {
    let dir = scratch("mts-plugins");
    std::fs::create_dir_all(dir.join("meshes")).unwrap();
    write(
        &dir,
        "meshes/quad.obj",
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3 4/4\n",
    );
    write(
        &dir,
        "meshes/tri.ply",
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nproperty float u\nproperty float v\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0 0 0\n2 0 0 1 0\n0 2 0 0 1\n3 0 1 2\n",
    );
    serialized(&dir.join("meshes/tri.serialized"));
    png8(&dir.join("albedo.png"), 1, 1, &[[188, 188, 188, 255]]);
    write(
        &dir,
        "materials.xml",
        r#"<scene version="3.0.0">
    <bsdf type="roughconductor" id="metal"><float name="alpha" value="$alpha"/><string name="distribution" value="ggx"/>
        <rgb name="eta" value="0.2, 0.9, 1.1"/><rgb name="k" value="3.9, 2.4, 2.2"/></bsdf>
</scene>"#,
    );
    let xml = write(
        &dir,
        "scene.xml",
        r#"<scene version="3.0.0">
    <default name="alpha" value="0.09"/>
    <default name="res" value="64"/>
    <include filename="materials.xml"/>
    <integrator type="path"><integer name="max_depth" value="5"/></integrator>
    <sensor type="perspective" id="cam">
        <float name="fov" value="60"/><string name="fov_axis" value="x"/>
        <transform name="to_world"><lookat origin="0, 0, 0" target="0, 0, 1" up="0, 1, 0"/></transform>
        <sampler type="independent"><integer name="sample_count" value="16"/></sampler>
        <film type="hdrfilm"><integer name="width" value="$res"/><integer name="height" value="32"/><rfilter type="box"/></film>
    </sensor>
    <texture type="bitmap" id="tex"><string name="filename" value="albedo.png"/><string name="filter_type" value="nearest"/>
        <transform name="to_uv"><scale x="2" y="3"/><translate x="0.5" y="0"/></transform></texture>
    <bsdf type="twosided" id="white"><bsdf type="diffuse"><ref name="reflectance" id="tex"/></bsdf></bsdf>
    <bsdf type="roughplastic" id="plastic"><rgb name="diffuse_reflectance" value="0.1, 0.2, 0.3"/>
        <float name="specular_reflectance" value="0.5"/><float name="int_ior" value="1.6"/><float name="alpha" value="0.25"/></bsdf>
    <bsdf type="dielectric" id="glass"><string name="int_ior" value="bk7"/></bsdf>
    <bsdf type="principled" id="pr"><rgb name="base_color" value="0.9, 0.5, 0.1"/><float name="roughness" value="0.3"/>
        <float name="metallic" value="0.7"/><float name="eta" value="1.4"/></bsdf>
    <bsdf type="mask" id="masked"><float name="opacity" value="0.25"/><bsdf type="diffuse"/></bsdf>
    <bsdf type="diffuse" id="checker"><texture type="checkerboard" name="reflectance">
        <rgb name="color0" value="1, 0, 0"/><rgb name="color1" value="0, 0, 1"/></texture></bsdf>
    <shape type="obj" id="quad"><string name="filename" value="meshes/quad.obj"/><ref id="white"/>
        <transform name="to_world"><scale value="2"/><rotate y="1" angle="90"/><translate x="1" y="0" z="5"/></transform></shape>
    <shape type="ply" id="ply"><string name="filename" value="meshes/tri.ply"/><ref id="metal"/><boolean name="face_normals" value="true"/></shape>
    <shape type="serialized" id="ser"><string name="filename" value="meshes/tri.serialized"/><ref id="plastic"/></shape>
    <shape type="rectangle" id="light"><boolean name="flip_normals" value="true"/>
        <transform name="to_world"><translate z="3"/></transform>
        <emitter type="area"><rgb name="radiance" value="4, 5, 6"/></emitter></shape>
    <shape type="cube" id="cube"><ref id="glass"/></shape>
    <shape type="sphere" id="sphere"><point name="center" x="0" y="10" z="0"/><float name="radius" value="2"/><ref id="pr"/></shape>
    <shape type="disk" id="disk"><ref id="masked"/></shape>
    <shape type="rectangle" id="checkered"><ref id="checker"/></shape>
    <emitter type="point"><point name="position" value="1, 2, 3"/><rgb name="intensity" value="7, 8, 9"/></emitter>
    <emitter type="spot"><transform name="to_world"><lookat origin="0, 5, 0" target="0, 0, 0" up="1, 0, 0"/></transform>
        <float name="cutoff_angle" value="30"/><float name="beam_width" value="10"/><rgb name="intensity" value="2"/></emitter>
    <emitter type="directional"><vector name="direction" value="0, -1, 0"/><rgb name="irradiance" value="3"/></emitter>
    <emitter type="constant"><rgb name="radiance" value="0.5"/></emitter>
</scene>"#,
    );
    let s = load_scene(&xml).expect("scene loads");
    // Settings, sensor.
    assert_eq!(s.settings.max_depth, Some(5));
    assert_eq!(s.settings.spp, Some(16));
    let c = &s.cameras[0];
    assert_eq!((c.name.as_str(), c.width, c.height), ("cam", 64, 32));
    // fov 60 along x on a 2:1 image: tan(y/2) = tan(30 deg) / 2.
    assert!((c.yfov - 2.0 * (30f32.to_radians().tan() / 2.0).atan()).abs() < 1e-5);
    assert!(close(c.forward(), Vec3::Z, 1e-6));
    // Mitsuba's image-right is -X when looking down +Z with +Y up.
    assert!(close(c.world_from_camera.x_axis.truncate(), -Vec3::X, 1e-6));

    // Transforms: scale 2, then a quarter turn about +Y, then the translation.
    let q = mesh(&s, "quad");
    let p1 = q.positions[1]; // (1, 0, 0) -> (2, 0, 0) -> (0, 0, -2) -> (1, 0, 3)
    assert!(close(p1, Vec3::new(1.0, 0.0, 3.0), 1e-5), "{p1}");
    let white = material_of(&s, "quad");
    assert!(white.double_sided && white.specular == 0.0);
    let t = white.base_color_tex.as_ref().unwrap();
    assert_eq!(
        (t.scale, t.offset),
        (Vec2::new(2.0, 3.0), Vec2::new(0.5, 0.0))
    );
    let texel = s.textures[t.texture as usize].texels.get(0);
    assert!(
        (texel.x - 0.5029).abs() < 1e-3,
        "sRGB 188 decodes to 0.503, got {texel}"
    );

    // Conductor: F0 from eta and k, r = sqrt(alpha) with alpha from $alpha.
    let m = material_of(&s, "ply");
    let f = |n: f32, k: f32| ((n - 1.0).powi(2) + k * k) / ((n + 1.0).powi(2) + k * k);
    assert!(close(
        m.base_color.truncate(),
        Vec3::new(f(0.2, 3.9), f(0.9, 2.4), f(1.1, 2.2)),
        1e-6
    ));
    assert!((m.metallic, (m.roughness - 0.3).abs() < 1e-6) == (1.0, true));
    assert!(!m.double_sided);
    assert!(mesh(&s, "ply").normals.is_empty(), "face_normals");
    assert_eq!(mesh(&s, "ply").uvs[2], Vec2::new(0.0, 1.0));

    let pl = material_of(&s, "ser");
    assert!(close(
        pl.base_color.truncate(),
        Vec3::new(0.1, 0.2, 0.3),
        1e-6
    ));
    assert!((pl.specular - 0.5).abs() < 1e-6 && (pl.roughness - 0.5).abs() < 1e-6);
    assert!((pl.ior - 1.6 / 1.000277).abs() < 1e-5);
    // A mesh without normals gets vertex normals (Mitsuba recomputes them).
    assert!(close(mesh(&s, "ser").normals[0], Vec3::Z, 1e-6));

    let glass = material_of(&s, "cube");
    assert_eq!((glass.transmission, glass.roughness), (1.0, 0.0));
    assert!((glass.ior - 1.5046 / 1.000277).abs() < 1e-5);
    assert!(
        s.warnings
            .iter()
            .any(|w| w.contains("dielectric") && w.contains("thin pane"))
    );
    assert_eq!(mesh(&s, "cube").indices.len(), 12);

    let pr = material_of(&s, "sphere");
    assert!((pr.roughness - 0.3).abs() < 1e-6 && (pr.metallic - 0.7).abs() < 1e-6);
    assert_eq!((pr.ior, pr.specular), (1.4, 1.0));
    let top = mesh(&s, "sphere")
        .positions
        .iter()
        .map(|p| p.y)
        .fold(f32::MIN, f32::max);
    assert!((top - 12.0).abs() < 1e-4);

    let masked = material_of(&s, "disk");
    assert_eq!(
        (masked.base_color.w, masked.alpha_mode),
        (0.25, AlphaMode::Blend)
    );

    // Checkerboard: color0 where u and v are in the same half.
    let ch = material_of(&s, "checkered");
    let cp = ch
        .eval(&s.textures, &[Vec2::new(0.25, 0.25), Vec2::ZERO])
        .params;
    let cq = ch
        .eval(&s.textures, &[Vec2::new(0.75, 0.25), Vec2::ZERO])
        .params;
    assert_eq!((cp.albedo, cq.albedo), (Vec3::X, Vec3::Z));

    // Area light: flip_normals turns the rectangle to face -Z.
    let l = mesh(&s, "light");
    let [a, b, cc] = l.indices[0].map(|i| l.positions[i as usize]);
    assert!((b - a).cross(cc - a).z < 0.0);
    assert_eq!(material_of(&s, "light").emission, Vec3::new(4.0, 5.0, 6.0));

    // Lights and environment.
    assert!(s.lights.contains(&Light::Point {
        position: Vec3::new(1.0, 2.0, 3.0),
        intensity: Vec3::new(7.0, 8.0, 9.0)
    }));
    let spot = s
        .lights
        .iter()
        .find(|l| matches!(l, Light::Spot { .. }))
        .unwrap();
    if let Light::Spot {
        direction,
        inner_cone,
        outer_cone,
        ..
    } = spot
    {
        assert!(close(*direction, -Vec3::Y, 1e-6));
        assert!(
            (inner_cone.to_degrees() - 10.0).abs() < 1e-4
                && (outer_cone.to_degrees() - 30.0).abs() < 1e-4
        );
    }
    assert!(s.lights.contains(&Light::Directional {
        direction: -Vec3::Y,
        irradiance: Vec3::splat(3.0)
    }));
    assert!(close(
        s.environment.as_ref().unwrap().radiance(Vec3::X),
        Vec3::splat(0.5),
        1e-6
    ));
}

/// Mitsuba's envmap lookup, written out here independently of the loader: u = atan2(x, -z)
/// / 2pi, v = acos(y) / pi in the emitter's local frame, filtered bilinearly between texel
/// centres (Mitsuba's default), as continuous texel coordinates (away from the u seam).
fn mitsuba_texel(w: usize, h: usize, local: Vec3) -> (f32, f32) {
    let u = (local.x.atan2(-local.z) / std::f32::consts::TAU).rem_euclid(1.0);
    let v = local.y.clamp(-1.0, 1.0).acos() / std::f32::consts::PI;
    (
        u * w as f32 - 0.5,
        (v * h as f32 - 0.5).clamp(0.0, h as f32 - 1.0),
    )
}

#[test]
fn envmap_orientation_is_mitsubas() {
    let dir = scratch("mts-env");
    // Every texel a distinct colour: (column, row, 1) / size; linear in the texel's
    // position, so the bilinear lookup's value is the continuous position itself.
    let (w, h) = (64usize, 32usize);
    exr(&dir.join("env.exr"), w, h, |x, y| {
        [x as f32 / w as f32, y as f32 / h as f32, 1.0]
    });
    write(&dir, "tri.obj", "v 0 -9 0\nv 1 -9 0\nv 0 -9 1\nf 1 2 3\n");
    // Directions away from the poles and the u seam of every frame below.
    let dirs = [
        Vec3::new(0.8, 0.1, -0.3).normalize(),
        Vec3::new(1.0, 0.05, 0.1).normalize(),
        Vec3::new(0.3, 0.4, 0.8).normalize(),
        Vec3::new(-0.7, -0.2, 0.1).normalize(),
        Vec3::new(-0.4, 0.3, -0.6).normalize(),
    ];
    for (xf, inv) in [
        ("", glam::Mat3::IDENTITY),
        (
            "<rotate y=\"1\" angle=\"90\"/>",
            glam::Mat3::from_rotation_y(-90f32.to_radians()),
        ),
        (
            "<rotate x=\"1\" angle=\"90\"/>",
            glam::Mat3::from_rotation_x(-90f32.to_radians()),
        ),
    ] {
        let xml = write(
            &dir,
            "scene.xml",
            &format!(
                r#"<scene version="3.0.0">
            <shape type="obj"><string name="filename" value="tri.obj"/></shape>
            <emitter type="envmap"><string name="filename" value="env.exr"/><float name="scale" value="2"/>
                <transform name="to_world">{xf}</transform></emitter></scene>"#
            ),
        );
        let s = load_scene(&xml).unwrap();
        let env = s.environment.as_ref().unwrap();
        assert!(matches!(env.kind, EnvironmentKind::Map { .. }));
        for d in dirs {
            let (i, j) = mitsuba_texel(w, h, inv * d);
            let want = 2.0 * Vec3::new(i / w as f32, j / h as f32, 1.0);
            let got = env.radiance(d);
            // The resampled case (a turn about X) is filtered twice: within a texel of it.
            let tol = if xf.contains("x=") {
                2.5 / w as f32 * 2.0
            } else {
                1e-4
            };
            assert!(
                close(got, want, tol),
                "{xf} {d}: got {got}, Mitsuba sees {want}"
            );
        }
    }
}

#[test]
fn old_scenes_are_upgraded_with_a_warning() {
    let dir = scratch("mts-old");
    write(&dir, "tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    let xml = write(
        &dir,
        "old.xml",
        r##"<?xml version="1.0"?>
<scene version="0.6.0">
    <integrator type="path"><integer name="maxDepth" value="3"/></integrator>
    <sensor type="perspective"><float name="fov" value="45"/><string name="fovAxis" value="y"/>
        <transform name="toWorld"><lookAt origin="0,0,-5" target="0,0,0" up="0,1,0"/></transform>
        <film type="hdrfilm"><integer name="width" value="20"/><integer name="height" value="10"/></film></sensor>
    <shape type="obj"><string name="filename" value="tri.obj"/>
        <bsdf type="roughplastic"><float name="intIOR" value="1.7"/><srgb name="diffuseReflectance" value="#808080"/></bsdf></shape>
</scene>"##,
    );
    let s = load_scene(&xml).expect("0.6 scene loads");
    assert!(
        s.warnings
            .iter()
            .any(|w| w.contains("older than 2.0") && w.contains("old.xml"))
    );
    assert_eq!(s.settings.max_depth, Some(3));
    assert!((s.cameras[0].yfov.to_degrees() - 45.0).abs() < 1e-4);
    assert!(close(
        s.cameras[0].origin(),
        Vec3::new(0.0, 0.0, -5.0),
        1e-6
    ));
    let m = &s.materials[s.meshes[0].material as usize];
    assert!((m.ior - 1.7 / 1.000277).abs() < 1e-5);
    assert!(
        (m.base_color.x - 0.2158).abs() < 1e-3,
        "srgb #808080 is linear 0.216"
    );
}

/// Each bad input is an error naming the file and the line.
#[test]
fn bad_input_names_file_and_line() {
    let dir = scratch("mts-bad");
    write(&dir, "tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    let ok_shape = r#"<shape type="obj"><string name="filename" value="tri.obj"/></shape>"#;
    write(
        &dir,
        "a.xml",
        "<scene version=\"3.0.0\">\n<include filename=\"b.xml\"/>\n</scene>",
    );
    write(
        &dir,
        "b.xml",
        "<scene version=\"3.0.0\">\n\n<include filename=\"a.xml\"/>\n</scene>",
    );
    let cases: Vec<(&str, String, &[&str])> = vec![
        ("malformed.xml", format!("<scene version=\"3.0.0\">\n{ok_shape}\n<shape type=\"obj\">\n</scene>"), &["malformed.xml", "line 4", "malformed XML"]),
        ("subst.xml", format!("<scene version=\"3.0.0\">\n{ok_shape}\n<integrator type=\"path\"><integer name=\"max_depth\" value=\"$depth\"/></integrator></scene>"), &["subst.xml", "line 3", "$depth has no value"]),
        ("loop.xml", "<scene version=\"3.0.0\">\n<include filename=\"a.xml\"/>\n</scene>".into(), &["b.xml", "line 3", "include loop", "a.xml -> b.xml -> a.xml"]),
        ("nomesh.xml", "<scene version=\"3.0.0\">\n\n<shape type=\"obj\"><string name=\"filename\" value=\"missing.obj\"/></shape></scene>".into(), &["missing.obj", "file not found", "nomesh.xml:3"]),
        ("notex.xml", format!("<scene version=\"3.0.0\">\n{ok_shape}\n<shape type=\"obj\"><string name=\"filename\" value=\"tri.obj\"/><bsdf type=\"diffuse\"><texture type=\"bitmap\" name=\"reflectance\"><string name=\"filename\" value=\"nope.png\"/></texture></bsdf></shape></scene>"), &["nope.png", "file not found", "notex.xml:3"]),
        ("badref.xml", format!("<scene version=\"3.0.0\">\n{ok_shape}\n\n<shape type=\"obj\"><string name=\"filename\" value=\"tri.obj\"/><ref id=\"nothing\"/></shape></scene>"), &["badref.xml", "line 4", "unknown id `nothing`"]),
        ("shape.xml", "<scene version=\"3.0.0\">\n<shape type=\"hair\"/></scene>".into(), &["shape.xml", "line 2", "shape `hair` is not supported"]),
        ("bsdf.xml", "<scene version=\"3.0.0\">\n<shape type=\"cube\">\n<bsdf type=\"measured\"/></shape></scene>".into(), &["bsdf.xml", "line 3", "BSDF `measured` is not supported"]),
        ("emitter.xml", format!("<scene version=\"3.0.0\">\n{ok_shape}\n<emitter type=\"sunsky\"/></scene>"), &["emitter.xml", "line 3", "emitter `sunsky`", "change the picture"]),
        ("medium.xml", format!("<scene version=\"3.0.0\">\n{ok_shape}\n<medium type=\"homogeneous\"/></scene>"), &["medium.xml", "line 3", "participating media"]),
        ("dup.xml", "<scene version=\"3.0.0\">\n<bsdf type=\"diffuse\" id=\"x\"/>\n<bsdf type=\"diffuse\" id=\"x\"/></scene>".into(), &["dup.xml", "line 3", "used twice"]),
        ("noversion.xml", "<scene>\n</scene>".into(), &["noversion.xml", "line 1", "version"]),
        ("notscene.xml", "<shape type=\"cube\"/>".into(), &["notscene.xml", "<scene"]),
        ("badfloat.xml", "<scene version=\"3.0.0\">\n<shape type=\"sphere\"><float name=\"radius\" value=\"big\"/></shape></scene>".into(), &["badfloat.xml", "line 2", "`big` is not a finite number"]),
    ];
    for (name, text, want) in cases {
        let p = write(&dir, name, &text);
        let err = load_scene(&p).expect_err(name).to_string();
        for w in want {
            assert!(err.contains(w), "{name}: `{err}` lacks `{w}`");
        }
    }
    // Unknown but harmless elements and parameters are warnings that name them.
    let p = write(
        &dir,
        "warn.xml",
        &format!(
            "<scene version=\"3.0.0\">\n{ok_shape}\n<shape type=\"cube\"><float name=\"wobble\" value=\"1\"/></shape>\n<integrator type=\"bdpt\"/></scene>"
        ),
    );
    let s = load_scene(&p).unwrap();
    assert!(
        s.warnings
            .iter()
            .any(|w| w.contains("warn.xml:3") && w.contains("wobble")),
        "{:?}",
        s.warnings
    );
    assert!(s.warnings.iter().any(|w| w.contains("bdpt")));
}

/// docs/mitsuba.md shows the mapping table of the code, row for row.
#[test]
fn the_docs_table_is_the_code_table() {
    let doc = std::fs::read_to_string("docs/mitsuba.md").unwrap();
    let table = epbr::loader::mitsuba::mapping::markdown_table();
    assert!(
        doc.contains(&table),
        "docs/mitsuba.md must contain the table of src/loader/mitsuba/mapping.rs:\n{table}"
    );
}

/// The fuzz seeds (fuzz/seeds/mitsuba_xml/) load in the folder the fuzz target makes.
#[test]
fn fuzz_seeds_load() {
    let dir = scratch("mts-seeds");
    write(
        &dir,
        "box.obj",
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3 4/4\n",
    );
    write(
        &dir,
        "tri.ply",
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
    );
    write(
        &dir,
        "inc.xml",
        r#"<scene version="3.0.0"><bsdf type="diffuse" id="inc"/></scene>"#,
    );
    png8(&dir.join("t.png"), 1, 1, &[[128, 128, 128, 255]]);
    exr(&dir.join("env.exr"), 4, 2, |x, y| [x as f32, y as f32, 1.0]);
    for seed in std::fs::read_dir("fuzz/seeds/mitsuba_xml").unwrap() {
        let p = seed.unwrap().path();
        let text = std::fs::read_to_string(&p).unwrap();
        let s = epbr::loader::mitsuba::load_mitsuba_str(&text, &dir.join("scene.xml"))
            .unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        assert!(s.triangle_count() > 0);
    }
}

/// A public Mitsuba 3 interior (refs/veach-ajar, CC0) loads and renders without error.
#[test]
fn veach_ajar_renders() {
    let s = load_scene(Path::new("refs/veach-ajar/scene.xml")).expect("veach-ajar loads");
    assert!(s.triangle_count() > 1000 && s.textures.len() >= 3);
    let world = epbr::render::world::World::new(&s, epbr::accel::Backend::Bvh);
    let set = epbr::render::RenderSettings {
        spp: 4,
        width: 24,
        height: 24,
        max_depth: 6,
        want_x: false,
        ..Default::default()
    };
    let mut film = epbr::render::film::Film::new(24, 24);
    let rays = epbr::render::camera::RayGen::new(&s.cameras[0], 24, 24);
    epbr::render::render_pass(&world, &rays, &set, &mut film, 0, set.spp, &|_| {});
    assert_eq!(film.dropped(), 0);
    let mean: f64 = film.pixels.iter().map(|p| p.mean()[0] as f64).sum::<f64>() / 576.0;
    assert!(mean.is_finite() && mean > 0.0, "mean {mean}");
}
