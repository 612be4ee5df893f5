//! Generates the bundled scenes under `scenes/` (deterministically: no RNG, no clock):
//!
//! ```text
//! cargo run --release --example make_scenes
//! ```
//!
//! * `cornell-box-glass`: the Mitsuba Cornell box + a thin ePBR glass pane (scene files).
//! * `living-room`: glTF room lit through windows by a Preetham sky (EXR) and a sun disk.
//! * `kitchen`: glTF kitchen with tiles, metals, rough glass doors, area and punctual lights.
//! * `material-spheres`: glTF grid of spheres sweeping the ePBR parameters under the sky.
//! * `daylit-room`: the light-sampling benchmark: a sun through open windows, a point light, a
//!   spot light and an emissive panel, all in one glTF (no scene file).
//! * `large-interior` (only when named, not bundled: about 30 MB): the living room with about
//!   290k triangles of clutter, for the speed benchmark (`benches/speed_table.py`).
//!
//! `--out DIR` writes the scene folders into DIR instead of `scenes/`.
//!
//! `scenes/cornell-box` belongs to the loader and is only read (its meshes are copied).
//! See docs/scenes.md.

#[path = "make_scenes/cbox.rs"]
mod cbox;
#[path = "make_scenes/daylit.rs"]
mod daylit;
#[path = "make_scenes/geom.rs"]
mod geom;
#[path = "make_scenes/gltf.rs"]
mod gltf;
#[path = "make_scenes/interior.rs"]
mod interior;
#[path = "make_scenes/kitchen.rs"]
mod kitchen;
#[path = "make_scenes/kitchen_tex.rs"]
mod kitchen_tex;
#[path = "make_scenes/living.rs"]
mod living;
#[path = "make_scenes/material.rs"]
mod material;
#[path = "make_scenes/sky.rs"]
mod sky;
#[path = "make_scenes/spheres.rs"]
mod spheres;
#[path = "make_scenes/textures.rs"]
mod textures;

use std::path::PathBuf;

fn main() {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let root = match args.iter().position(|a| a == "--out") {
        Some(i) if i + 1 < args.len() => {
            let dir = PathBuf::from(args.remove(i + 1));
            args.remove(i);
            dir
        }
        Some(_) => panic!("--out needs a folder"),
        None => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes"),
    };
    let only = args;
    let want = |s: &str| only.is_empty() || only.iter().any(|o| o == s);
    if want("cornell-box-glass") {
        cbox::write(&root);
    }
    if want("living-room") {
        living::write(&root);
    }
    if want("kitchen") {
        kitchen::write(&root);
    }
    if want("material-spheres") {
        spheres::write(&root);
    }
    if want("daylit-room") {
        daylit::write(&root);
    }
    if only.iter().any(|o| o == "large-interior") {
        std::fs::create_dir_all(&root).unwrap();
        interior::write(&root);
    }
    println!("scenes written to {}", root.display());
}
