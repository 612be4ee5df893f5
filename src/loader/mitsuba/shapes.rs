//! Mitsuba shapes as triangle meshes in their local space: `obj` (through the project's OBJ
//! reader), `ply` (through `ply-rs-bw`), `serialized` (Mitsuba's zlib-compressed format, read
//! here), and the analytic `rectangle`, `cube`, `sphere` and `disk` (tessellated: the sphere
//! and disk are approximations). Mitsuba's normal rules: `face_normals` drops vertex normals; a
//! mesh without normals gets angle-weighted vertex normals, as Mitsuba computes them.

use super::parse::Elem;
use super::props::Props;
use crate::loader::error::LoadError;
use crate::loader::limits::{MAX_FILE_BYTES, MAX_TRIANGLES, MAX_VERTICES};
use crate::loader::paths::{Resolver, read_limited};
use crate::scene::Mesh;
use glam::{Vec2, Vec3};
use std::io::Read;
use std::path::Path;

/// Segments around a tessellated sphere or disk.
pub const SEGMENTS: u32 = 96;

/// The meshes of shape element `e` in local space (before `to_world`).
pub fn local_meshes(e: &Elem, p: &Props, res: &Resolver) -> Result<Vec<Mesh>, LoadError> {
    let file = |p: &Props| -> Result<std::path::PathBuf, LoadError> {
        let name = p
            .string("filename")?
            .ok_or_else(|| e.err(format!("shape `{}` needs a filename", e.ty())))?;
        res.path(&name.replace('\\', "/"))
    };
    let mut meshes = match e.ty() {
        "obj" => {
            let path = file(p)?;
            let sub =
                crate::loader::obj::load_obj(&path, &Resolver::for_file(&path), Some(&e.file))?;
            let mut ms = sub.meshes;
            if !p.bool_or("flip_tex_coords", true)? {
                // Our OBJ reader flips v (as Mitsuba does by default); undo it.
                for m in &mut ms {
                    for uv in &mut m.uvs {
                        uv.y = 1.0 - uv.y;
                    }
                }
            }
            ms
        }
        "ply" => vec![read_ply(&file(p)?, &e.file)?],
        "serialized" => {
            let idx = p.int("shape_index")?.unwrap_or(0);
            vec![read_serialized(&file(p)?, &e.file, idx.max(0) as usize)?]
        }
        "rectangle" => vec![rectangle()],
        "cube" => vec![cube()],
        "disk" => vec![disk()],
        "sphere" => {
            let c = p.vec3("center")?.unwrap_or(Vec3::ZERO);
            let r = p.float_or("radius", 1.0)?;
            vec![sphere(c, r)]
        }
        _ => unreachable!("checked by the caller"),
    };
    let face_normals = p.bool_or("face_normals", false)?;
    for m in &mut meshes {
        if face_normals {
            m.normals.clear();
        } else if m.normals.is_empty() && !m.indices.is_empty() {
            m.normals = angle_weighted_normals(m);
        }
    }
    Ok(meshes)
}

/// Vertex normals as the angle-weighted mean of the faces around each vertex.
pub fn angle_weighted_normals(m: &Mesh) -> Vec<Vec3> {
    let mut acc = vec![Vec3::ZERO; m.positions.len()];
    for t in &m.indices {
        let Some(p) = t
            .iter()
            .map(|&i| m.positions.get(i as usize).copied())
            .collect::<Option<Vec<Vec3>>>()
        else {
            continue;
        };
        let n = (p[1] - p[0]).cross(p[2] - p[0]).normalize_or_zero();
        for k in 0..3 {
            let a = (p[(k + 1) % 3] - p[k]).normalize_or_zero();
            let b = (p[(k + 2) % 3] - p[k]).normalize_or_zero();
            let angle = a.dot(b).clamp(-1.0, 1.0).acos();
            acc[t[k] as usize] += n * angle;
        }
    }
    acc.into_iter()
        .map(|n| n.try_normalize().unwrap_or(Vec3::Z))
        .collect()
}

fn quad_mesh(name: &str, positions: Vec<Vec3>, normals: Vec<Vec3>, uvs: Vec<Vec2>) -> Mesh {
    let quads = positions.len() / 4;
    let indices = (0..quads as u32)
        .flat_map(|q| [[4 * q, 4 * q + 1, 4 * q + 2], [4 * q, 4 * q + 2, 4 * q + 3]])
        .collect();
    Mesh {
        name: name.into(),
        positions,
        normals,
        uvs,
        indices,
        ..Default::default()
    }
}

