//! glTF mesh primitives into world-space [`Mesh`]es.
//!
//! Triangle lists, strips and fans are read (indexed or not); points and lines are skipped
//! with a warning. Attributes read: POSITION, NORMAL, TEXCOORD_0/1, TANGENT. Each primitive is
//! decoded once in local space (tangents generated there when its material's normal map needs
//! them), then copied and transformed for every node that instances it.

use super::Ctx;
use super::accessor::{read_floats, read_indices};
use crate::loader::error::LoadError;
use crate::loader::geometry;
use crate::loader::limits::{MAX_TRIANGLES, MAX_VERTICES};
use crate::scene::Mesh;
use glam::{Mat4, Vec2, Vec3, Vec4};
use gltf::accessor::Dimensions;
use gltf::mesh::{Mode, Semantic};

/// Add every primitive of `mesh` placed by `world`.
pub fn instance(
    ctx: &mut Ctx,
    doc: &gltf::Document,
    mesh: &gltf::Mesh,
    world: &Mat4,
) -> Result<(), LoadError> {
    let n_prims = mesh.primitives().len();
    for prim in mesh.primitives() {
        let key = (mesh.index(), prim.index());
        if !ctx.local_meshes.contains_key(&key) {
            let local = decode(ctx, doc, mesh, &prim, n_prims)?;
            ctx.local_meshes.insert(key, local);
        }
        let Some(size) = ctx
            .local_meshes
            .get(&key)
            .and_then(|m| m.as_ref())
            .map(|m| (m.indices.len(), m.positions.len()))
        else {
            continue;
        };
        // Budget check before the copy: a hierarchy may instance a mesh very many times.
        ctx.triangles += size.0;
        ctx.vertices += size.1;
        if ctx.triangles > MAX_TRIANGLES || ctx.vertices > MAX_VERTICES {
            return Err(LoadError::too_large(
                &ctx.file,
                "instanced geometry (triangles or vertices)",
                ctx.triangles.max(ctx.vertices) as u64,
                MAX_TRIANGLES.min(MAX_VERTICES) as u64,
            ));
        }
        let Some(mut m) = ctx.local_meshes.get(&key).cloned().flatten() else {
            continue;
        };
        geometry::transform(&mut m, world);
        // A scale of zero or a collapse into a line makes triangles degenerate here.
        let d = geometry::clean(&mut m);
        ctx.dropped.add(d);
        if !m.indices.is_empty() {
            ctx.scene.meshes.push(m);
        }
    }
    Ok(())
}

/// Triangle index triples of a primitive in `mode` over `idx`.
fn triangles(mode: Mode, idx: &[u32]) -> Vec<[u32; 3]> {
    match mode {
        Mode::Triangles => idx.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
        // Every other strip triangle is wound the other way round.
        Mode::TriangleStrip => (2..idx.len())
            .map(|i| {
                if i % 2 == 0 {
                    [idx[i - 2], idx[i - 1], idx[i]]
                } else {
                    [idx[i - 1], idx[i - 2], idx[i]]
                }
            })
            .collect(),
        Mode::TriangleFan => (2..idx.len())
            .map(|i| [idx[0], idx[i - 1], idx[i]])
            .collect(),
        _ => Vec::new(),
    }
}

fn decode(
    ctx: &mut Ctx,
    doc: &gltf::Document,
    mesh: &gltf::Mesh,
    prim: &gltf::Primitive,
    n_prims: usize,
) -> Result<Option<Mesh>, LoadError> {
    let base = mesh
        .name()
        .map(String::from)
        .unwrap_or_else(|| format!("mesh{}", mesh.index()));
    let name = if n_prims > 1 {
        format!("{base}.{}", prim.index())
    } else {
        base
    };
    let mode = prim.mode();
    if !matches!(
        mode,
        Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
    ) {
        ctx.warn(format!(
            "mesh `{name}`: primitive mode {mode:?} is not triangles; skipped"
        ));
        return Ok(None);
    }
    let Some(pos_acc) = prim.get(&Semantic::Positions) else {
        ctx.warn(format!(
            "mesh `{name}`: primitive without POSITION; skipped"
        ));
        return Ok(None);
    };
    let file = ctx.file.clone();
    let bufs = &ctx.buffers;
    let positions: Vec<Vec3> = read_floats::<3>(&pos_acc, Dimensions::Vec3, bufs, &file)?
        .into_iter()
        .map(Vec3::from_array)
        .collect();
    let read2 = |s: Semantic| -> Result<Vec<Vec2>, LoadError> {
        match prim.get(&s) {
            Some(a) => Ok(read_floats::<2>(&a, Dimensions::Vec2, bufs, &file)?
                .into_iter()
                .map(Vec2::from_array)
                .collect()),
            None => Ok(Vec::new()),
        }
    };
    let normals: Vec<Vec3> = match prim.get(&Semantic::Normals) {
        Some(a) => read_floats::<3>(&a, Dimensions::Vec3, bufs, &file)?
            .into_iter()
            .map(Vec3::from_array)
            .collect(),
        None => Vec::new(),
    };
    let tangents: Vec<Vec4> = match prim.get(&Semantic::Tangents) {
        Some(a) => read_floats::<4>(&a, Dimensions::Vec4, bufs, &file)?
            .into_iter()
            .map(Vec4::from_array)
            .collect(),
        None => Vec::new(),
    };
    let uvs = read2(Semantic::TexCoords(0))?;
    let uvs1 = read2(Semantic::TexCoords(1))?;
    let idx: Vec<u32> = match prim.indices() {
        Some(a) => read_indices(&a, bufs, &file)?,
        None => (0..positions.len() as u32).collect(),
    };
    if mode == Mode::Triangles && !idx.len().is_multiple_of(3) {
        ctx.warn(format!(
            "mesh `{name}`: {} indices is not a multiple of 3; the last {} ignored",
            idx.len(),
            idx.len() % 3
        ));
    }
    for (what, len) in [
        ("NORMAL", normals.len()),
        ("TEXCOORD_0", uvs.len()),
        ("TEXCOORD_1", uvs1.len()),
        ("TANGENT", tangents.len()),
    ] {
        if len != 0 && len != positions.len() {
            ctx.warn(format!(
                "mesh `{name}`: {what} has {len} elements for {} positions; ignored",
                positions.len()
            ));
        }
    }
    let material = super::material::convert(ctx, doc, &prim.material())?;
    let mut m = Mesh {
        name: name.clone(),
        material,
        positions,
        normals,
        uvs,
        uvs1,
        tangents,
        indices: triangles(mode, &idx),
    };
    let d = geometry::clean(&mut m);
    ctx.dropped.add(d);

    // Tangents for a normal map that has none.
    let normal_tex = ctx.scene.materials[material as usize].normal_tex.clone();
    if let Some(nt) = normal_tex
        && m.tangents.is_empty()
        && !m.indices.is_empty()
        && !geometry::generate_tangents(&mut m, nt.texcoord)
    {
        ctx.warn(format!("mesh `{name}`: its normal map needs TEXCOORD_{} which it lacks; the normal map has no effect", nt.texcoord));
    }
    Ok(Some(m))
}
