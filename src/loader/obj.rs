//! Wavefront OBJ + MTL (through `tobj`) into a [`Scene`].
//!
//! Polygons are triangulated (fans), points and lines ignored. OBJ's texture origin is the
//! bottom-left, so v is flipped to glTF's top-left convention at load. Faces are double-sided.
//! An object without `usemtl` (or an OBJ without MTL) gets the material `default`: albedo 0.8,
//! pure Lambert.
//!
//! MTL mapping (docs/conventions.md):
//!
//! | MTL | ePBR |
//! |---|---|
//! | `Kd` (x `map_Kd`, sRGB) | a (default 0.8) |
//! | `Pr`, else `Ns` | r = `Pr`, else r = (2 / (Ns + 2))^(1/4) (Walter et al. 2007: Phong exponent -> Beckmann/GGX alpha = sqrt(2/(Ns+2)), and alpha = r^2); no `Ns` -> 1 |
//! | `Pm` | m (default 0) |
//! | `Ni` | eta (default 1.5; values below 1 ignored) |
//! | `Ke` (x `map_Ke`, sRGB) | emission (radiance, front face only) |
//! | `Tf`, `illum` 4/6/7 | t = mean(Tf) if `Tf` is given, else 1 for illum 4, 6, 7 |
//! | `d`, `Tr` (= 1 - d) | coverage alpha: d < 1 -> stochastic coverage (BLEND); `map_d` equal to `map_Kd` -> cut-out at 0.5 |
//! | `Ks` (not all zero) or any PBR key (`Pr`, `Pm`, `Ps`, `Pc`, `Pcr`, `map_Pr`, `map_Pm`) | k_s = 1; otherwise k_s = 0 (pure Lambert) |
//! | `norm`, `map_Bump` / `bump` (`-bm` scale) | tangent-space normal map |

use super::error::LoadError;
use super::geometry::{self, Dropped};
use super::image::{ColorSpace, load_texture_file};
use super::limits::MAX_FILE_BYTES;
use super::paths::{Resolver, read_limited};
use crate::scene::texture::Filter;
use crate::scene::{AlphaMode, Material, Mesh, Scene, TexRef, WrapMode};
use glam::{Vec2, Vec3, Vec4};
use std::cell::RefCell;
use std::collections::HashMap;
use std::io::Cursor;
use std::path::{Path, PathBuf};

/// Load an `.obj` file (and its MTL libraries); references resolve inside `resolver.root`.
pub fn load_obj(
    path: &Path,
    resolver: &Resolver,
    referenced_by: Option<&Path>,
) -> Result<Scene, LoadError> {
    let bytes = read_limited(path, referenced_by, MAX_FILE_BYTES)?;
    let resolver = resolver.child(path);
    let mut scene = Scene {
        unit: "scene units".into(),
        ..Default::default()
    };

    // Step 1: geometry, with MTL libraries read through our own path rules.
    let mtl_error: RefCell<Option<LoadError>> = RefCell::new(None);
    let mtl_files: RefCell<Vec<PathBuf>> = RefCell::new(Vec::new());
    let opts = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let loader = |p: &Path| -> tobj::MTLLoadResult {
        let fail = |e: LoadError| {
            mtl_error.borrow_mut().get_or_insert(e);
            Err(tobj::LoadError::OpenFileFailed)
        };
        let full = match resolver.path(&p.to_string_lossy()) {
            Ok(f) => f,
            Err(e) => return fail(e),
        };
        let data = match read_limited(&full, Some(path), MAX_FILE_BYTES) {
            Ok(d) => d,
            Err(e) => return fail(e),
        };
        mtl_files.borrow_mut().push(full.clone());
        tobj::load_mtl_buf(&mut Cursor::new(data)).inspect_err(|e| {
            mtl_error
                .borrow_mut()
                .get_or_insert(LoadError::invalid(&full, format!("malformed MTL: {e}")));
        })
    };
    let (models, materials) = tobj::load_obj_buf(&mut Cursor::new(&bytes), &opts, loader)
        .map_err(|e| LoadError::invalid(path, format!("malformed OBJ: {e}")))?;
    if let Some(e) = mtl_error.into_inner() {
        return Err(e);
    }
    let materials = materials.unwrap_or_default();

    // Step 2: materials (textures resolve relative to the MTL file that names them).
    let mtl_resolver = match mtl_files.into_inner().first() {
        Some(f) => resolver.child(f),
        None => resolver.clone(),
    };
    let mut textures: HashMap<(PathBuf, ColorSpace), u32> = HashMap::new();
    for m in &materials {
        let mat = convert_material(m, &mtl_resolver, &mut scene, &mut textures)?;
        scene.materials.push(mat);
    }

    // Step 3: meshes.
    let mut dropped = Dropped::default();
    let mut default_material = None;
    for model in models {
        let mut mesh = convert_mesh(&model);
        mesh.material = match model.mesh.material_id.filter(|&i| i < materials.len()) {
            Some(i) => i as u32,
            None => *default_material.get_or_insert_with(|| {
                scene.materials.push(default_material_obj());
                scene.materials.len() as u32 - 1
            }),
        };
        dropped.add(geometry::clean(&mut mesh));
        if mesh.indices.is_empty() {
            continue;
        }
        if let Some(nt) = scene.materials[mesh.material as usize].normal_tex.clone()
            && !geometry::generate_tangents(&mut mesh, nt.texcoord)
        {
            scene.warnings.push(format!(
                "{}: object `{}` has a normal map but no UVs",
                path.display(),
                mesh.name
            ));
        }
        scene.meshes.push(mesh);
    }
    if let Some(w) = dropped.warning(&path.display().to_string()) {
        scene.warnings.push(w);
    }
    Ok(scene)
}

