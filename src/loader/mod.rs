//! Scene loading: glTF 2.0 (`.gltf`/`.glb`), OBJ + MTL, the TOML scene file
//! (`docs/scene-file.md`) and Mitsuba 3 XML (`docs/mitsuba.md`) into a [`Scene`], with
//! textures and environment maps decoded to linear floats.
//!
//! Entry point: [`load_scene`] takes what a command calls a SCENE — a `.gltf`/`.glb`/`.obj`
//! file, a scene file (`*.toml`), or a folder holding `scene.toml` (or a single glTF file).
//! The conventions every format follows (units, light units, emission sides, double-sidedness,
//! alpha, the MTL mapping) are written down in `docs/conventions.md`.
//!
//! Safety: no input may panic the loader or make it allocate without bound. References may
//! not leave the scene's folder ([`paths`]); sizes are checked against [`limits`] before
//! allocation; every glTF accessor is bounds-checked by our own reader. Problems that leave a
//! usable scene (a degenerate triangle, an ignored extension) become `Scene::warnings`;
//! anything else is a [`LoadError`] naming the file.
//!
//! This module builds `crate::scene` values and uses `crate::math`; nothing else in the crate
//! depends on its internals.

pub mod env_arg;
pub mod error;
pub mod geometry;
pub mod gltf;
pub mod image;
pub mod limits;
pub mod mitsuba;
pub mod obj;
pub mod paths;
pub mod scene_file;

pub use error::LoadError;
pub use gltf::load_gltf_from_slice;
pub use scene_file::{SceneFile, load_scene_file_str, parse_scene_file};

use crate::scene::{Camera, Scene};
use glam::Vec3;
use paths::Resolver;
use std::path::Path;

/// Resolution of the camera the loader makes for a scene that has none.
pub const DEFAULT_RESOLUTION: (u32, u32) = (1280, 720);

/// The kinds of file a scene can be.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Gltf,
    Obj,
    SceneFile,
    /// Mitsuba 3 XML (`docs/mitsuba.md`).
    Mitsuba,
}

/// The format of `path`, told by its extension (case-insensitive).
pub fn format_of(path: &Path) -> Option<Format> {
    let ext = path.extension()?.to_str()?.to_ascii_lowercase();
    match ext.as_str() {
        "gltf" | "glb" => Some(Format::Gltf),
        "obj" => Some(Format::Obj),
        "toml" => Some(Format::SceneFile),
        "xml" => Some(Format::Mitsuba),
        _ => None,
    }
}

/// Load a scene: a `.gltf`/`.glb`/`.obj` file, a scene file, or a folder holding
/// `scene.toml` or exactly one glTF file. The result has at least one triangle and one camera
/// (a camera framing the scene's bounds is made, with a warning, when it has none).
pub fn load_scene(path: &Path) -> Result<Scene, LoadError> {
    let meta = std::fs::metadata(path).map_err(|e| LoadError::io(path, None, e))?;
    let (file, folder_name) = if meta.is_dir() {
        (
            scene_in_folder(path)?,
            path.canonicalize()
                .ok()
                .and_then(|p| p.file_name().map(|s| s.to_string_lossy().into_owned())),
        )
    } else {
        (path.to_path_buf(), None)
    };
    let mut scene = load_file(&file)?;
    if scene.name.is_empty() {
        scene.name = folder_name
            .or_else(|| file.file_stem().map(|s| s.to_string_lossy().into_owned()))
            .unwrap_or_else(|| "scene".into());
    }
    finish(scene, &file)
}

/// The scene file inside a folder: `scene.toml`, else its only `.gltf`/`.glb`.
fn scene_in_folder(dir: &Path) -> Result<std::path::PathBuf, LoadError> {
    let toml = dir.join("scene.toml");
    if toml.is_file() {
        return Ok(toml);
    }
    let mut found = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(|e| LoadError::io(dir, None, e))? {
        let p = entry.map_err(|e| LoadError::io(dir, None, e))?.path();
        if p.is_file() && format_of(&p) == Some(Format::Gltf) {
            found.push(p);
        }
    }
    match found.len() {
        1 => Ok(found.remove(0)),
        0 => Err(LoadError::UnknownFormat {
            path: dir.to_path_buf(),
        }),
        n => Err(LoadError::invalid(
            dir,
            format!("the folder holds {n} glTF files and no scene.toml; name one"),
        )),
    }
}

fn load_file(file: &Path) -> Result<Scene, LoadError> {
    let resolver = Resolver::for_file(file);
    match format_of(file) {
        Some(Format::Gltf) => gltf::load_gltf(file, &resolver, None),
        Some(Format::Obj) => obj::load_obj(file, &resolver, None),
        Some(Format::SceneFile) => scene_file::load_scene_file(file),
        Some(Format::Mitsuba) => mitsuba::load_mitsuba(file),
        None => Err(LoadError::UnknownFormat {
            path: file.to_path_buf(),
        }),
    }
}

/// Final checks shared by every format: something to render, and a camera.
fn finish(mut scene: Scene, file: &Path) -> Result<Scene, LoadError> {
    if scene.triangle_count() == 0 {
        let reason = if scene.meshes.is_empty() && scene.warnings.is_empty() {
            "the scene has no triangles".to_string()
        } else {
            "no triangle with a finite, non-zero area is left (see the warnings)".to_string()
        };
        return Err(LoadError::Empty {
            file: file.to_path_buf(),
            reason,
        });
    }
    if scene.cameras.is_empty() {
        let (w, h) = (
            scene.settings.width.unwrap_or(DEFAULT_RESOLUTION.0),
            scene.settings.height.unwrap_or(DEFAULT_RESOLUTION.1),
        );
        scene.cameras.push(framing_camera(&scene, w, h));
        scene.warnings.push(format!(
            "{}: no camera; made `default`, looking down -Z at the whole scene",
            file.display()
        ));
    }
    if !env_arg::has_light(&scene) {
        scene.warnings.push(env_arg::no_light_warning(file));
    }
    Ok(scene)
}

/// A camera looking down -Z at the bounding sphere of all triangles.
pub fn framing_camera(scene: &Scene, width: u32, height: u32) -> Camera {
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for m in &scene.meshes {
        for p in &m.positions {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
    }
    let centre = 0.5 * (lo + hi);
    let radius = (0.5 * (hi - lo).length()).max(1e-3);
    let yfov = 40f32.to_radians();
    let aspect = width as f32 / height.max(1) as f32;
    let half = (0.5 * yfov).tan().min((0.5 * yfov).tan() * aspect);
    let distance = radius / half.atan().sin();
    let origin = centre + Vec3::Z * distance;
    Camera::look_at("default", origin, centre, Vec3::Y, yfov, width, height)
}
