//! glTF 2.0 (`.gltf` with external or embedded buffers, `.glb`) into a [`Scene`].
//!
//! Steps: parse the JSON (or GLB container), refuse unsupported `extensionsRequired`, validate
//! the document, load the buffers (checking each against its declared length), convert every
//! material, then walk the default scene's node tree baking each node's world transform into
//! copies of its meshes, and collecting its cameras and `KHR_lights_punctual` lights.
//!
//! The semantic choices (units, light units, emission sides, alpha) are the ones of
//! `docs/conventions.md`; this module depends only on `crate::scene`, `crate::math` and the
//! loader's own helpers.

mod accessor;
mod camera;
mod lights;
mod material;
mod mesh;
mod meshopt;
mod specgloss;
mod texture;

use super::error::LoadError;
use super::geometry::Dropped;
use super::limits::{MAX_FILE_BYTES, MAX_NODE_DEPTH, MAX_NODE_INSTANCES};
use super::paths::{Resolver, Resource, read_limited};
use crate::scene::{Mesh, Scene};
use glam::Mat4;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Extensions this loader implements (`KHR_materials_volume` with a warning: rendered thin;
/// `KHR_materials_pbrSpecularGlossiness` converted by the approximation of `specgloss.rs`).
pub const SUPPORTED_EXTENSIONS: &[&str] = &[
    "KHR_mesh_quantization",
    "EXT_meshopt_compression",
    "KHR_materials_pbrSpecularGlossiness",
    "KHR_materials_transmission",
    "KHR_materials_ior",
    "KHR_materials_emissive_strength",
    "KHR_materials_specular",
    "KHR_materials_volume",
    "KHR_texture_transform",
    "KHR_lights_punctual",
    "EXT_texture_webp",
];

/// Load a `.gltf` or `.glb` file; references resolve inside `resolver.root`.
pub fn load_gltf(
    path: &Path,
    resolver: &Resolver,
    referenced_by: Option<&Path>,
) -> Result<Scene, LoadError> {
    let bytes = read_limited(path, referenced_by, MAX_FILE_BYTES)?;
    load(&bytes, path, Some(resolver.child(path)))
}

/// Load a glTF held in memory (JSON or GLB). With `base` = `None` only embedded data
/// (`data:` URIs, the GLB binary chunk) is available and any file reference is refused; with a
/// folder, references resolve inside it. This is the fuzzing entry point.
pub fn load_gltf_from_slice(bytes: &[u8], base: Option<&Path>) -> Result<Scene, LoadError> {
    let file = PathBuf::from("<memory>.gltf");
    let resolver = base.map(|b| Resolver {
        root: b.to_path_buf(),
        base: b.to_path_buf(),
        file: file.clone(),
    });
    load(bytes, &file, resolver)
}

/// State shared by the conversion steps.
pub(crate) struct Ctx {
    pub file: PathBuf,
    pub resolver: Option<Resolver>,
    pub buffers: Vec<Vec<u8>>,
    pub scene: Scene,
    /// (glTF texture index, colour space) -> index in `scene.textures`.
    pub textures: HashMap<(usize, super::image::ColorSpace), u32>,
    /// glTF material index (None = the default material) -> index in `scene.materials`.
    pub materials: HashMap<Option<usize>, u32>,
    /// Per-(mesh, primitive) geometry in the mesh's local space, decoded once.
    pub local_meshes: HashMap<(usize, usize), Option<Mesh>>,
    pub dropped: Dropped,
    pub instances: usize,
    /// Where each image's bytes are (see [`texture::image_sources`]).
    pub image_sources: Vec<texture::ImageSource>,
    /// Triangles and vertices instanced so far (checked against the limits before copying).
    pub triangles: usize,
    pub vertices: usize,
}

impl Ctx {
    pub fn warn(&mut self, msg: impl Into<String>) {
        self.scene
            .warnings
            .push(format!("{}: {}", self.file.display(), msg.into()));
    }
}

fn load(bytes: &[u8], file: &Path, resolver: Option<Resolver>) -> Result<Scene, LoadError> {
    // Step 1: parse (no validation yet, so an unsupported required extension gets its own error).
    // The `gltf` crate subtracts the 12-byte header from the GLB's declared length unchecked.
    if bytes.starts_with(b"glTF") && bytes.len() >= 12 {
        let declared = u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]);
        if declared < 12 {
            return Err(LoadError::invalid(
                file,
                format!("malformed GLB: declared length {declared} is shorter than its header"),
            ));
        }
    }
    let raw = gltf::Gltf::from_slice_without_validation(bytes)
        .map_err(|e| LoadError::invalid(file, format!("malformed glTF: {e}")))?;
    for ext in raw.extensions_required() {
        if !SUPPORTED_EXTENSIONS.contains(&ext) {
            return Err(LoadError::UnsupportedExtension {
                file: file.to_path_buf(),
                name: ext.to_string(),
                hint: conversion_hint(ext),
            });
        }
    }
    let mut ctx = Ctx {
        file: file.to_path_buf(),
        resolver,
        buffers: Vec::new(),
        scene: Scene {
            unit: "m".into(),
            ..Default::default()
        },
        textures: HashMap::new(),
        materials: HashMap::new(),
        local_meshes: HashMap::new(),
        dropped: Dropped::default(),
        instances: 0,
        image_sources: Vec::new(),
        triangles: 0,
        vertices: 0,
    };
    let unused: Vec<String> = raw
        .extensions_used()
        .filter(|e| !SUPPORTED_EXTENSIONS.contains(e))
        .map(String::from)
        .collect();
    for ext in unused {
        ctx.warn(format!("extension {ext} is not supported and is ignored"));
    }
    let blob = raw.blob;
    let mut json = raw.document.into_json();
    // Every required extension was checked above; the `gltf` crate's validation refuses the
    // ones it does not model itself (quantisation, meshopt, specular-glossiness).
    json.extensions_required.clear();
    texture::prefer_webp_sources(&mut json);
    precheck(&json, file)?;
    let doc = gltf::Document::from_json(json)
        .map_err(|e| LoadError::invalid(file, format!("invalid glTF: {e}")))?;

    // Step 2: buffers (compressed views decoded in place).
    ctx.buffers = load_buffers(&doc, blob, &ctx)?;
    meshopt::decode_views(doc.as_json(), &mut ctx.buffers, file)?;
    ctx.image_sources = texture::image_sources(&doc);

    // Step 3: materials (all of them, in document order).
    for m in doc.materials() {
        material::convert(&mut ctx, &doc, &m)?;
    }

    // Step 4: the node tree of the default scene (or the first; or every root node).
    let roots: Vec<gltf::Node> = match doc.default_scene().or_else(|| doc.scenes().next()) {
        Some(s) => s.nodes().collect(),
        None => {
            let mut is_child = vec![false; doc.nodes().len()];
            for n in doc.nodes() {
                for c in n.children() {
                    is_child[c.index()] = true;
                }
            }
            doc.nodes().filter(|n| !is_child[n.index()]).collect()
        }
    };
    let mut path = Vec::new();
    for root in roots {
        visit(&mut ctx, &doc, &root, Mat4::IDENTITY, &mut path)?;
    }
    let dropped = ctx.dropped;
    if let Some(w) = dropped.warning("glTF meshes") {
        ctx.warn(w);
    }
    Ok(ctx.scene)
}

