//! Smoke tests of the bundled scenes (`scenes/*`, made by `examples/make_scenes.rs`):
//! every glTF file parses and resolves its buffers and images, and every scene folder (and
//! every extra scene file in it) renders a few samples per pixel with every camera, without a
//! NaN or infinity and not all black.

use std::path::{Path, PathBuf};
use std::process::Command;

fn scenes_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes")
}

fn scene_folders() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(scenes_dir())
        .expect("scenes/ exists")
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_dir())
        .collect();
    v.sort();
    v
}

fn files_with_ext(dir: &Path, ext: &str, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            files_with_ext(&p, ext, out);
        } else if p.extension().is_some_and(|x| x == ext) {
            out.push(p);
        }
    }
    out.sort();
}

#[test]
fn there_are_at_least_five_scene_folders() {
    let f = scene_folders();
    assert!(f.len() >= 5, "{f:?}");
    for d in ["cornell-box", "cornell-box-glass", "living-room", "kitchen"] {
        assert!(scenes_dir().join(d).is_dir(), "missing scenes/{d}");
    }
}

#[test]
fn scenes_are_small() {
    let mut files = vec![];
    for ext in ["gltf", "bin", "png", "jpg", "exr", "obj", "toml", "glb"] {
        files_with_ext(&scenes_dir(), ext, &mut files);
    }
    let total: u64 = files
        .iter()
        .map(|p| std::fs::metadata(p).unwrap().len())
        .sum();
    assert!(total < 20 << 20, "scenes/ holds {total} bytes");
}

#[test]
fn gltf_files_parse_and_resolve() {
    let mut files = vec![];
    files_with_ext(&scenes_dir(), "gltf", &mut files);
    files_with_ext(&scenes_dir(), "glb", &mut files);
    assert!(files.len() >= 3, "{files:?}");
    for f in &files {
        let g = gltf::Gltf::open(f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        assert_eq!(g.document.as_json().asset.version, "2.0");
        // Every extension a material or node uses is declared in extensionsUsed.
        let used: Vec<&str> = g.document.extensions_used().collect();
        let text = std::fs::read_to_string(f).unwrap();
        for ext in [
            "KHR_materials_transmission",
            "KHR_materials_ior",
            "KHR_materials_specular",
            "KHR_materials_emissive_strength",
            "KHR_texture_transform",
            "KHR_lights_punctual",
        ] {
            if text.contains(&format!("\"{ext}\": {{")) {
                assert!(
                    used.contains(&ext),
                    "{}: {ext} not in extensionsUsed",
                    f.display()
                );
            }
        }
        for mesh in g.document.meshes() {
            for p in mesh.primitives() {
                let pos = p.get(&gltf::Semantic::Positions).expect("POSITION");
                assert!(
                    pos.min().is_some() && pos.max().is_some(),
                    "POSITION without min/max"
                );
            }
        }
        assert!(
            g.document.cameras().count() >= 1,
            "{}: no camera",
            f.display()
        );
        let (_doc, buffers, images) =
            gltf::import(f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        assert_eq!(buffers.len(), 1);
        assert_eq!(images.len(), g.document.images().count());
    }
}

/// All samples of every channel of an EXR file.
fn exr_values(p: &Path) -> Vec<f32> {
    let img = exr::prelude::read_all_flat_layers_from_file(p)
        .unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    let mut v = vec![];
    for layer in &img.layer_data {
        for ch in &layer.channel_data.list {
            v.extend(ch.sample_data.values_as_f32());
        }
    }
    v
}

fn render_smoke(scene: &Path, tag: &str) {
    let out = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("scenes_smoke")
        .join(tag);
    let _ = std::fs::remove_dir_all(&out);
    let status = Command::new(env!("CARGO_BIN_EXE_epbr"))
        .arg("render")
        .arg(scene)
        .args([
            "--spp",
            "2",
            "--width",
            "64",
            "--height",
            "48",
            "--max-depth",
            "4",
            "--camera",
            "all",
            "--quiet",
        ])
        .arg("--out")
        .arg(&out)
        .status()
        .expect("run epbr");
    assert!(
        status.success(),
        "{}: epbr render failed ({status})",
        scene.display()
    );
    let mut beauties = vec![];
    files_with_ext(&out, "exr", &mut beauties);
    beauties.retain(|p| p.file_name().is_some_and(|n| n == "beauty.exr"));
    assert!(
        !beauties.is_empty(),
        "{}: no beauty.exr under {}",
        scene.display(),
        out.display()
    );
    for b in &beauties {
        let v = exr_values(b);
        assert!(!v.is_empty());
        assert!(
            v.iter().all(|x| x.is_finite()),
            "{}: non-finite values",
            b.display()
        );
        let mean = v.iter().map(|x| *x as f64).sum::<f64>() / v.len() as f64;
        assert!(mean > 1e-4, "{}: all black (mean {mean})", b.display());
    }
}

#[test]
fn every_scene_renders() {
    for dir in scene_folders() {
        let name = dir.file_name().unwrap().to_string_lossy().to_string();
        render_smoke(&dir, &name);
        // Extra scene files next to scene.toml (e.g. cornell-box-glass/scene-rough.toml).
        for e in std::fs::read_dir(&dir).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "toml")
                && p.file_name().is_some_and(|n| n != "scene.toml")
            {
                let stem = p.file_stem().unwrap().to_string_lossy().to_string();
                render_smoke(&p, &format!("{name}-{stem}"));
            }
        }
    }
}
