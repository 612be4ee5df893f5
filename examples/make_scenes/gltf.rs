//! A small glTF 2.0 writer (JSON + one .bin buffer), built on serde_json.
//!
//! Every attribute gets its own tightly packed buffer view (4-byte aligned), POSITION accessors
//! carry min/max, indices are u32, and `extensionsUsed` is collected from what was written.

use crate::geom::Mesh;
pub use crate::material::{Mat, Tex};
use glam::{Mat3, Quat, Vec2, Vec3};
use serde_json::{Value, json};
use std::collections::BTreeSet;
use std::path::Path;

#[derive(Default)]
pub struct Doc {
    bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
    meshes: Vec<Value>,
    nodes: Vec<Value>,
    materials: Vec<Value>,
    textures: Vec<Value>,
    images: Vec<String>,
    cameras: Vec<Value>,
    lights: Vec<Value>,
    ext_used: BTreeSet<String>,
}

fn collect_extensions(v: &Value, out: &mut BTreeSet<String>) {
    match v {
        Value::Object(o) => {
            for (k, x) in o {
                if k == "extensions"
                    && let Value::Object(e) = x
                {
                    out.extend(e.keys().cloned());
                }
                collect_extensions(x, out);
            }
        }
        Value::Array(a) => a.iter().for_each(|x| collect_extensions(x, out)),
        _ => {}
    }
}

/// Rotation that turns local -Z into `dir` with local +Y as close to `up` as possible.
pub fn look_rotation(dir: Vec3, up: Vec3) -> Quat {
    let f = dir.normalize();
    let r = f
        .cross(up)
        .try_normalize()
        .unwrap_or_else(|| f.any_orthonormal_vector());
    let u = r.cross(f);
    Quat::from_mat3(&Mat3::from_cols(r, u, -f)).normalize()
}

fn round(x: f32) -> f32 {
    // Keep the JSON short and stable: 6 significant digits.
    if x == 0.0 {
        return 0.0;
    }
    let p = 10f32.powi(5 - x.abs().log10().floor() as i32);
    (x * p).round() / p
}

/// Print floats as the shortest decimal that round-trips through f32 (0.8, not
/// 0.800000011920929); integers stay integers.
fn tidy_floats(v: &mut Value) {
    match v {
        Value::Number(n) if n.is_f64() => {
            let f = n.as_f64().unwrap() as f32;
            if let Some(m) = serde_json::Number::from_f64(format!("{f}").parse::<f64>().unwrap()) {
                *n = m;
            }
        }
        Value::Array(a) => a.iter_mut().for_each(tidy_floats),
        Value::Object(o) => o.values_mut().for_each(tidy_floats),
        _ => {}
    }
}

impl Doc {
    fn view(&mut self, bytes: &[u8], target: u32) -> usize {
        while self.bin.len() % 4 != 0 {
            self.bin.push(0);
        }
        let off = self.bin.len();
        self.bin.extend_from_slice(bytes);
        self.views.push(
            json!({ "buffer": 0, "byteOffset": off, "byteLength": bytes.len(), "target": target }),
        );
        self.views.len() - 1
    }

    fn float_accessor(&mut self, data: &[f32], comps: usize, ty: &str, minmax: bool) -> usize {
        let bytes: Vec<u8> = data.iter().flat_map(|f| f.to_le_bytes()).collect();
        let v = self.view(&bytes, 34962);
        let mut a = json!({ "bufferView": v, "componentType": 5126, "count": data.len() / comps, "type": ty });
        if minmax {
            let mut lo = vec![f32::INFINITY; comps];
            let mut hi = vec![f32::NEG_INFINITY; comps];
            for c in data.chunks(comps) {
                for k in 0..comps {
                    lo[k] = lo[k].min(c[k]);
                    hi[k] = hi[k].max(c[k]);
                }
            }
            a["min"] = json!(lo);
            a["max"] = json!(hi);
        }
        self.accessors.push(a);
        self.accessors.len() - 1
    }

