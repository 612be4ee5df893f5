//! OBJ + MTL loading and the MTL mapping of docs/conventions.md.

mod loader_common;

use epbr::loader::{LoadError, load_scene};
use epbr::scene::AlphaMode;
use glam::{Vec2, Vec3};
use loader_common::{png8, scratch};

const MTL: &str = "\
newmtl lambert
Kd 0.5 0.25 0.125

newmtl shiny
Kd 0.8 0.8 0.8
Ks 0.04 0.04 0.04
Ns 98
Ni 1.45
Ke 2 3 4

newmtl pbr
Kd 1 1 1
Pr 0.3
Pm 0.9
map_Kd tex/c.png

newmtl glass
Kd 1 1 1
Ks 1 1 1
illum 7

newmtl filter
Tf 0.5 0.5 0.5

newmtl cutout
d 0.25

newmtl tr
Tr 0.75
";

fn obj() -> String {
    let mut s = String::from(
        "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 1.5 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 1\n",
    );
    for (i, m) in ["lambert", "shiny", "pbr", "glass", "filter", "cutout", "tr"]
        .iter()
        .enumerate()
    {
        s += &format!("o obj{i}\nusemtl {m}\n");
        // pentagon (5 vertices) for the first, quads otherwise
        s += if i == 0 {
            "f 1/1 2/2 3/3 5/5 4/4\n"
        } else {
            "f 1/1 2/2 3/3 4/4\n"
        };
    }
    s
}

#[test]
fn mtl_mapping_and_triangulation() {
    let dir = scratch("obj");
    std::fs::create_dir_all(dir.join("tex")).unwrap();
    png8(&dir.join("tex/c.png"), 1, 1, &[[255, 128, 0, 255]]);
    std::fs::write(dir.join("m.mtl"), MTL).unwrap();
    std::fs::write(dir.join("room.obj"), obj()).unwrap();
    let s = load_scene(&dir.join("room.obj")).unwrap();
    assert_eq!(s.unit, "scene units");
    assert_eq!(s.name, "room");
    assert_eq!(s.meshes.len(), 7);
    assert_eq!(s.meshes[0].indices.len(), 3, "a pentagon is 3 triangles");
    assert_eq!(s.meshes[1].indices.len(), 2);
    // v is flipped to the top-left origin.
    assert_eq!(s.meshes[1].uvs[0], Vec2::new(0.0, 1.0));
    let mat = |name: &str| s.materials.iter().find(|m| m.name == name).unwrap();
    for m in &s.materials {
        assert!(m.double_sided, "OBJ faces are double-sided");
    }

    let l = mat("lambert");
    assert_eq!(l.base_color.truncate(), Vec3::new(0.5, 0.25, 0.125));
    assert_eq!(l.specular, 0.0, "no Ks and no PBR keys: pure Lambert");
    assert_eq!(l.roughness, 1.0);

    let sh = mat("shiny");
    assert_eq!(sh.specular, 1.0);
    assert!(
        (sh.roughness - 0.02f32.powf(0.25)).abs() < 1e-6,
        "Ns 98 -> (2/100)^(1/4)"
    );
    assert_eq!(sh.ior, 1.45);
    assert_eq!(sh.emission, Vec3::new(2.0, 3.0, 4.0));

    let p = mat("pbr");
    assert_eq!((p.roughness, p.metallic, p.specular), (0.3, 0.9, 1.0));
    let t = &s.textures[p.base_color_tex.as_ref().unwrap().texture as usize];
    assert!(
        (t.texels.get(0).x - 1.0).abs() < 1e-6 && (t.texels.get(0).y - 0.2158605).abs() < 1e-4,
        "sRGB decoded"
    );

    assert_eq!(mat("glass").transmission, 1.0);
    assert_eq!(mat("filter").transmission, 0.5);
    let c = mat("cutout");
    assert_eq!((c.base_color.w, c.alpha_mode), (0.25, AlphaMode::Blend));
    assert_eq!(mat("tr").base_color.w, 0.25);
}

