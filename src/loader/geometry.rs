//! Format-independent mesh work: baking a transform into a mesh, dropping triangles the
//! renderer cannot use (an index past the vertices, a NaN/infinite position, zero area), and
//! generating tangents for normal mapping.
//!
//! Missing normals are *not* invented: an empty `Mesh::normals` means flat shading with the
//! geometric normal, which is what glTF asks for ("flat normals") and what an OBJ without `vn`
//! means. Tangents are generated per vertex from the UVs when a normal map needs them.

use crate::scene::Mesh;
use glam::{Mat3, Mat4, Vec2, Vec3, Vec4};

/// Triangles dropped by [`clean`], by reason.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Dropped {
    pub bad_index: usize,
    pub non_finite: usize,
    pub degenerate: usize,
}

impl Dropped {
    pub fn total(&self) -> usize {
        self.bad_index + self.non_finite + self.degenerate
    }

    pub fn add(&mut self, o: Dropped) {
        self.bad_index += o.bad_index;
        self.non_finite += o.non_finite;
        self.degenerate += o.degenerate;
    }

    /// A warning sentence for `what` (a mesh or file), or `None` when nothing was dropped.
    pub fn warning(&self, what: &str) -> Option<String> {
        (self.total() > 0).then(|| {
            format!(
                "{what}: dropped {} triangle(s): {} with an index past the vertex count, {} with a NaN or infinite position, {} degenerate (zero area)",
                self.total(),
                self.bad_index,
                self.non_finite,
                self.degenerate
            )
        })
    }
}

/// Bake `m` into the mesh. A mirroring transform (negative determinant) reverses the winding
/// so the front face stays on the side the file meant.
pub fn transform(mesh: &mut Mesh, m: &Mat4) {
    if *m == Mat4::IDENTITY {
        return;
    }
    let m3 = Mat3::from_mat4(*m);
    let det = m3.determinant();
    for p in &mut mesh.positions {
        *p = m.transform_point3(*p);
    }
    if det.is_finite() && det != 0.0 {
        let nm = m3.inverse().transpose();
        for n in &mut mesh.normals {
            *n = (nm * *n).normalize_or_zero();
        }
    } else {
        mesh.normals.clear();
    }
    let sign = if det < 0.0 { -1.0 } else { 1.0 };
    for t in &mut mesh.tangents {
        *t = (m3 * t.truncate()).normalize_or_zero().extend(t.w * sign);
    }
    if det < 0.0 {
        for tri in &mut mesh.indices {
            tri.swap(1, 2);
        }
    }
}

