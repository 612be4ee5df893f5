//! The TOML scene file of docs/scene-file.md.

mod loader_common;

use epbr::loader::{LoadError, load_scene};
use epbr::scene::Light;
use epbr::scene::environment::EnvironmentKind;
use glam::{Vec3, Vec4};
use loader_common::{Gltf, exr, scratch};
use serde_json::json;
use std::path::Path;

fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).length() < 1e-4
}

/// A folder with `tri.gltf` (one triangle, material "paint", a camera "main" and a point
/// light) and `quad.obj`.
fn models(dir: &Path) {
    let mut g = Gltf::new();
    g.extension("KHR_lights_punctual", false);
    let mat = g.material(
        json!({"name": "paint", "pbrMetallicRoughness": {"baseColorFactor": [0.2, 0.4, 0.6, 1.0]}}),
    );
    let mesh = g.triangle(Some(mat));
    g.node(json!({"mesh": mesh}), true);
    let cam = g.camera(
        json!({"name": "main", "type": "perspective", "perspective": {"yfov": 0.3, "znear": 0.1}}),
    );
    g.node(json!({"camera": cam, "translation": [0.0, 0.0, 9.0]}), true);
    g.json["extensions"] =
        json!({"KHR_lights_punctual": {"lights": [{"type": "point", "intensity": 683.0}]}});
    g.node(json!({"translation": [1.0, 0.0, 0.0], "extensions": {"KHR_lights_punctual": {"light": 0}}}), true);
    g.write(dir, "tri");
    std::fs::write(
        dir.join("quad.obj"),
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n",
    )
    .unwrap();
}

const SCENE: &str = r#"
name = "test-room"
unit = "cm"

[render]
spp = 16
max_depth = 12
seed = 7
width = 320
height = 240

[[model]]
path = "tri.gltf"
translate = [1.0, 2.0, 3.0]
rotate_y_deg = 90.0
scale = 2.0
punctual_scale = 3.0

[[model]]
path = "quad.obj"
material = "lamp"

[[camera]]
name = "main"
origin = [0.0, 1.0, 5.0]
target = [0.0, 1.0, 0.0]
yfov_deg = 60.0

