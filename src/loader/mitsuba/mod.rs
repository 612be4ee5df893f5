//! Mitsuba 3 XML scenes (`epbr render scene.xml`): the subset interior scenes use, mapped to
//! ePBR by the table in [`mapping`] (also docs/mitsuba.md), which the exporter
//! (`crate::export::mitsuba`) shares.
//!
//! Stages: [`parse`] reads the XML with line numbers and expands `<include>`; [`defaults`]
//! applies `<default>` and `$name`, and upgrades pre-2.0 (camelCase) scenes; this file collects
//! the ids and walks the scene's children: [`sensor`], the integrator, [`shapes`] with their
//! [`bsdfs`] (and [`textures`]) and area emitters, the other [`emitters`]. Every error names
//! file and line; plugins that are approximated, ignored or unknown are named in warnings, and
//! those whose absence would change the picture are errors.
//!
//! This module builds `crate::scene` values through the loader's own helpers (paths, images,
//! OBJ, geometry) and depends on nothing above the loader.

pub mod bsdfs;
pub mod defaults;
pub mod emitters;
pub mod mapping;
pub mod parse;
pub mod props;
pub mod sensor;
pub mod shapes;
pub mod textures;
pub mod transform;

use super::error::LoadError;
use super::geometry;
use super::paths::Resolver;
use crate::scene::{Material, Scene, TexRef};
use glam::{Mat4, Vec3};
use parse::Elem;
use props::Props;
use std::collections::{BTreeMap, HashMap};
use std::path::Path;

/// State of one conversion.
pub struct Ctx<'a> {
    pub scene: Scene,
    pub resolver: Resolver,
    pub ids: HashMap<String, &'a Elem>,
    pub texture_cache: HashMap<String, TexRef>,
    /// (bsdf element position, emission bits) -> material index.
    material_cache: HashMap<(String, [u32; 3]), u32>,
    /// Approximately mapped plugins met, with what is lost.
    approx: BTreeMap<String, String>,
}

impl<'a> Ctx<'a> {
    pub fn warn(&mut self, e: &Elem, msg: &str) {
        let w = format!("{}: {msg}", e.at());
        if !self.scene.warnings.contains(&w) {
            self.scene.warnings.push(w);
        }
    }

    /// Record that plugin `e` was mapped approximately (listed once in a warning).
    pub fn note_approx(&mut self, e: &Elem, note: &str) {
        self.approx
            .entry(e.ty().to_string())
            .or_insert_with(|| note.to_string());
    }

    /// Warn about the parameters of `p` nobody read.
    pub fn unused(&mut self, p: &Props, kind: &str) {
        let u = p.unused();
        if !u.is_empty() {
            let msg = format!(
                "{kind} `{}`: parameter(s) {} not used by epbr",
                p.elem.ty(),
                u.join(", ")
            );
            self.warn(p.elem, &msg);
        }
    }

    /// The element with id `id`, referenced at `by`.
    pub fn lookup(&self, by: &Elem, id: &str) -> Result<&'a Elem, LoadError> {
        self.ids
            .get(id)
            .copied()
            .ok_or_else(|| by.err(format!("reference to unknown id `{id}`")))
    }
}

/// Load a Mitsuba XML scene from disk.
pub fn load_mitsuba(path: &Path) -> Result<Scene, LoadError> {
    let resolver = Resolver::for_file(path);
    let mut reader = parse::Reader::new(resolver.root.clone());
    let tree = reader.read_file(path, None)?;
    build(tree, resolver)
}

/// Load Mitsuba XML held in memory as if it were the file `file` (includes and meshes resolve
/// beside it). The fuzzing entry point.
pub fn load_mitsuba_str(text: &str, file: &Path) -> Result<Scene, LoadError> {
    let resolver = Resolver::for_file(file);
    let mut reader = parse::Reader::new(resolver.root.clone());
    let tree = reader.read_str(text, file)?;
    build(tree, resolver)
}

fn collect_ids<'a>(e: &'a Elem, ids: &mut HashMap<String, &'a Elem>) -> Result<(), LoadError> {
    for c in &e.children {
        if let Some(id) = c.attr("id")
            && c.tag != "ref"
            && ids.insert(id.to_string(), c).is_some()
        {
            return Err(c.err(format!("id `{id}` is used twice")));
        }
        collect_ids(c, ids)?;
    }
    Ok(())
}