/// The material of faces that name none: 0.8 grey, pure Lambert, double-sided.
pub fn default_material_obj() -> Material {
    Material {
        name: "default".into(),
        base_color: Vec4::new(0.8, 0.8, 0.8, 1.0),
        specular: 0.0,
        ..Default::default()
    }
}

fn convert_mesh(model: &tobj::Model) -> Mesh {
    let m = &model.mesh;
    let positions: Vec<Vec3> = m
        .positions
        .chunks_exact(3)
        .map(|c| Vec3::new(c[0], c[1], c[2]))
        .collect();
    let normals: Vec<Vec3> = m
        .normals
        .chunks_exact(3)
        .map(|c| Vec3::new(c[0], c[1], c[2]))
        .collect();
    // OBJ's v axis points up from the bottom row; ours points down from the top row.
    let uvs: Vec<Vec2> = m
        .texcoords
        .chunks_exact(2)
        .map(|c| Vec2::new(c[0], 1.0 - c[1]))
        .collect();
    let indices = m
        .indices
        .chunks_exact(3)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    Mesh {
        name: model.name.clone(),
        material: 0,
        positions,
        normals,
        uvs,
        indices,
        ..Default::default()
    }
}

/// The file name of an MTL map statement, without its options (`-bm 0.5 normal.png`).
fn map_file(s: &str) -> (&str, Option<f32>) {
    let s = s.trim();
    if !s.starts_with('-') {
        return (s, None);
    }
    let words: Vec<&str> = s.split_whitespace().collect();
    let mut bm = None;
    for w in words.windows(2) {
        if w[0] == "-bm" {
            bm = w[1].parse().ok();
        }
    }
    (words.last().copied().unwrap_or(""), bm)
}

fn texture(
    name: &str,
    space: ColorSpace,
    resolver: &Resolver,
    scene: &mut Scene,
    cache: &mut HashMap<(PathBuf, ColorSpace), u32>,
) -> Result<TexRef, LoadError> {
    let file = resolver.path(map_file(name).0)?;
    if let Some(&i) = cache.get(&(file.clone(), space)) {
        return Ok(TexRef::new(i));
    }
    let t = load_texture_file(
        &file,
        Some(&resolver.file),
        space,
        (WrapMode::Repeat, WrapMode::Repeat),
        Filter::Bilinear,
    )?;
    let i = scene.textures.len() as u32;
    scene.textures.push(t);
    cache.insert((file, space), i);
    Ok(TexRef::new(i))
}