/// Drop unusable triangles, remove vertices no triangle uses, and repair per-vertex data:
/// attributes whose length does not match the positions are removed, invalid normals are
/// replaced by the area-weighted normal of the faces around the vertex, non-finite UVs become
/// zero, and an invalid tangent removes all tangents (they are regenerated if needed).
pub fn clean(mesh: &mut Mesh) -> Dropped {
    let n = mesh.positions.len();
    for (len, clear) in [
        (mesh.normals.len(), 0),
        (mesh.uvs.len(), 1),
        (mesh.uvs1.len(), 2),
        (mesh.tangents.len(), 3),
    ] {
        if len != 0 && len != n {
            match clear {
                0 => mesh.normals.clear(),
                1 => mesh.uvs.clear(),
                2 => mesh.uvs1.clear(),
                _ => mesh.tangents.clear(),
            }
        }
    }

    // Step 1: keep the triangles that have three distinct valid vertices and an area.
    let mut dropped = Dropped::default();
    let positions = &mesh.positions;
    mesh.indices.retain(|&[a, b, c]| {
        let (a, b, c) = (a as usize, b as usize, c as usize);
        if a >= n || b >= n || c >= n {
            dropped.bad_index += 1;
            return false;
        }
        let (pa, pb, pc) = (positions[a], positions[b], positions[c]);
        if !(pa.is_finite() && pb.is_finite() && pc.is_finite()) {
            dropped.non_finite += 1;
            return false;
        }
        let cross = (pb - pa).cross(pc - pa);
        let scale = (pb - pa).length_squared().max((pc - pa).length_squared());
        if a == b
            || b == c
            || a == c
            || cross.length_squared().partial_cmp(&(1e-14 * scale * scale))
                != Some(std::cmp::Ordering::Greater)
            || !cross.is_finite()
        {
            dropped.degenerate += 1;
            return false;
        }
        true
    });

    // Step 2: compact the vertices (keeping their order).
    let mut used = vec![false; n];
    for tri in &mesh.indices {
        for &i in tri {
            used[i as usize] = true;
        }
    }
    let mut remap = vec![u32::MAX; n];
    let mut next = 0u32;
    for (r, &u) in remap.iter_mut().zip(&used) {
        if u {
            *r = next;
            next += 1;
        }
    }
    for tri in &mut mesh.indices {
        for i in tri.iter_mut() {
            *i = remap[*i as usize];
        }
    }
    if (next as usize) < n {
        fn compact<T: Copy>(v: &mut Vec<T>, remap: &[u32], count: usize) {
            if v.is_empty() {
                return;
            }
            let mut out = vec![v[0]; count];
            for (old, &new) in remap.iter().enumerate() {
                if new != u32::MAX {
                    out[new as usize] = v[old];
                }
            }
            *v = out;
        }
        let count = next as usize;
        compact(&mut mesh.positions, &remap, count);
        compact(&mut mesh.normals, &remap, count);
        compact(&mut mesh.uvs, &remap, count);
        compact(&mut mesh.uvs1, &remap, count);
        compact(&mut mesh.tangents, &remap, count);
    }

    // Step 3: repair per-vertex attributes.
    for uv in mesh.uvs.iter_mut().chain(mesh.uvs1.iter_mut()) {
        if !uv.is_finite() {
            *uv = Vec2::ZERO;
        }
    }
    if !mesh.normals.is_empty() {
        let mut fallback: Option<Vec<Vec3>> = None;
        for i in 0..mesh.normals.len() {
            let nrm = mesh.normals[i];
            let ok = nrm.is_finite() && nrm.length_squared() > 1e-20;
            if ok {
                mesh.normals[i] = nrm.normalize();
            } else {
                let f = fallback.get_or_insert_with(|| area_weighted_normals(mesh));
                mesh.normals[i] = f[i];
            }
        }
    }
    if mesh
        .tangents
        .iter()
        .any(|t| !t.is_finite() || t.truncate().length_squared() < 1e-20)
    {
        mesh.tangents.clear();
    } else {
        for t in &mut mesh.tangents {
            let w = if t.w < 0.0 { -1.0 } else { 1.0 };
            *t = t.truncate().normalize().extend(w);
        }
    }
    dropped
}

/// Per-vertex normals as the area-weighted mean of the adjacent faces' normals.
pub fn area_weighted_normals(mesh: &Mesh) -> Vec<Vec3> {
    let mut acc = vec![Vec3::ZERO; mesh.positions.len()];
    for &[a, b, c] in &mesh.indices {
        let (pa, pb, pc) = (
            mesh.positions[a as usize],
            mesh.positions[b as usize],
            mesh.positions[c as usize],
        );
        let n = (pb - pa).cross(pc - pa); // length = twice the area: the weight
        for i in [a, b, c] {
            acc[i as usize] += n;
        }
    }
    acc.into_iter()
        .map(|n| n.try_normalize().unwrap_or(Vec3::Z))
        .collect()
}

/// Give every triangle its own three vertices (so per-face data can be stored per vertex).
fn unweld(mesh: &mut Mesh) {
    fn spread<T: Copy>(v: &[T], idx: &[[u32; 3]]) -> Vec<T> {
        if v.is_empty() {
            return Vec::new();
        }
        idx.iter().flat_map(|t| t.map(|i| v[i as usize])).collect()
    }
    mesh.positions = spread(&mesh.positions, &mesh.indices);
    mesh.normals = spread(&mesh.normals, &mesh.indices);
    mesh.uvs = spread(&mesh.uvs, &mesh.indices);
    mesh.uvs1 = spread(&mesh.uvs1, &mesh.indices);
    mesh.tangents = spread(&mesh.tangents, &mesh.indices);
    for (i, tri) in mesh.indices.iter_mut().enumerate() {
        let b = 3 * i as u32;
        *tri = [b, b + 1, b + 2];
    }
}

