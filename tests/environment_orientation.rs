//! The equirectangular convention end to end (scene file -> EXR loader -> environment
//! lookup -> camera): a camera looking along each axis sees the colour tests/data/env/
//! directions.exr gives that axis (see its README).

use epbr::accel::Backend;
use epbr::render::camera::RayGen;
use epbr::render::film::Film;
use epbr::render::world::World;
use epbr::render::{RenderSettings, render_pass};

#[test]
fn cameras_along_each_axis_see_its_colour() {
    let dir = std::env::temp_dir().join(format!("epbr_env_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy("tests/data/env/directions.exr", dir.join("directions.exr")).unwrap();
    // A scene needs geometry: one small triangle far below, out of every camera's view.
    std::fs::write(
        dir.join("speck.obj"),
        "v 0 -100 0\nv 1 -100 0\nv 0 -100 1\nf 1 2 3\n",
    )
    .unwrap();
    let views = [
        ("px", [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]),
        ("nx", [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 1.0, 1.0]),
        ("pz", [0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]),
        ("nz", [0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]),
        ("py", [0.0, 1.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]),
    ];
    let mut toml = String::from(
        "[[model]]\npath = \"speck.obj\"\n\n[environment]\nmap = \"directions.exr\"\n",
    );
    for (name, t, up, _) in &views {
        toml += &format!(
            "\n[[camera]]\nname = \"{name}\"\norigin = [0.0, 0.0, 0.0]\ntarget = [{}, {}, {}]\nup = [{}, {}, {}]\nyfov_deg = 10.0\n",
            t[0], t[1], t[2], up[0], up[1], up[2]
        );
    }
    std::fs::write(dir.join("scene.toml"), toml).unwrap();
    let scene = epbr::loader::load_scene(&dir).expect("scene loads");
    let world = World::new(&scene, Backend::default());
    let s = RenderSettings {
        spp: 4,
        width: 5,
        height: 5,
        max_depth: 2,
        want_x: false,
        ..Default::default()
    };
    for (name, _, _, colour) in views {
        let cam = &scene.cameras[scene.camera_index(name).unwrap()];
        let mut film = Film::new(5, 5);
        render_pass(
            &world,
            &RayGen::new(cam, 5, 5),
            &s,
            &mut film,
            0,
            s.spp,
            &|_| {},
        );
        let m = film.pixels[12].mean();
        for c in 0..3 {
            assert!(
                (m[c] - colour[c]).abs() < 1e-4,
                "camera {name}: centre pixel {m:?}, expected {colour:?}"
            );
        }
    }
    // Rotation: turning the map by +90 degrees about +Y brings what was at +X to -Z... check
    // with the lookup directly (counter-clockwise seen from above maps +X to -Z).
    let mut env = scene.environment.clone().unwrap();
    env.rotation_y = std::f32::consts::FRAC_PI_2;
    let seen = env.radiance(glam::Vec3::NEG_Z);
    assert!(
        (seen - glam::Vec3::new(1.0, 0.0, 0.0)).length() < 1e-4,
        "rotated map at -Z: {seen}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
