//! The scene as the renderer sees it: world-space triangle meshes, materials with their
//! textures, cameras, lights and the environment. Loaders (`crate::loader`) build it; the
//! integrator reads it through `crate::render`. This module knows no file format.
//!
//! Conventions (see ARCHITECTURE.md and docs/conventions.md):
//! - Positions are in scene units (metres for glTF), right-handed, +Y up.
//! - Triangles are counter-clockwise around their geometric (front-face) normal.
//! - Colours are linear Rec.709 RGB; texture lookups return linear floats (8-bit textures
//!   keep their bytes and decode them through a table at lookup, `texels`).

pub mod camera;
pub mod environment;
pub mod light;
pub mod material;
pub mod texels;
pub mod texture;

pub use camera::Camera;
pub use environment::Environment;
pub use light::Light;
pub use material::{AlphaMode, Material, TexRef};
pub use texture::{Texture, WrapMode};

use glam::{Vec2, Vec3, Vec4};

/// A triangle mesh already transformed into world space.
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    pub name: String,
    /// Index into `Scene::materials`.
    pub material: u32,
    pub positions: Vec<Vec3>,
    /// Per-vertex shading normals (unit length), or empty for flat shading.
    pub normals: Vec<Vec3>,
    /// Per-vertex texture coordinates (set 0), or empty.
    pub uvs: Vec<Vec2>,
    /// Second texture-coordinate set (glTF TEXCOORD_1), or empty.
    pub uvs1: Vec<Vec2>,
    /// Per-vertex tangents, xyz unit and w = handedness (glTF convention), or empty.
    pub tangents: Vec<Vec4>,
    pub indices: Vec<[u32; 3]>,
}

/// Render settings a scene may carry (all optional; the command line overrides them).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneSettings {
    pub spp: Option<u32>,
    pub max_depth: Option<u32>,
    pub seed: Option<u32>,
    pub width: Option<u32>,
    pub height: Option<u32>,
}

#[derive(Clone, Debug, Default)]
pub struct Scene {
    /// Short name (the scene folder or file stem), used for the default output folder.
    pub name: String,
    /// What one scene unit is ("m" for glTF, "scene units" for OBJ unless the scene file says).
    pub unit: String,
    pub meshes: Vec<Mesh>,
    pub materials: Vec<Material>,
    pub textures: Vec<Texture>,
    pub cameras: Vec<Camera>,
    pub lights: Vec<Light>,
    pub environment: Option<Environment>,
    pub settings: SceneSettings,
    /// Non-fatal problems found while loading (also printed by the binary).
    pub warnings: Vec<String>,
}

impl Scene {
    pub fn triangle_count(&self) -> usize {
        self.meshes.iter().map(|m| m.indices.len()).sum()
    }

    /// Index of the camera with this name.
    pub fn camera_index(&self, name: &str) -> Option<usize> {
        self.cameras.iter().position(|c| c.name == name)
    }
}
