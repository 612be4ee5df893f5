//! Helpers shared by the loader tests: scratch folders, a tiny glTF writer (JSON + .bin or
//! GLB) and image writers. Test data is generated, so no test reads anything outside the
//! project.
#![allow(dead_code)]

use serde_json::{Value, json};
use std::path::{Path, PathBuf};

/// A fresh, empty scratch folder for one test.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("epbr-loader-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Builds a glTF document and its binary buffer.
pub struct Gltf {
    pub json: Value,
    pub bin: Vec<u8>,
}

impl Gltf {
    pub fn new() -> Self {
        Gltf {
            json: json!({
                "asset": {"version": "2.0"},
                "scene": 0,
                "scenes": [{"nodes": []}],
                "nodes": [], "meshes": [], "accessors": [], "bufferViews": [],
                "materials": [], "textures": [], "images": [], "samplers": [], "cameras": []
            }),
            bin: Vec::new(),
        }
    }

    fn push(&mut self, key: &str, v: Value) -> usize {
        let a = self.json[key].as_array_mut().unwrap();
        a.push(v);
        a.len() - 1
    }

    fn view(&mut self, bytes: &[u8]) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let offset = self.bin.len();
        self.bin.extend_from_slice(bytes);
        self.push(
            "bufferViews",
            json!({"buffer": 0, "byteOffset": offset, "byteLength": bytes.len()}),
        )
    }

    /// Float accessor of `comps` components (VEC2/VEC3/VEC4); returns its index.
    pub fn floats(&mut self, data: &[f32], comps: usize) -> usize {
        let bytes: Vec<u8> = data.iter().flat_map(|f| f.to_le_bytes()).collect();
        let view = self.view(&bytes);
        let ty = ["", "SCALAR", "VEC2", "VEC3", "VEC4"][comps];
        let mut acc = json!({"bufferView": view, "componentType": 5126, "count": data.len() / comps, "type": ty});
        if comps == 3 {
            let mut lo = [f32::INFINITY; 3];
            let mut hi = [f32::NEG_INFINITY; 3];
            for c in data.chunks(3) {
                for i in 0..3 {
                    if c[i].is_finite() {
                        lo[i] = lo[i].min(c[i]);
                        hi[i] = hi[i].max(c[i]);
                    }
                }
            }
            let fix = |v: [f32; 3]| v.map(|x| if x.is_finite() { x } else { 0.0 });
            acc["min"] = json!(fix(lo));
            acc["max"] = json!(fix(hi));
        }
        self.push("accessors", acc)
    }

    /// An accessor over raw `bytes` (its own buffer view, with `stride` if given); `acc` holds
    /// everything but `bufferView`. Returns the accessor index.
    pub fn raw_accessor(&mut self, bytes: &[u8], stride: Option<usize>, mut acc: Value) -> usize {
        let view = self.view(bytes);
        if let Some(s) = stride {
            self.json["bufferViews"][view]["byteStride"] = json!(s);
        }
        acc["bufferView"] = json!(view);
        self.push("accessors", acc)
    }

    pub fn indices(&mut self, idx: &[u16]) -> usize {
        let bytes: Vec<u8> = idx.iter().flat_map(|i| i.to_le_bytes()).collect();
        let view = self.view(&bytes);
        self.push("accessors", json!({"bufferView": view, "componentType": 5123, "count": idx.len(), "type": "SCALAR"}))
    }

    /// A mesh of one primitive; returns the mesh index.
    pub fn mesh(&mut self, prim: Value) -> usize {
        self.push("meshes", json!({"primitives": [prim]}))
    }

    /// A node; `root` puts it in the default scene.
    pub fn node(&mut self, node: Value, root: bool) -> usize {
        let i = self.push("nodes", node);
        if root {
            self.json["scenes"][0]["nodes"]
                .as_array_mut()
                .unwrap()
                .push(json!(i));
        }
        i
    }

    pub fn material(&mut self, m: Value) -> usize {
        self.push("materials", m)
    }

    /// A texture of image file `uri` with an optional sampler.
    pub fn texture(&mut self, uri: &str, sampler: Option<Value>) -> usize {
        let image = self.push("images", json!({"uri": uri}));
        let mut t = json!({"source": image});
        if let Some(s) = sampler {
            t["sampler"] = json!(self.push("samplers", s));
        }
        self.push("textures", t)
    }

    pub fn camera(&mut self, c: Value) -> usize {
        self.push("cameras", c)
    }

    pub fn extension(&mut self, name: &str, required: bool) {
        let key = if required {
            "extensionsRequired"
        } else {
            "extensionsUsed"
        };
        if self.json.get(key).is_none() {
            self.json[key] = json!([]);
        }
        self.json[key].as_array_mut().unwrap().push(json!(name));
    }

    /// A unit right triangle in the z = 0 plane facing +Z, indexed; returns its mesh.
    pub fn triangle(&mut self, material: Option<usize>) -> usize {
        let pos = self.floats(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0], 3);
        let idx = self.indices(&[0, 1, 2]);
        let mut prim = json!({"attributes": {"POSITION": pos}, "indices": idx});
        if let Some(m) = material {
            prim["material"] = json!(m);
        }
        self.mesh(prim)
    }

    fn finished_json(&self, buffer: Value) -> Value {
        let mut j = self.json.clone();
        j["buffers"] = json!([buffer]);
        j
    }

    /// Write `<name>.gltf` and `<name>.bin` into `dir`; returns the .gltf path.
    pub fn write(&self, dir: &Path, name: &str) -> PathBuf {
        std::fs::write(dir.join(format!("{name}.bin")), &self.bin).unwrap();
        let j =
            self.finished_json(json!({"byteLength": self.bin.len(), "uri": format!("{name}.bin")}));
        let p = dir.join(format!("{name}.gltf"));
        std::fs::write(&p, serde_json::to_vec_pretty(&j).unwrap()).unwrap();
        p
    }

    /// The same document as a GLB container.
    pub fn glb(&self) -> Vec<u8> {
        let j = self.finished_json(json!({"byteLength": self.bin.len()}));
        let mut js = serde_json::to_vec(&j).unwrap();
        while !js.len().is_multiple_of(4) {
            js.push(b' ');
        }
        let mut bin = self.bin.clone();
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
        let total = 12 + 8 + js.len() + 8 + bin.len();
        let mut out = Vec::new();
        out.extend_from_slice(b"glTF");
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&(total as u32).to_le_bytes());
        out.extend_from_slice(&(js.len() as u32).to_le_bytes());
        out.extend_from_slice(b"JSON");
        out.extend_from_slice(&js);
        out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&bin);
        out
    }
}

