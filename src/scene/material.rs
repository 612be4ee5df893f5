//! Materials: the ePBR parameters as glTF describes them (factors times textures), and their
//! evaluation at a surface point into the plain numbers the BSDF takes.

use crate::bsdf::BsdfParams;
use crate::scene::Texture;
use crate::scene::texture::Footprint;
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
        // No rotation (the usual case of a scaled texture): sin_cos(±0) is (±0, 1), without
        // the libm call.
        let (sn, cs) = if self.rotation == 0.0 {
            (self.rotation, 1.0)
        } else {
            self.rotation.sin_cos()
        };
        // glTF's KHR_texture_transform rotation matrix (counter-clockwise in UV space).
        self.offset + Vec2::new(cs * s.x + sn * s.y, -sn * s.x + cs * s.y)
    }

    /// This reference's coordinates at a point with UV sets `uv` (its set, transformed).
    #[inline]
    pub fn uv_at(&self, uv: &[Vec2; 2]) -> Vec2 {
        self.transform_uv(uv[(self.texcoord as usize).min(1)])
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
        self.texture_refs().iter().all(|t| t.is_none())
    }

    pub fn is_emissive(&self) -> bool {
        self.emission.max_element() > 0.0
    }

    #[inline]
    fn lookup(&self, textures: &[Texture], t: &Option<TexRef>, uv: &[Vec2; 2]) -> Option<Vec4> {
        t.as_ref()
            .map(|t| textures[t.texture as usize].sample(t.uv_at(uv)))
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
        self.emission_with(self.lookup(textures, &self.emission_tex, uv))
    }

    /// The emission given the emission texture's value there (if it has one).
    #[inline]
    fn emission_with(&self, tex: Option<Vec4>) -> Vec3 {
        match tex {
            Some(t) => self.emission * t.truncate(),
            None => self.emission,
        }
    }

    /// Evaluate all parameters at texture coordinates `uv` (sets 0 and 1).
    pub fn eval(&self, textures: &[Texture], uv: &[Vec2; 2]) -> SurfacePoint {
        let mut lk = Lookups {
            textures,
            uv,
            last: None,
        };
        let mut albedo = self.base_color.truncate();
        if let Some(t) = lk.get(&self.base_color_tex) {
            albedo *= t.truncate();
        }
        let (mut r, mut m) = (self.roughness, self.metallic);
        if let Some(t) = lk.get(&self.metallic_roughness_tex) {
            r *= t.y;
            m *= t.z;
        }
        let mut t = self.transmission;
        if let Some(tx) = lk.get(&self.transmission_tex) {
            t *= tx.x;
        }
        let mut ks = self.specular;
        if let Some(tx) = lk.get(&self.specular_tex) {
            ks *= tx.w;
        }
        let emission = self.emission_with(lk.get(&self.emission_tex));
        let normal_ts = lk.get(&self.normal_tex).map(|n| {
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

impl Material {
    /// Ask for the cache lines of every texel [`Material::eval`] at `uv` will read: the
    /// wavefront's shade stage calls it a few paths ahead, so the texture misses of
    /// consecutive paths overlap. A hint: no effect on any value.
    pub fn prefetch(&self, textures: &[Texture], uv: &[Vec2; 2]) {
        let mut lk = Lookups {
            textures,
            uv,
            last: None,
        };
        for t in self.texture_refs() {
            if let Some((tex, f)) = lk.footprint(t) {
                tex.prefetch(f);
            }
        }
    }

    /// Every texture reference, in the order [`Material::eval`] looks them up.
    fn texture_refs(&self) -> [&Option<TexRef>; 6] {
        [
            &self.base_color_tex,
            &self.metallic_roughness_tex,
            &self.transmission_tex,
            &self.specular_tex,
            &self.emission_tex,
            &self.normal_tex,
        ]
    }
}

/// A material's lookups at one point: consecutive references with the same UVs into textures
/// on the same grid share one footprint (the same texels and weights, so the same values).
struct Lookups<'a> {
    textures: &'a [Texture],
    uv: &'a [Vec2; 2],
    last: Option<(&'a TexRef, &'a Texture, Footprint)>,
}

impl<'a> Lookups<'a> {
    /// Out of line, so that `eval`'s six calls share one copy of the footprint code.
    #[inline(never)]
    fn get(&mut self, t: &'a Option<TexRef>) -> Option<Vec4> {
        self.footprint(t).map(|(tex, f)| tex.sample_at(f))
    }

    /// The texture `t` refers to and the texels and weights it reads here (the last
    /// reference's footprint where it shares it).
    #[inline(always)]
    fn footprint(&mut self, t: &'a Option<TexRef>) -> Option<(&'a Texture, Footprint)> {
        let r = t.as_ref()?;
        let tex = &self.textures[r.texture as usize];
        if let Some((lr, lt, f)) = self.last
            && same_uv(lr, r)
            && lt.same_grid(tex)
        {
            return Some((tex, f));
        }
        let f = tex.footprint(r.uv_at(self.uv));
        self.last = Some((r, tex, f));
        Some((tex, f))
    }
}

/// Same coordinate set and the same transform, bit for bit.
#[inline]
fn same_uv(a: &TexRef, b: &TexRef) -> bool {
    a.texcoord.min(1) == b.texcoord.min(1)
        && a.rotation.to_bits() == b.rotation.to_bits()
        && a.offset.to_array().map(f32::to_bits) == b.offset.to_array().map(f32::to_bits)
        && a.scale.to_array().map(f32::to_bits) == b.scale.to_array().map(f32::to_bits)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::WrapMode;
    use crate::scene::texture::{Filter, Table8, Texels};

    fn tex(w: u32, h: u32, seed: u32, wrap: WrapMode, filter: Filter) -> Texture {
        let b = |i: u32, k: u32| ((i.wrapping_mul(2654435761) ^ (seed * 97 + k * 31)) >> 7) as u8;
        Texture {
            name: format!("t{seed}"),
            width: w,
            height: h,
            texels: Texels::Rgba8 {
                data: (0..w * h)
                    .map(|i| [b(i, 0), b(i, 1), b(i, 2), b(i, 3)])
                    .collect(),
                colour: if seed % 2 == 0 {
                    Table8::SrgbDiv
                } else {
                    Table8::Div
                },
                alpha: Table8::Div,
            },
            wrap_s: wrap,
            wrap_t: WrapMode::Repeat,
            filter,
        }
    }

    /// The unrotated transform's shortcut is what `sin_cos` gives at ±0.
    #[test]
    fn zero_rotation_is_sin_cos_of_zero() {
        for z in [0.0f32, -0.0] {
            let (sn, cs) = z.sin_cos();
            assert_eq!(
                (sn.to_bits(), cs.to_bits()),
                (z.to_bits(), 1.0f32.to_bits())
            );
        }
        let mut t = TexRef::new(0);
        t.scale = Vec2::new(3.3333333, -2.9166665);
        t.offset = Vec2::new(-0.0, 0.25);
        t.rotation = -0.0;
        let uv = Vec2::new(0.3, -0.7);
        let s = uv * t.scale;
        let (sn, cs) = t.rotation.sin_cos();
        let want = t.offset + Vec2::new(cs * s.x + sn * s.y, -sn * s.x + cs * s.y);
        let bits = |v: Vec2| v.to_array().map(f32::to_bits);
        assert_eq!(bits(t.transform_uv(uv)), bits(want));
    }

    /// `eval` with shared footprints equals one independent lookup per texture, bit for bit.
    #[test]
    fn shared_footprints_give_the_independent_lookups() {
        let textures = vec![
            tex(16, 8, 0, WrapMode::Repeat, Filter::Bilinear),
            tex(16, 8, 1, WrapMode::Repeat, Filter::Bilinear),
            tex(16, 8, 2, WrapMode::Repeat, Filter::Bilinear),
            tex(16, 8, 3, WrapMode::MirroredRepeat, Filter::Bilinear),
            tex(8, 16, 4, WrapMode::Repeat, Filter::Bilinear),
            tex(16, 8, 5, WrapMode::Repeat, Filter::Nearest),
            Texture {
                texels: Texels::F32((0..128).map(|i| Vec4::splat(i as f32 * 0.01)).collect()),
                ..tex(16, 8, 6, WrapMode::Repeat, Filter::Bilinear)
            },
        ];
        let mut shifted = TexRef::new(2);
        shifted.offset = Vec2::new(0.25, 0.0);
        let mut set1 = TexRef::new(1);
        set1.texcoord = 1;
        let cases: Vec<[u32; 6]> = vec![
            [0, 1, 1, 2, 0, 1],
            [0, 3, 4, 5, 6, 1],
            [6, 1, 2, 0, 5, 5],
            [4, 4, 0, 1, 6, 2],
        ];
        for c in &cases {
            for variant in 0..3 {
                let r = |i: usize| {
                    let mut t = TexRef::new(c[i]);
                    if variant == 1 && i == 2 {
                        t = shifted.clone();
                    }
                    if variant == 2 && i == 1 {
                        t = set1.clone();
                    }
                    Some(t)
                };
                let m = Material {
                    base_color_tex: r(0),
                    metallic_roughness_tex: r(1),
                    transmission_tex: r(2),
                    specular_tex: r(3),
                    emission_tex: r(4),
                    normal_tex: r(5),
                    emission: Vec3::splat(2.0),
                    transmission: 0.5,
                    ..Material::default()
                };
                for k in 0..300 {
                    let f = |x: u32| (x.wrapping_mul(747796405) >> 8) as f32 / (1 << 24) as f32;
                    let uv = [
                        Vec2::new(f(k * 4) * 3.0 - 1.0, f(k * 4 + 1) * 3.0 - 1.0),
                        Vec2::new(f(k * 4 + 2), f(k * 4 + 3)),
                    ];
                    let got = m.eval(&textures, &uv);
                    // The reference: each texture looked up on its own.
                    let one = |t: &Option<TexRef>| m.lookup(&textures, t, &uv);
                    let mut albedo = m.base_color.truncate();
                    if let Some(t) = one(&m.base_color_tex) {
                        albedo *= t.truncate();
                    }
                    let (mut ro, mut me) = (m.roughness, m.metallic);
                    if let Some(t) = one(&m.metallic_roughness_tex) {
                        ro *= t.y;
                        me *= t.z;
                    }
                    let tr = m.transmission * one(&m.transmission_tex).unwrap().x;
                    let ks = m.specular * one(&m.specular_tex).unwrap().w;
                    let want = BsdfParams::new(albedo, ro, me, tr, m.ior, ks);
                    let bits = |p: &BsdfParams| format!("{p:?}");
                    assert_eq!(
                        bits(&got.params),
                        bits(&want),
                        "case {c:?} variant {variant} uv {uv:?}"
                    );
                    let e = m.emission_at(&textures, &uv);
                    assert_eq!(
                        got.emission.to_array().map(f32::to_bits),
                        e.to_array().map(f32::to_bits)
                    );
                    let n = one(&m.normal_tex).unwrap();
                    let v = n.truncate() * 2.0 - Vec3::ONE;
                    let v = Vec3::new(v.x * m.normal_scale, v.y * m.normal_scale, v.z);
                    let want_n = v.try_normalize().unwrap_or(Vec3::Z);
                    assert_eq!(
                        got.normal_ts.unwrap().to_array().map(f32::to_bits),
                        want_n.to_array().map(f32::to_bits)
                    );
                }
            }
        }
    }
}
