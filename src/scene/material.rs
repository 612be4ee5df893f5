//! Materials: the ePBR parameters as glTF describes them (factors times textures), and their
//! evaluation at a surface point into the plain numbers the BSDF takes.

use crate::bsdf::BsdfParams;
use crate::scene::Texture;
use glam::{Vec2, Vec3, Vec4};

/// A texture reference with its texture-coordinate set and `KHR_texture_transform`.
#[derive(Clone, Debug, PartialEq)]
pub struct TexRef {
    pub texture: u32,
    pub texcoord: u32,
    /// UV transform, applied as `uv' = offset + R(rotation) * (scale * uv)` (glTF order).
    pub offset: Vec2,
    pub rotation: f32,
    pub scale: Vec2,
}

impl TexRef {
    pub fn new(texture: u32) -> Self {
        TexRef {
            texture,
            texcoord: 0,
            offset: Vec2::ZERO,
            rotation: 0.0,
            scale: Vec2::ONE,
        }
    }

    #[inline]
    pub fn transform_uv(&self, uv: Vec2) -> Vec2 {
        if self.rotation == 0.0 && self.scale == Vec2::ONE && self.offset == Vec2::ZERO {
            return uv;
        }
        let s = uv * self.scale;
        let (sn, cs) = self.rotation.sin_cos();
        // glTF's KHR_texture_transform rotation matrix (counter-clockwise in UV space).
        self.offset + Vec2::new(cs * s.x + sn * s.y, -sn * s.x + cs * s.y)
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum AlphaMode {
    #[default]
    Opaque,
    /// Cut-out: a hit counts where alpha >= cutoff.
    Mask(f32),
    /// Stochastic coverage: a hit counts with probability alpha.
    Blend,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    pub name: String,
    /// Base colour factor, linear RGB, and its alpha.
    pub base_color: Vec4,
    pub base_color_tex: Option<TexRef>,
    pub roughness: f32,
    pub metallic: f32,
    /// Metallic (B) and roughness (G) texture.
    pub metallic_roughness_tex: Option<TexRef>,
    pub transmission: f32,
    /// Transmission texture (R channel).
    pub transmission_tex: Option<TexRef>,
    pub ior: f32,
    /// Specular weight k_s (`KHR_materials_specular` specularFactor); 1 by default.
    pub specular: f32,
    /// Specular texture (A channel).
    pub specular_tex: Option<TexRef>,
    pub normal_tex: Option<TexRef>,
    pub normal_scale: f32,
    /// Emitted radiance (emissiveFactor x emissiveStrength).
    pub emission: Vec3,
    pub emission_tex: Option<TexRef>,
    /// Emit from both faces (scene-file option); otherwise the front face only.
    pub emission_two_sided: bool,
    pub double_sided: bool,
    pub alpha_mode: AlphaMode,
}

impl Default for Material {
    fn default() -> Self {
        Material {
            name: String::new(),
            base_color: Vec4::ONE,
            base_color_tex: None,
            roughness: 1.0,
            metallic: 0.0,
            metallic_roughness_tex: None,
            transmission: 0.0,
            transmission_tex: None,
            ior: 1.5,
            specular: 1.0,
            specular_tex: None,
            normal_tex: None,
            normal_scale: 1.0,
            emission: Vec3::ZERO,
            emission_tex: None,
            emission_two_sided: false,
            double_sided: true,
            alpha_mode: AlphaMode::Opaque,
        }
    }
}

/// A material evaluated at one surface point.
#[derive(Clone, Copy, Debug)]
pub struct SurfacePoint {
    pub params: BsdfParams,
    /// Emitted radiance (before the front/back-face rule).
    pub emission: Vec3,
    /// Tangent-space normal from the normal map (unit, scaled as glTF says), if any.
    pub normal_ts: Option<Vec3>,
}

impl Material {
    /// No texture at all: the material evaluates to the same numbers everywhere.
    pub fn is_untextured(&self) -> bool {
        [
            &self.base_color_tex,
            &self.metallic_roughness_tex,
            &self.transmission_tex,
            &self.specular_tex,
            &self.normal_tex,
            &self.emission_tex,
        ]
        .iter()
        .all(|t| t.is_none())
    }

    pub fn is_emissive(&self) -> bool {
        self.emission.max_element() > 0.0
    }

    #[inline]
    fn lookup(&self, textures: &[Texture], t: &Option<TexRef>, uv: &[Vec2; 2]) -> Option<Vec4> {
        t.as_ref().map(|t| {
            let uv = uv[(t.texcoord as usize).min(1)];
            textures[t.texture as usize].sample(t.transform_uv(uv))
        })
    }

    /// Coverage alpha at a point (base colour alpha times texture alpha).
    pub fn alpha(&self, textures: &[Texture], uv: &[Vec2; 2]) -> f32 {
        let a = self.base_color.w;
        match self.lookup(textures, &self.base_color_tex, uv) {
            Some(t) => a * t.w,
            None => a,
        }
    }

    /// Emitted radiance at `uv` (before the front/back-face rule); looks up only the emissive
    /// texture.
    pub fn emission_at(&self, textures: &[Texture], uv: &[Vec2; 2]) -> Vec3 {
        match self.lookup(textures, &self.emission_tex, uv) {
            Some(t) => self.emission * t.truncate(),
            None => self.emission,
        }
    }

    /// Evaluate all parameters at texture coordinates `uv` (sets 0 and 1).
    pub fn eval(&self, textures: &[Texture], uv: &[Vec2; 2]) -> SurfacePoint {
        let mut albedo = self.base_color.truncate();
        if let Some(t) = self.lookup(textures, &self.base_color_tex, uv) {
            albedo *= t.truncate();
        }
        let (mut r, mut m) = (self.roughness, self.metallic);
        if let Some(t) = self.lookup(textures, &self.metallic_roughness_tex, uv) {
            r *= t.y;
            m *= t.z;
        }
        let mut t = self.transmission;
        if let Some(tx) = self.lookup(textures, &self.transmission_tex, uv) {
            t *= tx.x;
        }
        let mut ks = self.specular;
        if let Some(tx) = self.lookup(textures, &self.specular_tex, uv) {
            ks *= tx.w;
        }
        let emission = self.emission_at(textures, uv);
        let normal_ts = self.lookup(textures, &self.normal_tex, uv).map(|n| {
            let v = n.truncate() * 2.0 - Vec3::ONE;
            let v = Vec3::new(v.x * self.normal_scale, v.y * self.normal_scale, v.z);
            v.try_normalize().unwrap_or(Vec3::Z)
        });
        SurfacePoint {
            params: BsdfParams::new(albedo, r, m, t, self.ior, ks),
            emission,
            normal_ts,
        }
    }
}