fn parse3(s: &str) -> Option<Vec3> {
    let v: Vec<f32> = s
        .split_whitespace()
        .map(|w| w.parse().ok())
        .collect::<Option<_>>()?;
    match v.len() {
        1 => Some(Vec3::splat(v[0])),
        3.. => Some(Vec3::new(v[0], v[1], v[2])),
        _ => None,
    }
}

fn finite_or(x: f32, d: f32) -> f32 {
    if x.is_finite() { x } else { d }
}

fn convert_material(
    m: &tobj::Material,
    resolver: &Resolver,
    scene: &mut Scene,
    cache: &mut HashMap<(PathBuf, ColorSpace), u32>,
) -> Result<Material, LoadError> {
    let extra = |k: &str| m.unknown_param.get(k).map(String::as_str);
    let num = |k: &str| {
        extra(k)
            .and_then(|s| s.trim().parse::<f32>().ok())
            .filter(|x| x.is_finite())
    };
    let mut out = Material {
        name: m.name.clone(),
        double_sided: true,
        ..Default::default()
    };

    let kd = m
        .diffuse
        .map(Vec3::from_array)
        .filter(|c| c.is_finite())
        .unwrap_or(Vec3::splat(0.8));
    out.base_color = kd.clamp(Vec3::ZERO, Vec3::ONE).extend(1.0);
    if let Some(t) = &m.diffuse_texture {
        out.base_color_tex = Some(texture(t, ColorSpace::Srgb, resolver, scene, cache)?);
    }
    out.roughness = match (num("Pr"), m.shininess) {
        (Some(pr), _) => pr.clamp(0.0, 1.0),
        (None, Some(ns)) if ns.is_finite() => (2.0 / (ns.max(0.0) + 2.0)).powf(0.25),
        _ => 1.0,
    };
    out.metallic = num("Pm").unwrap_or(0.0).clamp(0.0, 1.0);
    if let Some(ni) = m.optical_density.filter(|n| n.is_finite() && *n >= 1.0) {
        out.ior = ni;
    }
    let ke = m
        .emissive
        .map(Vec3::from_array)
        .filter(|c| c.is_finite())
        .unwrap_or(Vec3::ZERO);
    out.emission = ke.max(Vec3::ZERO);
    if let Some(t) = extra("map_Ke") {
        out.emission_tex = Some(texture(t, ColorSpace::Srgb, resolver, scene, cache)?);
    }
    let tf = extra("Tf").and_then(parse3);
    out.transmission = match (tf, m.illumination_model) {
        (Some(tf), _) => finite_or((tf.x + tf.y + tf.z) / 3.0, 0.0).clamp(0.0, 1.0),
        (None, Some(4 | 6 | 7)) => 1.0,
        _ => 0.0,
    };
    let dissolve = m
        .dissolve
        .or_else(|| num("Tr").map(|tr| 1.0 - tr))
        .map(|d| finite_or(d, 1.0).clamp(0.0, 1.0));
    let same_as_kd = m.dissolve_texture.is_some() && m.dissolve_texture == m.diffuse_texture;
    if same_as_kd {
        out.alpha_mode = AlphaMode::Mask(0.5);
    } else if m.dissolve_texture.is_some() {
        scene.warnings.push(format!(
            "{}: material `{}`: map_d other than map_Kd is ignored",
            resolver.file.display(),
            m.name
        ));
    }
    if let Some(d) = dissolve.filter(|d| *d < 1.0) {
        out.base_color.w = d;
        if !same_as_kd {
            out.alpha_mode = AlphaMode::Blend;
        }
    }
    let ks = m
        .specular
        .map(Vec3::from_array)
        .filter(|c| c.max_element() > 0.0);
    let pbr = ["Pr", "Pm", "Ps", "Pc", "Pcr", "map_Pr", "map_Pm"]
        .iter()
        .any(|k| extra(k).is_some());
    out.specular = if ks.is_some() || pbr { 1.0 } else { 0.0 };
    if let Some(t) = &m.normal_texture {
        let (_, bm) = map_file(t);
        out.normal_tex = Some(texture(t, ColorSpace::Linear, resolver, scene, cache)?);
        out.normal_scale = bm.filter(|b| b.is_finite()).unwrap_or(1.0);
    }
    Ok(out)
}
