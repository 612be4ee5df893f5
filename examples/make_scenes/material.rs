//! glTF materials and texture references as the scenes write them (core metallic-roughness
//! plus KHR_materials_transmission, _ior, _specular, _emissive_strength, KHR_texture_transform).

use glam::{Vec2, Vec3, Vec4};
use serde_json::{Map, Value, json};

/// A texture reference with an optional `KHR_texture_transform`.
#[derive(Clone, Copy, Debug)]
pub struct Tex {
    pub index: usize,
    pub scale: Vec2,
    pub offset: Vec2,
    pub rotation: f32,
}

impl Tex {
    pub fn tiled(self, sx: f32, sy: f32) -> Tex {
        Tex {
            scale: Vec2::new(sx, sy),
            ..self
        }
    }
    pub fn rotated(self, r: f32) -> Tex {
        Tex {
            rotation: r,
            ..self
        }
    }
    pub(crate) fn json(&self) -> Value {
        let mut o = json!({ "index": self.index });
        if self.scale != Vec2::ONE || self.offset != Vec2::ZERO || self.rotation != 0.0 {
            let mut t = Map::new();
            t.insert("scale".into(), json!([self.scale.x, self.scale.y]));
            if self.offset != Vec2::ZERO {
                t.insert("offset".into(), json!([self.offset.x, self.offset.y]));
            }
            if self.rotation != 0.0 {
                t.insert("rotation".into(), json!(self.rotation));
            }
            o["extensions"] = json!({ "KHR_texture_transform": t });
        }
        o
    }
}

/// An ePBR material as glTF writes it (core metallic-roughness plus the KHR extensions).
#[derive(Clone, Debug)]
pub struct Mat {
    pub name: String,
    pub base: Vec4,
    pub base_tex: Option<Tex>,
    pub metallic: f32,
    pub roughness: f32,
    pub mr_tex: Option<Tex>,
    pub normal_tex: Option<Tex>,
    pub normal_scale: f32,
    pub emissive: Vec3,
    pub emissive_tex: Option<Tex>,
    pub emissive_strength: f32,
    pub transmission: f32,
    pub transmission_tex: Option<Tex>,
    pub ior: Option<f32>,
    pub specular: Option<f32>,
    pub specular_tex: Option<Tex>,
    pub double_sided: bool,
    /// `alphaMode: MASK` with this `alphaCutoff` (the base colour texture's A is the coverage).
    pub alpha_mask: Option<f32>,
}

impl Mat {
    pub fn new(name: &str, rgb: [f32; 3], roughness: f32, metallic: f32) -> Mat {
        Mat {
            name: name.to_string(),
            base: Vec3::from(rgb).extend(1.0),
            base_tex: None,
            metallic,
            roughness,
            mr_tex: None,
            normal_tex: None,
            normal_scale: 1.0,
            emissive: Vec3::ZERO,
            emissive_tex: None,
            emissive_strength: 1.0,
            transmission: 0.0,
            transmission_tex: None,
            ior: None,
            specular: None,
            specular_tex: None,
            double_sided: false,
            alpha_mask: None,
        }
    }

    /// Thin glass: white (ePBR glass does not tint), transmission 1, ior 1.5.
    pub fn glass(name: &str, roughness: f32) -> Mat {
        let mut m = Mat::new(name, [1.0; 3], roughness, 0.0);
        m.transmission = 1.0;
        m.ior = Some(1.5);
        m.double_sided = true;
        m
    }

    /// An emitter of radiance `rgb` (split into a factor <= 1 and an emissive strength).
    pub fn emitter(name: &str, radiance: [f32; 3]) -> Mat {
        let mut m = Mat::new(name, [0.8; 3], 1.0, 0.0);
        let r = Vec3::from(radiance);
        let s = r.max_element().max(1.0);
        m.emissive = r / s;
        m.emissive_strength = s;
        m
    }

    pub(crate) fn json(&self) -> Value {
        let mut pbr = json!({
            "baseColorFactor": [self.base.x, self.base.y, self.base.z, self.base.w],
            "metallicFactor": self.metallic,
            "roughnessFactor": self.roughness,
        });
        if let Some(t) = &self.base_tex {
            pbr["baseColorTexture"] = t.json();
        }
        if let Some(t) = &self.mr_tex {
            pbr["metallicRoughnessTexture"] = t.json();
        }
        let mut m = json!({ "name": self.name, "pbrMetallicRoughness": pbr });
        if self.double_sided {
            m["doubleSided"] = json!(true);
        }
        if let Some(cutoff) = self.alpha_mask {
            m["alphaMode"] = json!("MASK");
            m["alphaCutoff"] = json!(cutoff);
        }
        if let Some(t) = &self.normal_tex {
            let mut j = t.json();
            if self.normal_scale != 1.0 {
                j["scale"] = json!(self.normal_scale);
            }
            m["normalTexture"] = j;
        }
        if self.emissive != Vec3::ZERO {
            m["emissiveFactor"] = json!([self.emissive.x, self.emissive.y, self.emissive.z]);
        }
        if let Some(t) = &self.emissive_tex {
            m["emissiveTexture"] = t.json();
        }
        let mut ext = Map::new();
        if self.emissive_strength != 1.0 {
            ext.insert(
                "KHR_materials_emissive_strength".into(),
                json!({ "emissiveStrength": self.emissive_strength }),
            );
        }
        if self.transmission > 0.0 {
            let mut t = json!({ "transmissionFactor": self.transmission });
            if let Some(tx) = &self.transmission_tex {
                t["transmissionTexture"] = tx.json();
            }
            ext.insert("KHR_materials_transmission".into(), t);
        }
        if let Some(ior) = self.ior {
            ext.insert("KHR_materials_ior".into(), json!({ "ior": ior }));
        }
        if self.specular.is_some() || self.specular_tex.is_some() {
            let mut s = json!({ "specularFactor": self.specular.unwrap_or(1.0) });
            if let Some(tx) = &self.specular_tex {
                s["specularTexture"] = tx.json();
            }
            ext.insert("KHR_materials_specular".into(), s);
        }
        if !ext.is_empty() {
            m["extensions"] = Value::Object(ext);
        }
        m
    }
}