    /// Write the vertex data of `m` once; returns the primitive's attribute/indices JSON.
    pub fn geometry(&mut self, m: &Mesh, tangents: bool) -> Value {
        assert!(
            crate::geom::winding_agrees(m),
            "winding disagrees with normals"
        );
        let p: Vec<f32> = m.pos.iter().flat_map(|v| v.to_array()).collect();
        let n: Vec<f32> = m.nrm.iter().flat_map(|v| v.to_array()).collect();
        let t: Vec<f32> = m.uv.iter().flat_map(|v| v.to_array()).collect();
        let pa = self.float_accessor(&p, 3, "VEC3", true);
        let na = self.float_accessor(&n, 3, "VEC3", false);
        let ta = self.float_accessor(&t, 2, "VEC2", false);
        let mut attrs = json!({ "POSITION": pa, "NORMAL": na, "TEXCOORD_0": ta });
        if tangents {
            let g: Vec<f32> = m.tangents().iter().flat_map(|v| v.to_array()).collect();
            attrs["TANGENT"] = json!(self.float_accessor(&g, 4, "VEC4", false));
        }
        let ib: Vec<u8> = m.idx.iter().flat_map(|i| i.to_le_bytes()).collect();
        let iv = self.view(&ib, 34963);
        self.accessors.push(json!({ "bufferView": iv, "componentType": 5125, "count": m.idx.len(), "type": "SCALAR" }));
        json!({ "attributes": attrs, "indices": self.accessors.len() - 1, "mode": 4 })
    }

    pub fn material(&mut self, m: &Mat) -> usize {
        let j = m.json();
        collect_extensions(&j, &mut self.ext_used);
        self.materials.push(j);
        self.materials.len() - 1
    }

    /// A texture from an image file in the scene folder (deduplicated by uri); one shared
    /// repeat/linear sampler.
    pub fn texture(&mut self, uri: &str) -> Tex {
        let img = match self.images.iter().position(|u| u == uri) {
            Some(i) => i,
            None => {
                self.images.push(uri.to_string());
                self.images.len() - 1
            }
        };
        self.textures.push(json!({ "sampler": 0, "source": img }));
        Tex {
            index: self.textures.len() - 1,
            scale: Vec2::ONE,
            offset: Vec2::ZERO,
            rotation: 0.0,
        }
    }

    /// A mesh of one or more primitives (geometry JSON from [`Doc::geometry`], material).
    pub fn mesh(&mut self, name: &str, prims: &[(Value, usize)]) -> usize {
        let p: Vec<Value> = prims
            .iter()
            .map(|(g, mat)| {
                let mut g = g.clone();
                g["material"] = json!(mat);
                g
            })
            .collect();
        self.meshes.push(json!({ "name": name, "primitives": p }));
        self.meshes.len() - 1
    }

    /// Convenience: one mesh, one material, a node at the origin.
    pub fn object(&mut self, name: &str, m: &Mesh, mat: usize, tangents: bool) -> usize {
        let g = self.geometry(m, tangents);
        let mesh = self.mesh(name, &[(g, mat)]);
        self.node(json!({ "name": name, "mesh": mesh }))
    }

    pub fn node(&mut self, n: Value) -> usize {
        collect_extensions(&n, &mut self.ext_used);
        self.nodes.push(n);
        self.nodes.len() - 1
    }

    pub fn node_at(&mut self, name: &str, mesh: usize, t: Vec3) -> usize {
        self.node(json!({ "name": name, "mesh": mesh, "translation": [t.x, t.y, t.z] }))
    }

    fn trs(t: Vec3, r: Quat) -> (Value, Value) {
        (
            json!([round(t.x), round(t.y), round(t.z)]),
            json!([round(r.x), round(r.y), round(r.z), round(r.w)]),
        )
    }

    /// A perspective camera at `eye` looking at `target` (+Y up).
    pub fn camera(
        &mut self,
        name: &str,
        eye: Vec3,
        target: Vec3,
        yfov_deg: f32,
        aspect: f32,
    ) -> usize {
        self.cameras.push(json!({
            "name": name,
            "type": "perspective",
            "perspective": { "yfov": yfov_deg.to_radians(), "aspectRatio": aspect, "znear": 0.05, "zfar": 100.0 }
        }));
        let (t, r) = Self::trs(eye, look_rotation(target - eye, Vec3::Y));
        let c = self.cameras.len() - 1;
        self.node(json!({ "name": name, "camera": c, "translation": t, "rotation": r }))
    }