/// Checks the `gltf` crate's validation needs but does not make itself: its POSITION hook
/// indexes the accessor list unchecked (and would panic on a bad index).
fn precheck(json: &gltf::json::Root, file: &Path) -> Result<(), LoadError> {
    use gltf::json::validation::Checked;
    for (mi, m) in json.meshes.iter().enumerate() {
        for (pi, p) in m.primitives.iter().enumerate() {
            for (sem, acc) in &p.attributes {
                if acc.value() >= json.accessors.len() {
                    let name = match sem {
                        Checked::Valid(s) => s.to_string(),
                        Checked::Invalid => "?".into(),
                    };
                    return Err(LoadError::invalid(
                        file,
                        format!(
                            "mesh {mi} primitive {pi}: attribute {name} names accessor {} of {}",
                            acc.value(),
                            json.accessors.len()
                        ),
                    ));
                }
            }
        }
    }
    Ok(())
}

fn load_buffers(
    doc: &gltf::Document,
    mut blob: Option<Vec<u8>>,
    ctx: &Ctx,
) -> Result<Vec<Vec<u8>>, LoadError> {
    let mut out = Vec::new();
    for b in doc.buffers() {
        if meshopt::is_fallback(&doc.as_json().buffers[b.index()]) {
            out.push(meshopt::fallback_bytes(b.length(), &ctx.file)?);
            continue;
        }
        let (data, source) = match b.source() {
            gltf::buffer::Source::Bin => {
                let d = blob.take().ok_or_else(|| {
                    LoadError::invalid(
                        &ctx.file,
                        "a buffer refers to a GLB binary chunk that is missing",
                    )
                })?;
                (d, ctx.file.clone())
            }
            gltf::buffer::Source::Uri(uri) => {
                // In-memory documents may still carry data: URIs.
                let fallback;
                let res = match &ctx.resolver {
                    Some(r) => r,
                    None if uri.starts_with("data:") => {
                        fallback = Resolver::for_file(&ctx.file);
                        &fallback
                    }
                    None => {
                        return Err(LoadError::invalid(
                            &ctx.file,
                            format!("external buffer `{uri}` cannot be loaded from memory"),
                        ));
                    }
                };
                match res.uri(uri)? {
                    Resource::Data(d) => (d, ctx.file.clone()),
                    Resource::File(p) => (read_limited(&p, Some(&ctx.file), MAX_FILE_BYTES)?, p),
                }
            }
        };
        // Shorter than the declared byteLength = truncated (longer is padding, allowed).
        if data.len() < b.length() {
            let of = if source == ctx.file {
                String::new()
            } else {
                format!(" (buffer {} of {})", b.index(), ctx.file.display())
            };
            return Err(LoadError::invalid(
                &source,
                format!(
                    "truncated buffer: {} bytes, but byteLength says {}{of}",
                    data.len(),
                    b.length()
                ),
            ));
        }
        out.push(data);
    }
    Ok(out)
}