[[camera]]
name = "side"
origin = [5.0, 0.0, 0.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
yfov_deg = 30.0
width = 100
height = 50

[sun]
direction = [0.0, 2.0, 0.0]
angular_diameter_deg = 0.6
radiance = [1.0e4, 2.0e4, 3.0e4]

[[light]]
type = "spot"
position = [0.0, 3.0, 0.0]
intensity = [5.0, 5.0, 5.0]
direction = [0.0, -2.0, 0.0]
inner_cone_deg = 10.0
outer_cone_deg = 20.0

[[light]]
type = "directional"
intensity = [1.0, 2.0, 3.0]
direction = [1.0, 0.0, 0.0]

[[material]]
name = "paint"
roughness = 0.25
specular = 0.0

[[material]]
name = "lamp"
albedo = [0.1, 0.2, 0.3]
emission = [4.0, 5.0, 6.0]
emission_two_sided = true
double_sided = false

[environment]
constant = [0.1, 0.2, 0.3]
scale = 2.0
"#;

#[test]
fn every_section() {
    let dir = scratch("scene-file");
    models(&dir);
    std::fs::write(dir.join("scene.toml"), SCENE).unwrap();
    let s = load_scene(&dir).unwrap();
    assert_eq!((s.name.as_str(), s.unit.as_str()), ("test-room", "cm"));
    assert_eq!(
        (s.settings.spp, s.settings.max_depth, s.settings.seed),
        (Some(16), Some(12), Some(7))
    );

    // Model transform T * Ry(90) * S(2): (1,0,0) -> (0,0,-2) + (1,2,3).
    let tri = &s.meshes[0];
    assert!(
        close(tri.positions[1], Vec3::new(1.0, 2.0, 1.0)),
        "{}",
        tri.positions[1]
    );
    // Overrides keep what they do not name.
    let paint = &s.materials[tri.material as usize];
    assert_eq!(paint.name, "paint");
    assert_eq!((paint.roughness, paint.specular), (0.25, 0.0));
    assert_eq!(paint.base_color, Vec4::new(0.2, 0.4, 0.6, 1.0));
    // A definition assigned to a model.
    let lamp = &s.materials[s.meshes[1].material as usize];
    assert_eq!(lamp.name, "lamp");
    assert_eq!(lamp.emission, Vec3::new(4.0, 5.0, 6.0));
    assert!(lamp.emission_two_sided && !lamp.double_sided);

    // Cameras: the file's first, the glTF "main" replaced.
    assert_eq!(s.cameras.len(), 2);
    let main = &s.cameras[0];
    assert_eq!(main.name, "main");
    assert!(close(main.origin(), Vec3::new(0.0, 1.0, 5.0)));
    assert!((main.yfov - 60f32.to_radians()).abs() < 1e-6);
    assert_eq!(
        (main.width, main.height),
        (320, 240),
        "resolution from [render]"
    );
    assert_eq!((s.cameras[1].width, s.cameras[1].height), (100, 50));

    // Lights: the model's point light moved and scaled, then sun, spot, directional.
    let Light::Point {
        position,
        intensity,
    } = s.lights[0]
    else {
        panic!("{:?}", s.lights)
    };
    assert!(close(position, Vec3::new(1.0, 2.0, 1.0)));
    assert!(close(intensity, Vec3::splat(3.0)));
    let Light::Sun {
        direction,
        half_angle,
        radiance,
    } = s.lights[1]
    else {
        panic!()
    };
    assert!(close(direction, Vec3::Y));
    assert!((half_angle - 0.3f32.to_radians()).abs() < 1e-7);
    assert_eq!(radiance, Vec3::new(1.0e4, 2.0e4, 3.0e4));
    let Light::Spot {
        direction,
        inner_cone,
        outer_cone,
        ..
    } = s.lights[2]
    else {
        panic!()
    };
    assert!(close(direction, Vec3::NEG_Y));
    assert!(
        (inner_cone - 10f32.to_radians()).abs() < 1e-6
            && (outer_cone - 20f32.to_radians()).abs() < 1e-6
    );
    let Light::Directional {
        direction,
        irradiance,
    } = s.lights[3]
    else {
        panic!()
    };
    assert!(close(direction, Vec3::X) && irradiance == Vec3::new(1.0, 2.0, 3.0));

    let env = s.environment.as_ref().unwrap();
    assert!(matches!(env.kind, EnvironmentKind::Constant(c) if c == Vec3::new(0.1, 0.2, 0.3)));
    assert!(close(env.radiance(Vec3::Y), Vec3::new(0.2, 0.4, 0.6)));
}

#[test]
fn environment_map_from_exr() {
    let dir = scratch("scene-env");
    models(&dir);
    // 8x4 map: red in the centre column (looking down -Z), blue elsewhere; top row brighter.
    exr(&dir.join("sky.exr"), 8, 4, |x, y| {
        if x == 4 {
            [1.0, 0.0, 0.0]
        } else {
            [0.0, 0.0, 1.0 + (y == 0) as u8 as f32]
        }
    });
    let toml = "[[model]]\npath = \"quad.obj\"\n[environment]\nmap = \"sky.exr\"\nrotation_deg = 90.0\nscale = 0.5\n";
    std::fs::write(dir.join("env.toml"), toml).unwrap();
    let s = load_scene(&dir.join("env.toml")).unwrap();
    let env = s.environment.as_ref().unwrap();
    let EnvironmentKind::Map {
        width,
        height,
        texels,
    } = &env.kind
    else {
        panic!()
    };
    assert_eq!((*width, *height), (8, 4));
    assert_eq!(texels[4], Vec3::new(1.0, 0.0, 0.0));
    assert_eq!(texels[0], Vec3::new(0.0, 0.0, 2.0));
    assert!((env.rotation_y - std::f32::consts::FRAC_PI_2).abs() < 1e-6);
    assert_eq!(env.scale, 0.5);
    assert_eq!(s.unit, "scene units");
    // The default camera was made (none in the file, none in the OBJ).
    assert_eq!(s.cameras[0].name, "default");
}

#[test]
fn bad_scene_files_are_refused_with_the_file_named() {
    let dir = scratch("scene-bad");
    models(&dir);
    let cases = [
        (
            "unknown key",
            "[[model]]\npath = \"quad.obj\"\ncolour = 1\n",
        ),
        ("no model", "name = \"x\"\n"),
        (
            "both env kinds",
            "[[model]]\npath = \"quad.obj\"\n[environment]\nconstant = [1.0, 1.0, 1.0]\nmap = \"sky.exr\"\n",
        ),
        (
            "bad fov",
            "[[model]]\npath = \"quad.obj\"\n[[camera]]\norigin = [0.0, 0.0, 1.0]\ntarget = [0.0, 0.0, 0.0]\nyfov_deg = 200.0\n",
        ),
        (
            "undefined material",
            "[[model]]\npath = \"quad.obj\"\nmaterial = \"nothing\"\n",
        ),
        (
            "zero scale",
            "[[model]]\npath = \"quad.obj\"\nscale = 0.0\n",
        ),
        (
            "albedo range",
            "[[model]]\npath = \"quad.obj\"\n[[material]]\nname = \"m\"\nalbedo = [2.0, 0.0, 0.0]\n",
        ),
        ("malformed toml", "[[model]\npath = \n"),
        ("nested scene", "[[model]]\npath = \"other.toml\"\n"),
    ];
    for (what, text) in cases {
        std::fs::write(dir.join("bad.toml"), text).unwrap();
        let err = load_scene(&dir.join("bad.toml")).unwrap_err();
        assert!(matches!(err, LoadError::Invalid { .. }), "{what}: {err}");
        assert!(err.to_string().contains("bad.toml"), "{what}: {err}");
    }
    for (what, text) in [
        ("escape", "[[model]]\npath = \"../x/quad.obj\"\n"),
        ("absolute", "[[model]]\npath = \"/etc/passwd.obj\"\n"),
    ] {
        std::fs::write(dir.join("bad.toml"), text).unwrap();
        let err = load_scene(&dir.join("bad.toml")).unwrap_err();
        assert!(matches!(err, LoadError::UnsafePath { .. }), "{what}: {err}");
    }
    std::fs::write(dir.join("bad.toml"), "[[model]]\npath = \"missing.gltf\"\n").unwrap();
    let err = load_scene(&dir.join("bad.toml")).unwrap_err();
    assert!(
        matches!(&err, LoadError::NotFound { path, referenced_by: Some(r) } if path.ends_with("missing.gltf") && r.ends_with("bad.toml")),
        "{err}"
    );
}