/// Write an 8-bit RGBA PNG of `w` x `h` pixels given row-major.
pub fn png8(path: &Path, w: u32, h: u32, px: &[[u8; 4]]) {
    let img = image::RgbaImage::from_fn(w, h, |x, y| image::Rgba(px[(y * w + x) as usize]));
    img.save(path).unwrap();
}

/// Write a 16-bit RGB PNG.
pub fn png16(path: &Path, w: u32, h: u32, px: &[[u16; 3]]) {
    let img: image::ImageBuffer<image::Rgb<u16>, Vec<u16>> =
        image::ImageBuffer::from_fn(w, h, |x, y| image::Rgb(px[(y * w + x) as usize]));
    img.save(path).unwrap();
}

/// Write a float RGB EXR.
pub fn exr(path: &Path, w: usize, h: usize, f: impl Fn(usize, usize) -> [f32; 3] + Sync) {
    exr::prelude::write_rgb_file(path, w, h, |x, y| {
        let c = f(x, y);
        (c[0], c[1], c[2])
    })
    .unwrap();
}

/// Standard base64 with padding (for data: URIs).
pub fn base64_encode(b: &[u8]) -> String {
    const A: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::new();
    for c in b.chunks(3) {
        let n = (c[0] as u32) << 16
            | (*c.get(1).unwrap_or(&0) as u32) << 8
            | *c.get(2).unwrap_or(&0) as u32;
        for i in 0..4 {
            if i <= c.len() {
                s.push(A[(n >> (18 - 6 * i) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}