fn visit(
    ctx: &mut Ctx,
    doc: &gltf::Document,
    node: &gltf::Node,
    parent: Mat4,
    path: &mut Vec<usize>,
) -> Result<(), LoadError> {
    if path.contains(&node.index()) || path.len() >= MAX_NODE_DEPTH {
        return Err(LoadError::invalid(
            &ctx.file,
            format!(
                "node {} is part of a cycle or a hierarchy deeper than {MAX_NODE_DEPTH}",
                node.index()
            ),
        ));
    }
    ctx.instances += 1;
    if ctx.instances > MAX_NODE_INSTANCES {
        return Err(LoadError::too_large(
            &ctx.file,
            "node instance count",
            ctx.instances as u64,
            MAX_NODE_INSTANCES as u64,
        ));
    }
    let local = Mat4::from_cols_array_2d(&node.transform().matrix());
    let world = parent * local;
    if !world.is_finite() {
        ctx.warn(format!(
            "node {} has a non-finite transform; it and its children are skipped",
            node.index()
        ));
        return Ok(());
    }
    if let Some(m) = node.mesh() {
        mesh::instance(ctx, doc, &m, &world)?;
    }
    if let Some(c) = node.camera() {
        camera::add(ctx, &c, node, &world);
    }
    if let Some(l) = node.light() {
        lights::add(ctx, &l, &world);
    }
    path.push(node.index());
    for child in node.children() {
        visit(ctx, doc, &child, world, path)?;
    }
    path.pop();
    Ok(())
}

pub use camera::rigid as rigid_transform;

/// How to convert a file that needs extension `ext` into one this loader reads.
pub fn conversion_hint(ext: &str) -> String {
    match ext {
        "KHR_draco_mesh_compression" => "Draco geometry is not decoded; re-encode it with meshopt (which epbr decodes) or without compression, e.g. `gltf-transform meshopt in.glb out.glb`, or re-export from Blender with compression off".into(),
        "KHR_texture_basisu" | "EXT_texture_basisu" => "Basis/KTX2 textures are not decoded; convert them to PNG (e.g. KTX-Software: `ktx extract --transcode rgba8 tex.ktx2 tex.png`, then point the images at the PNGs), or export the model before `gltf-transform uastc`/`etc1s`".into(),
        "EXT_texture_avif" => "convert its textures to PNG or JPEG, e.g. `gltf-transform png in.glb out.glb`".into(),
        _ => "see docs/conventions.md for the extensions epbr reads".into(),
    }
}