fn build(mut tree: Elem, resolver: Resolver) -> Result<Scene, LoadError> {
    let mut params = defaults::Params::new();
    defaults::collect_defaults(&mut tree, &mut params)?;
    defaults::substitute(&mut tree, &params)?;
    let (major, minor) = defaults::version(&tree)?;
    let mut upgrade_note = None;
    if major < 2 {
        let n = defaults::upgrade(&mut tree);
        upgrade_note = Some(format!(
            "{}: scene version {major}.{minor} is older than 2.0; {n} camelCase name(s) upgraded to snake_case in memory, as Mitsuba 3 does",
            tree.at()
        ));
    }
    let mut ids = HashMap::new();
    collect_ids(&tree, &mut ids)?;
    let mut ctx = Ctx {
        scene: Scene {
            unit: "scene units".into(),
            ..Default::default()
        },
        resolver,
        ids,
        texture_cache: HashMap::new(),
        material_cache: HashMap::new(),
        approx: BTreeMap::new(),
    };
    if let Some(n) = upgrade_note {
        ctx.scene.warnings.push(n);
    }
    let mut dropped = geometry::Dropped::default();
    for c in &tree.children {
        match c.tag.as_str() {
            "integrator" => integrator(&mut ctx, c)?,
            "sensor" => {
                if let Some(spp) = sensor::add(&mut ctx, c)?
                    && ctx.scene.settings.spp.is_none()
                {
                    ctx.scene.settings.spp = Some(spp);
                }
            }
            "shape" => shape(&mut ctx, c, &mut dropped)?,
            "emitter" => emitters::add(&mut ctx, c)?,
            "bsdf" | "texture" => {} // converted where referenced
            "medium" | "phase" | "volume" => {
                return Err(c.err(format!(
                    "<{}> (participating media) is not supported; ignoring it would change the picture",
                    c.tag
                )));
            }
            t => ctx.warn(c, &format!("<{t}> is not used by epbr and is ignored")),
        }
    }
    if let Some(w) = dropped.warning("Mitsuba shapes") {
        ctx.scene.warnings.push(w);
    }
    if let Some(c) = ctx.scene.cameras.first() {
        ctx.scene.settings.width.get_or_insert(c.width);
        ctx.scene.settings.height.get_or_insert(c.height);
    }
    if !ctx.approx.is_empty() {
        let list: Vec<String> = ctx
            .approx
            .iter()
            .map(|(k, v)| format!("{k} ({v})"))
            .collect();
        let w = format!(
            "{}: Mitsuba plugins mapped approximately (docs/mitsuba.md): {}",
            tree.file.display(),
            list.join("; ")
        );
        ctx.scene.warnings.push(w);
    }
    Ok(ctx.scene)
}

fn integrator(ctx: &mut Ctx, e: &Elem) -> Result<(), LoadError> {
    let p = Props::new(e);
    match mapping::find(mapping::Kind::Integrator, e.ty()) {
        Some(m) if m.exactness == mapping::Exactness::Exact => {}
        _ => {
            // Wrappers (aov, moment...) hold the real integrator.
            if let Some(inner) = e.children.iter().find(|c| c.tag == "integrator") {
                return integrator(ctx, inner);
            }
            ctx.warn(
                e,
                &format!(
                    "integrator `{}` is rendered with epbr's path tracer",
                    e.ty()
                ),
            );
        }
    }
    if let Some(d) = p.int("max_depth")? {
        ctx.scene.settings.max_depth = if d < 0 {
            None
        } else {
            Some(d.clamp(1, 1024) as u32)
        };
    }
    let _ = (p.int("rr_depth")?, p.bool_or("hide_emitters", false)?);
    ctx.unused(&p, "integrator");
    Ok(())
}

