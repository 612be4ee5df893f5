//! Binary PLY, the mesh format the exporters write (Mitsuba reads it; so does our reader).

use crate::scene::Mesh;

/// Binary little-endian PLY of a mesh (positions, normals and uvs when present).
pub fn ply_bytes(m: &Mesh) -> Vec<u8> {
    let (n, uv) = (!m.normals.is_empty(), !m.uvs.is_empty());
    let mut h = format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\n",
        m.positions.len()
    );
    if n {
        h += "property float nx\nproperty float ny\nproperty float nz\n";
    }
    if uv {
        h += "property float u\nproperty float v\n";
    }
    h += &format!(
        "element face {}\nproperty list uchar int vertex_indices\nend_header\n",
        m.indices.len()
    );
    let mut b = h.into_bytes();
    for i in 0..m.positions.len() {
        let mut put = |x: f32| b.extend_from_slice(&x.to_le_bytes());
        m.positions[i].to_array().into_iter().for_each(&mut put);
        if n {
            m.normals[i].to_array().into_iter().for_each(&mut put);
        }
        if uv {
            m.uvs[i].to_array().into_iter().for_each(&mut put);
        }
    }
    for t in &m.indices {
        b.push(3);
        for i in t {
            b.extend_from_slice(&(*i as i32).to_le_bytes());
        }
    }
    b
}