#[test]
fn obj_without_materials_gets_the_default() {
    let dir = scratch("obj-plain");
    std::fs::write(
        dir.join("a.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\n",
    )
    .unwrap();
    let s = load_scene(&dir.join("a.obj")).unwrap();
    assert_eq!(s.materials.len(), 1);
    let m = &s.materials[0];
    assert_eq!(
        (m.name.as_str(), m.specular, m.double_sided),
        ("default", 0.0, true)
    );
    assert_eq!(s.meshes[0].normals, vec![Vec3::Z; 3]);
}

#[test]
fn face_less_obj_is_nothing_to_render() {
    let dir = scratch("obj-empty");
    std::fs::write(dir.join("e.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\n").unwrap();
    let err = load_scene(&dir.join("e.obj")).unwrap_err();
    assert!(matches!(err, LoadError::Empty { .. }), "{err}");
}

#[test]
fn missing_mtl_and_texture_name_the_file_and_the_referrer() {
    let dir = scratch("obj-missing");
    std::fs::write(
        dir.join("a.obj"),
        "mtllib nope.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    )
    .unwrap();
    let err = load_scene(&dir.join("a.obj")).unwrap_err();
    assert!(
        matches!(&err, LoadError::NotFound { path, referenced_by: Some(r) } if path.ends_with("nope.mtl") && r.ends_with("a.obj")),
        "{err}"
    );
    std::fs::write(dir.join("b.mtl"), "newmtl x\nmap_Kd gone.png\n").unwrap();
    std::fs::write(
        dir.join("b.obj"),
        "mtllib b.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl x\nf 1 2 3\n",
    )
    .unwrap();
    let err = load_scene(&dir.join("b.obj")).unwrap_err();
    let msg = err.to_string();
    assert!(msg.contains("gone.png") && msg.contains("b.mtl"), "{msg}");
    std::fs::write(dir.join("c.mtl"), "newmtl x\nmap_Kd ../../etc/passwd\n").unwrap();
    std::fs::write(
        dir.join("c.obj"),
        "mtllib c.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl x\nf 1 2 3\n",
    )
    .unwrap();
    assert!(matches!(
        load_scene(&dir.join("c.obj")),
        Err(LoadError::UnsafePath { .. })
    ));
}

#[test]
fn jpeg_and_exr_textures() {
    let dir = scratch("obj-jpeg-exr");
    let img = image::RgbImage::from_pixel(4, 4, image::Rgb([200, 100, 50]));
    img.save(dir.join("c.jpg")).unwrap();
    loader_common::exr(&dir.join("e.exr"), 2, 1, |x, _| [x as f32 * 3.0, 0.5, 0.25]);
    std::fs::write(
        dir.join("m.mtl"),
        "newmtl m\nKd 1 1 1\nKe 1 1 1\nmap_Kd c.jpg\nmap_Ke e.exr\n",
    )
    .unwrap();
    std::fs::write(dir.join("a.obj"), "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl m\nf 1/1 2/2 3/3\n").unwrap();
    let s = load_scene(&dir.join("a.obj")).unwrap();
    let m = &s.materials[0];
    let c = &s.textures[m.base_color_tex.as_ref().unwrap().texture as usize];
    let srgb = |v: f32| epbr::math::color::srgb_to_linear(v / 255.0);
    assert!(
        (c.texels.get(5).x - srgb(200.0)).abs() < 0.02,
        "JPEG decoded and sRGB-linearised: {}",
        c.texels.get(5)
    );
    assert!((c.texels.get(5).z - srgb(50.0)).abs() < 0.01);
    let e = &s.textures[m.emission_tex.as_ref().unwrap().texture as usize];
    assert_eq!((e.width, e.height), (2, 1));
    assert_eq!(
        e.texels.get(1),
        glam::Vec4::new(3.0, 0.5, 0.25, 1.0),
        "EXR is linear, kept as stored"
    );
}