/// The material of a shape: its BSDF (nested or referenced; Mitsuba's default is a 0.5 grey
/// one-sided diffuse) with the emission of its area emitter.
fn shape_material(ctx: &mut Ctx, e: &Elem, emission: Vec3) -> Result<u32, LoadError> {
    let bsdf = e.children.iter().find(|c| {
        c.tag == "bsdf" || (c.tag == "ref" && c.attr("name").is_none_or(|n| n == "bsdf"))
    });
    let bsdf = match bsdf {
        Some(r) if r.tag == "ref" => {
            let id = r.attr("id").ok_or_else(|| r.err("<ref> needs an id"))?;
            let t = ctx.lookup(r, id)?;
            if t.tag != "bsdf" {
                return Err(r.err(format!("`{id}` is a <{}>, not a bsdf", t.tag)));
            }
            Some(t)
        }
        other => other,
    };
    let key = (
        bsdf.map_or("default".into(), |b| b.key()),
        emission.to_array().map(f32::to_bits),
    );
    if let Some(&i) = ctx.material_cache.get(&key) {
        return Ok(i);
    }
    let mut m = match bsdf {
        Some(b) => {
            let name = b.attr("id").map(String::from).unwrap_or_else(|| {
                e.attr("id").map_or_else(
                    || format!("bsdf{}", ctx.scene.materials.len()),
                    |s| format!("{s}_bsdf"),
                )
            });
            bsdfs::convert(ctx, b, &name)?
        }
        None => Material {
            name: "default".into(),
            base_color: Vec3::splat(0.5).extend(1.0),
            specular: 0.0,
            double_sided: false,
            ..Default::default()
        },
    };
    if emission != Vec3::ZERO {
        m.emission = emission;
        m.name = format!("{}_emitter", e.attr("id").unwrap_or(&m.name));
    }
    let i = ctx.scene.materials.len() as u32;
    ctx.scene.materials.push(m);
    ctx.material_cache.insert(key, i);
    Ok(i)
}

fn shape(ctx: &mut Ctx, e: &Elem, dropped: &mut geometry::Dropped) -> Result<(), LoadError> {
    let ty = e.ty();
    if mapping::find(mapping::Kind::Shape, ty).is_none() {
        return Err(e.err(format!(
            "shape `{ty}` is not supported (obj, ply, serialized, rectangle, cube, sphere, disk); ignoring it would change the picture"
        )));
    }
    let p = Props::new(e);
    let mut emission = Vec3::ZERO;
    for em in e.children.iter().filter(|c| c.tag == "emitter") {
        if em.ty() != "area" {
            return Err(em.err(format!(
                "a shape's emitter must be `area`, not `{}`",
                em.ty()
            )));
        }
        let ep = Props::new(em);
        emission = match ep.value("radiance")? {
            Some(props::Value::Const(c)) => c.max(Vec3::ZERO),
            None => Vec3::ONE,
            Some(_) => return Err(em.err("textured area-light radiance is not supported")),
        };
        ctx.unused(&ep, "emitter");
    }
    let material = shape_material(ctx, e, emission)?;
    let xf = match p.child("to_world") {
        Some(t) if t.tag == "transform" => transform::parse(t)?,
        Some(t) => return Err(t.err("to_world must be a <transform>")),
        None => Mat4::IDENTITY,
    };
    let flip = p.bool_or("flip_normals", false)?;
    let meshes = shapes::local_meshes(e, &p, &ctx.resolver).map_err(|err| e.referencing(err))?;
    let base = e.attr("id").map(String::from);
    let n = meshes.len();
    for (k, mut m) in meshes.into_iter().enumerate() {
        if let Some(b) = &base {
            m.name = if n > 1 { format!("{b}.{k}") } else { b.clone() };
        }
        m.material = material;
        if flip {
            for t in &mut m.indices {
                t.swap(1, 2);
            }
            for nrm in &mut m.normals {
                *nrm = -*nrm;
            }
        }
        geometry::transform(&mut m, &xf);
        dropped.add(geometry::clean(&mut m));
        if ctx.scene.materials[material as usize].normal_tex.is_some()
            && m.tangents.is_empty()
            && !m.indices.is_empty()
            && !geometry::generate_tangents(&mut m, 0)
        {
            ctx.warn(e, "the normal map needs texture coordinates, which this shape lacks; it has no effect");
        }
        if !m.indices.is_empty() {
            ctx.scene.meshes.push(m);
        }
    }
    let _ = p.child("bsdf");
    ctx.unused(&p, "shape");
    Ok(())
}