/// Mitsuba's rectangle: [-1, 1]^2 in z = 0, facing +Z, uv (0,0) at (-1,-1).
pub fn rectangle() -> Mesh {
    let p = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)];
    quad_mesh(
        "rectangle",
        p.iter().map(|&(x, y)| Vec3::new(x, y, 0.0)).collect(),
        vec![Vec3::Z; 4],
        p.iter()
            .map(|&(x, y)| Vec2::new(0.5 * (x + 1.0), 0.5 * (y + 1.0)))
            .collect(),
    )
}

/// Mitsuba's cube: [-1, 1]^3 with outward faces.
pub fn cube() -> Mesh {
    let (mut pos, mut nrm, mut uv) = (Vec::new(), Vec::new(), Vec::new());
    for axis in 0..3 {
        for s in [-1.0f32, 1.0] {
            let n = Vec3::from_array(std::array::from_fn(|i| if i == axis { s } else { 0.0 }));
            let u = Vec3::from_array(std::array::from_fn(|i| {
                if i == (axis + 1) % 3 { 1.0 } else { 0.0 }
            }));
            let v = n.cross(u);
            for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                pos.push(n + u * a + v * b);
                nrm.push(n);
                uv.push(Vec2::new(0.5 * (a + 1.0), 0.5 * (b + 1.0)));
            }
        }
    }
    quad_mesh("cube", pos, nrm, uv)
}

/// The unit disk in z = 0 facing +Z (a fan of [`SEGMENTS`] triangles).
pub fn disk() -> Mesh {
    let mut m = Mesh {
        name: "disk".into(),
        positions: vec![Vec3::ZERO],
        uvs: vec![Vec2::ZERO],
        ..Default::default()
    };
    for i in 0..SEGMENTS {
        let phi = i as f32 / SEGMENTS as f32 * std::f32::consts::TAU;
        m.positions.push(Vec3::new(phi.cos(), phi.sin(), 0.0));
        m.uvs.push(Vec2::new(1.0, i as f32 / SEGMENTS as f32));
        m.indices.push([0, i + 1, (i + 1) % SEGMENTS + 1]);
    }
    m.normals = vec![Vec3::Z; m.positions.len()];
    m
}

/// A UV sphere of [`SEGMENTS`] x SEGMENTS/2 quads with exact normals.
pub fn sphere(c: Vec3, r: f32) -> Mesh {
    let (nu, nv) = (SEGMENTS, SEGMENTS / 2);
    let mut m = Mesh {
        name: "sphere".into(),
        ..Default::default()
    };
    for j in 0..=nv {
        let theta = j as f32 / nv as f32 * std::f32::consts::PI;
        for i in 0..=nu {
            let phi = i as f32 / nu as f32 * std::f32::consts::TAU;
            let n = Vec3::new(
                theta.sin() * phi.cos(),
                theta.sin() * phi.sin(),
                theta.cos(),
            );
            m.positions.push(c + r.abs() * n);
            m.normals.push(n);
            m.uvs
                .push(Vec2::new(i as f32 / nu as f32, j as f32 / nv as f32));
        }
    }
    let w = nu + 1;
    for j in 0..nv {
        for i in 0..nu {
            let (a, b, cc, d) = (
                j * w + i,
                j * w + i + 1,
                (j + 1) * w + i + 1,
                (j + 1) * w + i,
            );
            m.indices.push([a, d, cc]);
            m.indices.push([a, cc, b]);
        }
    }
    m
}

fn check_counts(file: &Path, verts: u64, tris: u64, bytes: u64) -> Result<(), LoadError> {
    if verts > MAX_VERTICES as u64 || tris > MAX_TRIANGLES as u64 {
        return Err(LoadError::too_large(
            file,
            "mesh",
            verts.max(tris),
            MAX_VERTICES as u64,
        ));
    }
    // Every element takes at least one byte of the file.
    if verts + tris > bytes {
        return Err(LoadError::invalid(
            file,
            format!("claims {verts} vertices and {tris} faces in {bytes} bytes (truncated?)"),
        ));
    }
    Ok(())
}