    fn light(&mut self, name: &str, l: Value, pos: Vec3, dir: Vec3) -> usize {
        let mut l = l;
        l["name"] = json!(name);
        self.lights.push(l);
        let i = self.lights.len() - 1;
        let (t, r) = Self::trs(
            pos,
            look_rotation(dir, if dir.y.abs() > 0.99 { Vec3::Z } else { Vec3::Y }),
        );
        self.node(json!({
            "name": name, "translation": t, "rotation": r,
            "extensions": { "KHR_lights_punctual": { "light": i } }
        }))
    }

    /// A point light; `candela` is its luminous intensity (glTF units).
    pub fn point_light(&mut self, name: &str, pos: Vec3, color: [f32; 3], candela: f32) -> usize {
        self.light(
            name,
            json!({ "type": "point", "color": color, "intensity": candela }),
            pos,
            -Vec3::Y,
        )
    }

    /// A directional light travelling along `dir`; `lux` is its illuminance (glTF units).
    /// The node's position does not matter to renderers (it helps editors show it).
    pub fn directional_light(
        &mut self,
        name: &str,
        pos: Vec3,
        dir: Vec3,
        color: [f32; 3],
        lux: f32,
    ) -> usize {
        self.light(
            name,
            json!({ "type": "directional", "color": color, "intensity": lux }),
            pos,
            dir,
        )
    }

    /// A spot light pointing along `dir`; cone half-angles in degrees.
    pub fn spot_light(
        &mut self,
        name: &str,
        pos: Vec3,
        dir: Vec3,
        color: [f32; 3],
        candela: f32,
        inner: f32,
        outer: f32,
    ) -> usize {
        let spot =
            json!({ "innerConeAngle": inner.to_radians(), "outerConeAngle": outer.to_radians() });
        self.light(
            name,
            json!({ "type": "spot", "color": color, "intensity": candela, "spot": spot }),
            pos,
            dir,
        )
    }

    /// Write `<stem>.gltf` and `<stem>.bin` into `dir`; all nodes are roots of scene 0.
    pub fn write(&self, dir: &Path, stem: &str) -> std::io::Result<()> {
        let mut root = json!({
            "asset": { "version": "2.0", "generator": "epbr make_scenes" },
            "scene": 0,
            "scenes": [{ "name": stem, "nodes": (0..self.nodes.len()).collect::<Vec<_>>() }],
            "nodes": self.nodes,
            "meshes": self.meshes,
            "materials": self.materials,
            "accessors": self.accessors,
            "bufferViews": self.views,
            "buffers": [{ "uri": format!("{stem}.bin"), "byteLength": self.bin.len() }],
        });
        if !self.textures.is_empty() {
            root["textures"] = json!(self.textures);
            root["images"] = json!(
                self.images
                    .iter()
                    .map(|u| json!({ "uri": u }))
                    .collect::<Vec<_>>()
            );
            root["samplers"] =
                json!([{ "magFilter": 9729, "minFilter": 9987, "wrapS": 10497, "wrapT": 10497 }]);
        }
        if !self.cameras.is_empty() {
            root["cameras"] = json!(self.cameras);
        }
        let mut used = self.ext_used.clone();
        if !self.lights.is_empty() {
            root["extensions"] = json!({ "KHR_lights_punctual": { "lights": self.lights } });
            used.insert("KHR_lights_punctual".into());
        }
        if !used.is_empty() {
            root["extensionsUsed"] = json!(used.iter().collect::<Vec<_>>());
        }
        tidy_floats(&mut root);
        std::fs::write(
            dir.join(format!("{stem}.gltf")),
            serde_json::to_string_pretty(&root)? + "\n",
        )?;
        std::fs::write(dir.join(format!("{stem}.bin")), &self.bin)
    }
}
