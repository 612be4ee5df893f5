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
//!
//! `scenes/cornell-box` belongs to the loader and is only read (its meshes are copied).
//! See docs/scenes.md.

#[path = "make_scenes/cbox.rs"]
mod cbox;
#[path = "make_scenes/geom.rs"]
mod geom;
#[path = "make_scenes/gltf.rs"]
mod gltf;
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
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let only: Vec<String> = std::env::args().skip(1).collect();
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
    println!("scenes written to {}", root.display());
}