/// A PLY mesh (ASCII or binary): x y z, optional nx ny nz and u v (or s t), faces as index
/// lists (polygons as fans).
pub fn read_ply(path: &Path, by: &Path) -> Result<Mesh, LoadError> {
    use ply_rs_bw::ply::Property as P;
    let bytes = read_limited(path, Some(by), MAX_FILE_BYTES)?;
    // Check the header's element counts against the file size before the parser allocates.
    let head_end = bytes
        .windows(10)
        .position(|w| w == b"end_header")
        .ok_or_else(|| LoadError::invalid(path, "not a PLY file (no end_header)"))?;
    let head = String::from_utf8_lossy(&bytes[..head_end]);
    let count = |name: &str| {
        head.lines()
            .filter_map(|l| l.strip_prefix("element "))
            .filter_map(|l| l.split_once(' '))
            .find(|(n, _)| *n == name)
            .and_then(|(_, c)| c.trim().parse::<u64>().ok())
            .unwrap_or(0)
    };
    check_counts(path, count("vertex"), count("face"), bytes.len() as u64)?;
    let parser = ply_rs_bw::parser::Parser::<ply_rs_bw::ply::DefaultElement>::new();
    let ply = parser
        .read_ply(&mut bytes.as_slice())
        .map_err(|e| LoadError::invalid(path, format!("malformed PLY: {e}")))?;
    let f = |p: Option<&P>| -> Option<f32> {
        Some(match p? {
            P::Float(x) => *x,
            P::Double(x) => *x as f32,
            P::Char(x) => *x as f32,
            P::UChar(x) => *x as f32,
            P::Short(x) => *x as f32,
            P::UShort(x) => *x as f32,
            P::Int(x) => *x as f32,
            P::UInt(x) => *x as f32,
            _ => return None,
        })
    };
    let mut m = Mesh {
        name: path
            .file_stem()
            .map_or("ply".into(), |s| s.to_string_lossy().into_owned()),
        ..Default::default()
    };
    let verts = ply.payload.get("vertex").map(Vec::as_slice).unwrap_or(&[]);
    let (mut has_n, mut has_uv) = (true, true);
    for v in verts {
        let (Some(x), Some(y), Some(z)) = (f(v.get("x")), f(v.get("y")), f(v.get("z"))) else {
            return Err(LoadError::invalid(path, "a vertex lacks x, y or z"));
        };
        m.positions.push(Vec3::new(x, y, z));
        match (f(v.get("nx")), f(v.get("ny")), f(v.get("nz"))) {
            (Some(a), Some(b), Some(c)) => m.normals.push(Vec3::new(a, b, c)),
            _ => has_n = false,
        }
        let u = f(v.get("u")).or(f(v.get("s"))).or(f(v.get("texture_u")));
        let w = f(v.get("v")).or(f(v.get("t"))).or(f(v.get("texture_v")));
        match (u, w) {
            (Some(a), Some(b)) => m.uvs.push(Vec2::new(a, b)),
            _ => has_uv = false,
        }
    }
    if !has_n {
        m.normals.clear();
    }
    if !has_uv {
        m.uvs.clear();
    }
    for face in ply.payload.get("face").map(Vec::as_slice).unwrap_or(&[]) {
        let list = face.get("vertex_indices").or(face.get("vertex_index"));
        let idx: Vec<u32> = match list {
            Some(P::ListInt(l)) => l.iter().map(|&i| i.max(0) as u32).collect(),
            Some(P::ListUInt(l)) => l.clone(),
            Some(P::ListUChar(l)) => l.iter().map(|&i| i as u32).collect(),
            Some(P::ListChar(l)) => l.iter().map(|&i| i.max(0) as u32).collect(),
            Some(P::ListShort(l)) => l.iter().map(|&i| i.max(0) as u32).collect(),
            Some(P::ListUShort(l)) => l.iter().map(|&i| i as u32).collect(),
            _ => return Err(LoadError::invalid(path, "a face lacks vertex_indices")),
        };
        for k in 2..idx.len() {
            m.indices.push([idx[0], idx[k - 1], idx[k]]);
        }
    }
    Ok(m)
}