/// Generate per-vertex tangents (xyz, handedness w) from texture-coordinate set `set`, in the
/// spirit of MikkTSpace: per-triangle tangents from the UV derivatives, summed per vertex
/// (weighted by the triangle's size), made orthogonal to the vertex normal. The bitangent
/// direction is toward decreasing v (glTF's UV origin is the top-left, and normal maps have
/// +Y up), so `bitangent = cross(normal, tangent) * w` as glTF defines it.
///
/// A flat-shaded mesh (no normals) is first unwelded and given its face normals. Returns
/// false when the UV set is missing.
pub fn generate_tangents(mesh: &mut Mesh, set: u32) -> bool {
    let uv_len = if set == 1 {
        mesh.uvs1.len()
    } else {
        mesh.uvs.len()
    };
    if uv_len != mesh.positions.len() || mesh.positions.is_empty() {
        return false;
    }
    if mesh.normals.is_empty() {
        unweld(mesh);
        let mut normals = vec![Vec3::Z; mesh.positions.len()];
        for &[a, b, c] in &mesh.indices {
            let (pa, pb, pc) = (
                mesh.positions[a as usize],
                mesh.positions[b as usize],
                mesh.positions[c as usize],
            );
            let n = (pb - pa).cross(pc - pa).try_normalize().unwrap_or(Vec3::Z);
            for i in [a, b, c] {
                normals[i as usize] = n;
            }
        }
        mesh.normals = normals;
    }
    let uvs = if set == 1 { &mesh.uvs1 } else { &mesh.uvs };
    let nv = mesh.positions.len();
    let (mut tan, mut bit) = (vec![Vec3::ZERO; nv], vec![Vec3::ZERO; nv]);
    for &[a, b, c] in &mesh.indices {
        let (a, b, c) = (a as usize, b as usize, c as usize);
        let e1 = mesh.positions[b] - mesh.positions[a];
        let e2 = mesh.positions[c] - mesh.positions[a];
        // v is negated: the bitangent points toward decreasing glTF v (image up).
        let d1 = (uvs[b] - uvs[a]) * Vec2::new(1.0, -1.0);
        let d2 = (uvs[c] - uvs[a]) * Vec2::new(1.0, -1.0);
        let det = d1.x * d2.y - d2.x * d1.y;
        if det.abs().partial_cmp(&1e-20) != Some(std::cmp::Ordering::Greater) {
            continue;
        }
        let r = 1.0 / det;
        let t = (e1 * d2.y - e2 * d1.y) * r;
        let bt = (e2 * d1.x - e1 * d2.x) * r;
        if !(t.is_finite() && bt.is_finite()) {
            continue;
        }
        // Weight by area: normalise the per-triangle vectors, scale by the area.
        let area = e1.cross(e2).length();
        for i in [a, b, c] {
            tan[i] += t.normalize_or_zero() * area;
            bit[i] += bt.normalize_or_zero() * area;
        }
    }
    mesh.tangents = (0..nv)
        .map(|i| {
            let n = mesh.normals[i];
            let t = tan[i] - n * n.dot(tan[i]);
            let t = t
                .try_normalize()
                .unwrap_or_else(|| n.any_orthonormal_vector());
            let w = if n.cross(t).dot(bit[i]) < 0.0 {
                -1.0
            } else {
                1.0
            };
            Vec4::new(t.x, t.y, t.z, w)
        })
        .collect();
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad() -> Mesh {
        Mesh {
            positions: vec![
                Vec3::ZERO,
                Vec3::X,
                Vec3::new(1.0, 1.0, 0.0),
                Vec3::Y,
                Vec3::splat(9.0),
            ],
            uvs: vec![
                Vec2::new(0.0, 1.0),
                Vec2::new(1.0, 1.0),
                Vec2::new(1.0, 0.0),
                Vec2::new(0.0, 0.0),
                Vec2::ZERO,
            ],
            indices: vec![[0, 1, 2], [0, 2, 3]],
            ..Default::default()
        }
    }

    #[test]
    fn clean_drops_and_compacts() {
        let mut m = quad();
        m.positions.push(Vec3::NAN);
        m.uvs.push(Vec2::ZERO);
        m.indices
            .extend([[0, 1, 5], [0, 0, 1], [0, 1, 9], [0, 1, 1]]);
        let d = clean(&mut m);
        assert_eq!(
            d,
            Dropped {
                bad_index: 1,
                non_finite: 1,
                degenerate: 2
            }
        );
        assert_eq!(m.positions.len(), 4);
        assert_eq!(m.uvs.len(), 4);
    }

    #[test]
    fn tangents_follow_u_and_image_up() {
        let mut m = quad();
        clean(&mut m);
        assert!(generate_tangents(&mut m, 0));
        for t in &m.tangents {
            assert!((t.truncate() - Vec3::X).length() < 1e-5, "{t}");
            // bitangent = cross(n, t) * w = +Y, toward decreasing v here
            let n = m.normals[0];
            assert!((n.cross(t.truncate()) * t.w - Vec3::Y).length() < 1e-5);
        }
    }

    #[test]
    fn mirror_flips_winding() {
        let mut m = quad();
        transform(&mut m, &Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0)));
        let [a, b, c] = m.indices[0];
        let n = (m.positions[b as usize] - m.positions[a as usize])
            .cross(m.positions[c as usize] - m.positions[a as usize]);
        assert!(n.z > 0.0);
    }
}
