//! The TOML scene file (`docs/scene-file.md`): models with transforms and material
//! assignments, cameras, environment, sun, extra lights, material overrides and definitions,
//! render settings.
//!
//! Semantics fixed here:
//! - Models are loaded in order and merged; each model's transform is `T * Ry * S`.
//! - `[[material]]` overrides every loaded material of that name (each key given replaces
//!   that parameter, and a given `albedo`, `roughness`/`metallic`, `transmission`, `specular`
//!   or `emission` also drops that parameter's texture, so the value is what renders); a name
//!   no model uses defines a new material (defaults of [`Material::default`]).
//! - `model.material` then assigns the material of that name to all of the model's meshes.
//! - `[[camera]]` entries come first in `Scene::cameras` (in file order); a model camera of the
//!   same name is replaced. An unnamed scene-file camera is called `main` (the first) or
//!   `cameraN`.

use super::error::LoadError;
use super::geometry;
use super::limits::MAX_SCENE_FILE_BYTES;
use super::paths::{Resolver, read_limited};
use super::{Format, format_of};
use crate::scene::environment::EnvironmentKind;
use crate::scene::{Camera, Environment, Light, Material, Scene, SceneSettings};
use glam::{Mat4, Quat, Vec3};
use serde::Deserialize;
use std::path::Path;

