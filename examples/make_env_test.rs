//! Writes tests/data/env/directions.exr: an equirectangular environment whose texels are
//! coloured by the axis their direction is closest to, under the project's convention
//! (+Y up, the image's horizontal centre looks down -Z, u grows toward +X, v = 0 at the top):
//! +X red, -X cyan, +Y green, -Y magenta, +Z blue, -Z yellow.
//! Run: `cargo run --example make_env_test`.

use epbr::imageio::Channel;
use epbr::imageio::exr::write_exr;
use epbr::scene::Environment;
use glam::Vec3;

/// The colour of each axis direction: (direction, colour).
pub const AXES: [(Vec3, Vec3); 6] = [
    (Vec3::X, Vec3::new(1.0, 0.0, 0.0)),
    (Vec3::NEG_X, Vec3::new(0.0, 1.0, 1.0)),
    (Vec3::Y, Vec3::new(0.0, 1.0, 0.0)),
    (Vec3::NEG_Y, Vec3::new(1.0, 0.0, 1.0)),
    (Vec3::Z, Vec3::new(0.0, 0.0, 1.0)),
    (Vec3::NEG_Z, Vec3::new(1.0, 1.0, 0.0)),
];

fn main() {
    let (w, h) = (128u32, 64u32);
    let env = Environment::constant(Vec3::ONE);
    let mut rgb = [Vec::new(), Vec::new(), Vec::new()];
    for y in 0..h {
        for x in 0..w {
            let d = env.uv_to_direction((x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32);
            let (_, c) = AXES
                .iter()
                .max_by(|a, b| a.0.dot(d).total_cmp(&b.0.dot(d)))
                .unwrap();
            for k in 0..3 {
                rgb[k].push(c[k]);
            }
        }
    }
    let [r, g, b] = rgb;
    let ch = vec![
        Channel::f32("R", r),
        Channel::f32("G", g),
        Channel::f32("B", b),
    ];
    let out = std::path::Path::new("tests/data/env/directions.exr");
    write_exr(out, w, h, &ch).expect("write");
    println!("wrote {}", out.display());
}