/// A mesh of a Mitsuba `.serialized` file (format 3 or 4; `index` picks one of several).
pub fn read_serialized(path: &Path, by: &Path, index: usize) -> Result<Mesh, LoadError> {
    let bytes = read_limited(path, Some(by), MAX_FILE_BYTES)?;
    let bad = |m: &str| LoadError::invalid(path, format!("malformed serialized mesh: {m}"));
    if bytes.len() < 8 || bytes[0..2] != [0x1C, 0x04] {
        return Err(bad("no 0x041C header"));
    }
    let version = u16::from_le_bytes([bytes[2], bytes[3]]);
    if version != 3 && version != 4 {
        return Err(bad(&format!("version {version} (3 or 4 expected)")));
    }
    // The dictionary at the end: offsets of every mesh, then their count.
    let n = u32::from_le_bytes(bytes[bytes.len() - 4..].try_into().unwrap()) as usize;
    let w = if version == 4 { 8 } else { 4 };
    let offset = if index == 0 {
        0
    } else {
        if index >= n || n.saturating_mul(w) + 4 > bytes.len() {
            return Err(bad(&format!(
                "shape_index {index} but the file holds {n} meshes"
            )));
        }
        let at = bytes.len() - 4 - (n - index) * w;
        let mut o = [0u8; 8];
        o[..w].copy_from_slice(&bytes[at..at + w]);
        u64::from_le_bytes(o) as usize
    };
    if offset + 4 > bytes.len() {
        return Err(bad("a mesh offset lies outside the file"));
    }
    let mut data = Vec::new();
    flate2::read::ZlibDecoder::new(&bytes[offset + 4..])
        .take(MAX_FILE_BYTES)
        .read_to_end(&mut data)
        .map_err(|e| bad(&format!("zlib: {e}")))?;
    let mut r = Cursor { b: &data, at: 0 };
    let flags = r.u32().ok_or_else(|| bad("truncated"))?;
    if version == 4 {
        while r.u8().ok_or_else(|| bad("unterminated name"))? != 0 {}
    }
    let nv = r.u64().ok_or_else(|| bad("truncated"))?;
    let nt = r.u64().ok_or_else(|| bad("truncated"))?;
    check_counts(path, nv, nt, data.len() as u64)?;
    let double = flags & 0x2000 != 0;
    let mut reals = |k: u64| -> Option<Vec<f32>> {
        (0..k)
            .map(|_| {
                if double {
                    r.f64().map(|x| x as f32)
                } else {
                    r.f32()
                }
            })
            .collect()
    };
    let pos = reals(3 * nv).ok_or_else(|| bad("truncated positions"))?;
    let nrm = if flags & 0x1 != 0 {
        reals(3 * nv).ok_or_else(|| bad("truncated normals"))?
    } else {
        vec![]
    };
    let uv = if flags & 0x2 != 0 {
        reals(2 * nv).ok_or_else(|| bad("truncated uvs"))?
    } else {
        vec![]
    };
    if flags & 0x8 != 0 {
        reals(3 * nv).ok_or_else(|| bad("truncated colours"))?;
    }
    let wide = nv > u32::MAX as u64;
    let mut indices = Vec::with_capacity(nt as usize);
    for _ in 0..nt {
        let mut t = [0u32; 3];
        for x in &mut t {
            *x = if wide {
                r.u64().map(|v| v.min(u32::MAX as u64) as u32)
            } else {
                r.u32()
            }
            .ok_or_else(|| bad("truncated indices"))?;
        }
        indices.push(t);
    }
    let v3 = |v: &[f32]| {
        v.chunks_exact(3)
            .map(|c| Vec3::new(c[0], c[1], c[2]))
            .collect()
    };
    Ok(Mesh {
        name: path
            .file_stem()
            .map_or("serialized".into(), |s| s.to_string_lossy().into_owned()),
        positions: v3(&pos),
        normals: if flags & 0x10 != 0 { vec![] } else { v3(&nrm) },
        uvs: uv.chunks_exact(2).map(|c| Vec2::new(c[0], c[1])).collect(),
        indices,
        ..Default::default()
    })
}

struct Cursor<'a> {
    b: &'a [u8],
    at: usize,
}

impl Cursor<'_> {
    fn take<const N: usize>(&mut self) -> Option<[u8; N]> {
        let s = self.b.get(self.at..self.at + N)?;
        self.at += N;
        Some(s.try_into().unwrap())
    }
    fn u8(&mut self) -> Option<u8> {
        self.take::<1>().map(|b| b[0])
    }
    fn u32(&mut self) -> Option<u32> {
        self.take().map(u32::from_le_bytes)
    }
    fn u64(&mut self) -> Option<u64> {
        self.take().map(u64::from_le_bytes)
    }
    fn f32(&mut self) -> Option<f32> {
        self.take().map(f32::from_le_bytes)
    }
    fn f64(&mut self) -> Option<f64> {
        self.take().map(f64::from_le_bytes)
    }
}