/// A parsed scene file (every key of `docs/scene-file.md`).
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    pub name: Option<String>,
    pub unit: Option<String>,
    pub render: Option<SceneSettings>,
    #[serde(default)]
    pub model: Vec<ModelEntry>,
    #[serde(default)]
    pub camera: Vec<CameraEntry>,
    pub environment: Option<EnvironmentEntry>,
    pub sun: Option<SunEntry>,
    #[serde(default)]
    pub light: Vec<LightEntry>,
    #[serde(default)]
    pub material: Vec<MaterialEntry>,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelEntry {
    pub path: String,
    pub translate: Option<[f32; 3]>,
    pub rotate_y_deg: Option<f32>,
    pub scale: Option<f32>,
    pub material: Option<String>,
    pub punctual_scale: Option<f32>,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraEntry {
    pub name: Option<String>,
    pub origin: [f32; 3],
    pub target: [f32; 3],
    pub up: Option<[f32; 3]>,
    pub yfov_deg: f32,
    pub width: Option<u32>,
    pub height: Option<u32>,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvironmentEntry {
    pub constant: Option<[f32; 3]>,
    pub map: Option<String>,
    pub rotation_deg: Option<f32>,
    pub scale: Option<f32>,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SunEntry {
    pub direction: [f32; 3],
    pub angular_diameter_deg: Option<f32>,
    pub radiance: [f32; 3],
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LightKind {
    Point,
    Spot,
    Directional,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LightEntry {
    #[serde(rename = "type")]
    pub kind: LightKind,
    pub position: Option<[f32; 3]>,
    pub intensity: [f32; 3],
    pub direction: Option<[f32; 3]>,
    pub inner_cone_deg: Option<f32>,
    pub outer_cone_deg: Option<f32>,
}

#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialEntry {
    pub name: String,
    pub albedo: Option<[f32; 3]>,
    pub roughness: Option<f32>,
    pub metallic: Option<f32>,
    pub transmission: Option<f32>,
    pub ior: Option<f32>,
    pub specular: Option<f32>,
    pub emission: Option<[f32; 3]>,
    pub emission_two_sided: Option<bool>,
    pub double_sided: Option<bool>,
}

/// Default sun size (degrees), the mean angular diameter of the sun seen from the earth.
pub const DEFAULT_SUN_DIAMETER_DEG: f32 = 0.53;
/// Largest image side a scene-file camera may ask for.
pub const MAX_RESOLUTION: u32 = 32768;

/// Parse and check a scene file's text (no file is touched). `file` names it in errors.
pub fn parse_scene_file(text: &str, file: &Path) -> Result<SceneFile, LoadError> {
    let sf: SceneFile = toml::from_str(text)
        .map_err(|e| LoadError::invalid(file, format!("malformed scene file: {e}")))?;
    sf.validate(file)?;
    Ok(sf)
}

/// Load a scene file from disk.
pub fn load_scene_file(file: &Path) -> Result<Scene, LoadError> {
    let bytes = read_limited(file, None, MAX_SCENE_FILE_BYTES)?;
    let text = String::from_utf8(bytes)
        .map_err(|_| LoadError::invalid(file, "a scene file must be UTF-8 text"))?;
    load_scene_file_str(&text, file)
}

/// Load a scene file whose text is `text`, as if it were the file `file` (its folder is the
/// scene root that every path is resolved in). Also the fuzzing entry point.
pub fn load_scene_file_str(text: &str, file: &Path) -> Result<Scene, LoadError> {
    let sf = parse_scene_file(text, file)?;
    build(&sf, file)
}

fn finite3(v: &[f32; 3]) -> bool {
    v.iter().all(|x| x.is_finite())
}

impl SceneFile {
    /// Check every value that the types do not (finite numbers, ranges, required pairs).
    pub fn validate(&self, file: &Path) -> Result<(), LoadError> {
        let bad = |m: String| Err(LoadError::invalid(file, m));
        if self.model.is_empty() {
            return bad("a scene file needs at least one [[model]]".into());
        }
        for (i, m) in self.model.iter().enumerate() {
            let t_ok = m.translate.as_ref().is_none_or(finite3);
            let s_ok = m.scale.is_none_or(|s| s.is_finite() && s != 0.0);
            let r_ok = m.rotate_y_deg.is_none_or(f32::is_finite);
            let p_ok = m.punctual_scale.is_none_or(|s| s.is_finite() && s >= 0.0);
            if !(t_ok && s_ok && r_ok && p_ok) {
                return bad(format!(
                    "[[model]] {} (`{}`): translate, rotate_y_deg, scale (non-zero) and punctual_scale (>= 0) must be finite",
                    i + 1,
                    m.path
                ));
            }
        }
        for (i, c) in self.camera.iter().enumerate() {
            let up = c.up.unwrap_or([0.0, 1.0, 0.0]);
            let (o, t, u) = (
                Vec3::from_array(c.origin),
                Vec3::from_array(c.target),
                Vec3::from_array(up),
            );
            if !(finite3(&c.origin) && finite3(&c.target) && finite3(&up))
                || (t - o)
                    .try_normalize()
                    .zip(u.try_normalize())
                    .is_none_or(|(f, u)| f.cross(u).length() <= 1e-6)
            {
                return bad(format!(
                    "[[camera]] {}: origin, target and up must be finite, distinct and not parallel",
                    i + 1
                ));
            }
            if !(c.yfov_deg.is_finite() && c.yfov_deg > 0.0 && c.yfov_deg < 180.0) {
                return bad(format!(
                    "[[camera]] {}: yfov_deg must be in (0, 180)",
                    i + 1
                ));
            }
            for d in [c.width, c.height].into_iter().flatten() {
                if d == 0 || d > MAX_RESOLUTION {
                    return bad(format!(
                        "[[camera]] {}: width and height must be in 1..={MAX_RESOLUTION}",
                        i + 1
                    ));
                }
            }
        }
        if let Some(r) = &self.render {
            for d in [r.width, r.height].into_iter().flatten() {
                if d == 0 || d > MAX_RESOLUTION {
                    return bad(format!(
                        "[render]: width and height must be in 1..={MAX_RESOLUTION}"
                    ));
                }
            }
        }
        if let Some(e) = &self.environment {
            if e.constant.is_some() == e.map.is_some() {
                return bad("[environment] needs exactly one of `constant` and `map`".into());
            }
            let c_ok = e
                .constant
                .as_ref()
                .is_none_or(|c| finite3(c) && c.iter().all(|x| *x >= 0.0));
            if !c_ok
                || !e.rotation_deg.is_none_or(f32::is_finite)
                || !e.scale.is_none_or(|s| s.is_finite() && s >= 0.0)
            {
                return bad(
                    "[environment]: constant (>= 0), rotation_deg and scale (>= 0) must be finite"
                        .into(),
                );
            }
        }
        if let Some(s) = &self.sun {
            let d = s.angular_diameter_deg.unwrap_or(DEFAULT_SUN_DIAMETER_DEG);
            let ok = finite3(&s.direction)
                && Vec3::from_array(s.direction).try_normalize().is_some()
                && finite3(&s.radiance)
                && s.radiance.iter().all(|x| *x >= 0.0)
                && d.is_finite()
                && d > 0.0
                && d < 180.0;
            if !ok {
                return bad("[sun]: direction must be non-zero, radiance >= 0, angular_diameter_deg in (0, 180)".into());
            }
        }
        for (i, l) in self.light.iter().enumerate() {
            let need_pos = l.kind != LightKind::Directional;
            let need_dir = l.kind != LightKind::Point;
            let pos_ok = !need_pos || l.position.as_ref().is_some_and(finite3);
            let dir_ok = !need_dir
                || l.direction
                    .as_ref()
                    .is_some_and(|d| Vec3::from_array(*d).try_normalize().is_some());
            let int_ok = finite3(&l.intensity) && l.intensity.iter().all(|x| *x >= 0.0);
            let cones_ok = [l.inner_cone_deg, l.outer_cone_deg]
                .iter()
                .flatten()
                .all(|a| a.is_finite() && *a >= 0.0 && *a <= 90.0);
            if !(pos_ok && dir_ok && int_ok && cones_ok) {
                return bad(format!(
                    "[[light]] {}: a {:?} light needs a finite{}{} and intensity >= 0 (cones in [0, 90] degrees)",
                    i + 1,
                    l.kind,
                    if need_pos { " position" } else { "" },
                    if need_dir { " non-zero direction" } else { "" }
                ));
            }
        }
        for m in &self.material {
            let unit = [m.roughness, m.metallic, m.transmission, m.specular]
                .iter()
                .flatten()
                .all(|x| (0.0..=1.0).contains(x));
            let albedo = m
                .albedo
                .is_none_or(|a| a.iter().all(|x| (0.0..=1.0).contains(x)));
            let ior = m.ior.is_none_or(|x| x.is_finite() && x >= 1.0);
            let em = m
                .emission
                .is_none_or(|e| finite3(&e) && e.iter().all(|x| *x >= 0.0));
            if !(unit && albedo && ior && em) {
                return bad(format!(
                    "[[material]] `{}`: albedo, roughness, metallic, transmission, specular must be in [0, 1], ior >= 1, emission finite and >= 0",
                    m.name
                ));
            }
        }
        Ok(())
    }
}

/// `T * Ry * S` of a model entry.
fn model_transform(m: &ModelEntry) -> Mat4 {
    let t = Vec3::from_array(m.translate.unwrap_or([0.0; 3]));
    let r = Quat::from_rotation_y(m.rotate_y_deg.unwrap_or(0.0).to_radians());
    Mat4::from_scale_rotation_translation(Vec3::splat(m.scale.unwrap_or(1.0)), r, t)
}

fn apply_entry(mat: &mut Material, e: &MaterialEntry) {
    if let Some(a) = e.albedo {
        mat.base_color = Vec3::from_array(a).extend(mat.base_color.w);
        mat.base_color_tex = None;
    }
    if let Some(r) = e.roughness {
        mat.roughness = r;
        mat.metallic_roughness_tex = None;
    }
    if let Some(m) = e.metallic {
        mat.metallic = m;
        mat.metallic_roughness_tex = None;
    }
    if let Some(t) = e.transmission {
        mat.transmission = t;
        mat.transmission_tex = None;
    }
    if let Some(i) = e.ior {
        mat.ior = i;
    }
    if let Some(s) = e.specular {
        mat.specular = s;
        mat.specular_tex = None;
    }
    if let Some(em) = e.emission {
        mat.emission = Vec3::from_array(em);
        mat.emission_tex = None;
    }
    if let Some(b) = e.emission_two_sided {
        mat.emission_two_sided = b;
    }
    if let Some(b) = e.double_sided {
        mat.double_sided = b;
    }
}

fn build(sf: &SceneFile, file: &Path) -> Result<Scene, LoadError> {
    let resolver = Resolver::for_file(file);
    let mut scene = Scene::default();
    let mut any_obj = false;
    // (first mesh, end mesh, material name) per model with `material = ...`.
    let mut assignments: Vec<(usize, usize, &str, &str)> = Vec::new();

    // Step 1: models, transformed and merged.
    for m in &sf.model {
        let path = resolver.path(&m.path)?;
        let mut sub = match format_of(&path) {
            Some(Format::Gltf) => super::gltf::load_gltf(&path, &resolver, Some(file))?,
            Some(Format::Obj) => {
                any_obj = true;
                super::obj::load_obj(&path, &resolver, Some(file))?
            }
            _ => {
                return Err(LoadError::invalid(
                    file,
                    format!(
                        "model `{}`: a model must be a .gltf, .glb or .obj file",
                        m.path
                    ),
                ));
            }
        };
        let xf = model_transform(m);
        let mut dropped = geometry::Dropped::default();
        for mesh in &mut sub.meshes {
            geometry::transform(mesh, &xf);
            dropped.add(geometry::clean(mesh));
        }
        sub.meshes.retain(|mesh| !mesh.indices.is_empty());
        if let Some(w) = dropped.warning(&format!("model `{}` after its transform", m.path)) {
            scene.warnings.push(w);
        }
        for c in &mut sub.cameras {
            if let Some(w) = super::gltf::rigid_transform(&(xf * c.world_from_camera)) {
                c.world_from_camera = w;
            }
        }
        let ps = m.punctual_scale.unwrap_or(1.0);
        for l in &mut sub.lights {
            transform_light(l, &xf, ps);
        }
        let first = scene.meshes.len();
        merge(&mut scene, sub);
        if let Some(name) = &m.material {
            assignments.push((first, scene.meshes.len(), name, &m.path));
        }
    }

    // Step 2: material overrides and definitions.
    for e in &sf.material {
        let mut found = false;
        for mat in scene.materials.iter_mut().filter(|mat| mat.name == e.name) {
            apply_entry(mat, e);
            found = true;
        }
        if !found {
            let mut mat = Material {
                name: e.name.clone(),
                ..Default::default()
            };
            apply_entry(&mut mat, e);
            scene.materials.push(mat);
        }
    }

    // Step 3: assignments.
    for (first, end, name, path) in assignments {
        let Some(i) = scene.materials.iter().position(|mat| mat.name == name) else {
            return Err(LoadError::invalid(
                file,
                format!(
                    "model `{path}`: material `{name}` is defined neither by a [[material]] nor by a model"
                ),
            ));
        };
        for mesh in &mut scene.meshes[first..end] {
            mesh.material = i as u32;
        }
    }

    // Step 4: cameras (scene-file cameras first).
    let render = sf.render.clone().unwrap_or_default();
    for (i, c) in sf.camera.iter().enumerate() {
        let name = c.name.clone().unwrap_or_else(|| {
            if i == 0 {
                "main".into()
            } else {
                format!("camera{i}")
            }
        });
        scene.cameras.retain(|old| old.name != name);
        let width = c
            .width
            .or(render.width)
            .unwrap_or(super::DEFAULT_RESOLUTION.0);
        let height = c
            .height
            .or(render.height)
            .unwrap_or(super::DEFAULT_RESOLUTION.1);
        let up = Vec3::from_array(c.up.unwrap_or([0.0, 1.0, 0.0]));
        let cam = Camera::look_at(
            &name,
            Vec3::from_array(c.origin),
            Vec3::from_array(c.target),
            up,
            c.yfov_deg.to_radians(),
            width,
            height,
        );
        scene.cameras.insert(i.min(scene.cameras.len()), cam);
    }

    // Step 5: environment, sun, extra lights.
    if let Some(e) = &sf.environment {
        let kind = match (&e.constant, &e.map) {
            (Some(c), _) => EnvironmentKind::Constant(Vec3::from_array(*c)),
            (None, Some(map)) => {
                let p = resolver.path(map)?;
                let (width, height, texels) = super::image::load_environment_exr(&p, file)?;
                EnvironmentKind::Map {
                    width,
                    height,
                    texels,
                }
            }
            (None, None) => unreachable!("validated: exactly one of constant and map"),
        };
        scene.environment = Some(Environment {
            kind,
            rotation_y: e.rotation_deg.unwrap_or(0.0).to_radians(),
            scale: e.scale.unwrap_or(1.0),
        });
    }
    if let Some(s) = &sf.sun {
        scene.lights.push(Light::Sun {
            direction: Vec3::from_array(s.direction).normalize(),
            half_angle: 0.5
                * s.angular_diameter_deg
                    .unwrap_or(DEFAULT_SUN_DIAMETER_DEG)
                    .to_radians(),
            radiance: Vec3::from_array(s.radiance),
        });
    }
    for l in &sf.light {
        let intensity = Vec3::from_array(l.intensity);
        let position = Vec3::from_array(l.position.unwrap_or([0.0; 3]));
        let direction = Vec3::from_array(l.direction.unwrap_or([0.0, -1.0, 0.0])).normalize();
        scene.lights.push(match l.kind {
            LightKind::Point => Light::Point {
                position,
                intensity,
            },
            LightKind::Directional => Light::Directional {
                direction,
                irradiance: intensity,
            },
            LightKind::Spot => {
                let outer = l.outer_cone_deg.unwrap_or(45.0).to_radians().max(1e-4);
                let inner = l.inner_cone_deg.unwrap_or(0.0).to_radians().min(outer);
                Light::Spot {
                    position,
                    direction,
                    intensity,
                    inner_cone: inner,
                    outer_cone: outer,
                }
            }
        });
    }

    // Step 6: metadata.
    scene.settings = render;
    scene.name = sf.name.clone().unwrap_or_default();
    scene.unit = sf.unit.clone().unwrap_or_else(|| {
        if any_obj {
            "scene units".into()
        } else {
            "m".into()
        }
    });
    Ok(scene)
}

/// Move a model's light by the model transform and scale its intensity.
fn transform_light(l: &mut Light, xf: &Mat4, scale: f32) {
    let dir = |d: Vec3| xf.transform_vector3(d).try_normalize().unwrap_or(d);
    match l {
        Light::Point {
            position,
            intensity,
        } => {
            *position = xf.transform_point3(*position);
            *intensity *= scale;
        }
        Light::Spot {
            position,
            direction,
            intensity,
            ..
        } => {
            *position = xf.transform_point3(*position);
            *direction = dir(*direction);
            *intensity *= scale;
        }
        Light::Directional {
            direction,
            irradiance,
        } => {
            *direction = dir(*direction);
            *irradiance *= scale;
        }
        Light::Sun { direction, .. } => *direction = dir(*direction),
    }
}

/// Append `sub` to `scene`, renumbering its materials and textures.
fn merge(scene: &mut Scene, sub: Scene) {
    let (mo, to) = (scene.materials.len() as u32, scene.textures.len() as u32);
    scene.textures.extend(sub.textures);
    for mut mat in sub.materials {
        for t in [
            &mut mat.base_color_tex,
            &mut mat.metallic_roughness_tex,
            &mut mat.transmission_tex,
            &mut mat.specular_tex,
            &mut mat.normal_tex,
            &mut mat.emission_tex,
        ]
        .into_iter()
        .flatten()
        {
            t.texture += to;
        }
        scene.materials.push(mat);
    }
    for mut mesh in sub.meshes {
        mesh.material += mo;
        scene.meshes.push(mesh);
    }
    for c in sub.cameras {
        if scene.camera_index(&c.name).is_none() {
            scene.cameras.push(c);
        }
    }
    scene.lights.extend(sub.lights);
    scene.warnings.extend(sub.warnings);
}
