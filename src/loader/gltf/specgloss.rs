//! `KHR_materials_pbrSpecularGlossiness` (archived, still in older sample models) converted to
//! the metallic-roughness parameters of the ePBR model. The conversion is an approximation,
//! made per texel when the material has textures (the textures are baked at load time):
//!
//! - roughness r = 1 - glossiness;
//! - metallic m solves the energy balance of the two workflows for a dielectric F0 of 0.04
//!   (the ePBR default, ior 1.5): with perceived brightness P(c) = sqrt(0.299 r² + 0.587 g² +
//!   0.114 b²), D = P(diffuse) (1 - max(specular)) / (1 - 0.04) and S = P(specular),
//!   m is the larger root of 0.04 m² + (D + S - 0.08) m + (0.04 - S) = 0, clamped to [0, 1]
//!   (m = 0 when S < 0.04);
//! - base colour = lerp(diffuse (1 - max(specular)) / (0.96 (1 - m)), (specular - 0.04 (1 - m))
//!   / m, m²), clamped to [0, 1]; alpha = the diffuse alpha.
//!
//! It is exact at the two ends (a white-ish dielectric with specular 0.04 gives m = 0 and base =
//! diffuse; black diffuse with a coloured specular gives m = 1 and base = specular); in between
//! the specular colour's hue and values of specular below 0.04 are not kept.

use super::Ctx;
use super::texture::tex_ref_json;
use crate::loader::error::LoadError;
use crate::loader::image::ColorSpace;
use crate::scene::{Material, TexRef, Texture};
use glam::{Vec2, Vec3, Vec4};

pub const NAME: &str = "KHR_materials_pbrSpecularGlossiness";
const F0: f32 = 0.04;

fn perceived(c: Vec3) -> f32 {
    (0.299 * c.x * c.x + 0.587 * c.y * c.y + 0.114 * c.z * c.z).sqrt()
}

/// (base colour, metallic, roughness) for one diffuse colour, specular colour and glossiness.
pub fn to_metal_rough(diffuse: Vec3, specular: Vec3, gloss: f32) -> (Vec3, f32, f32) {
    let one_minus = 1.0 - specular.max_element().clamp(0.0, 1.0);
    let d = perceived(diffuse) * one_minus / (1.0 - F0);
    let s = perceived(specular);
    let m = if s < F0 {
        0.0
    } else {
        let b = d + s - 2.0 * F0;
        let c = F0 - s;
        let disc = (b * b - 4.0 * F0 * c).max(0.0);
        ((-b + disc.sqrt()) / (2.0 * F0)).clamp(0.0, 1.0)
    };
    let from_diffuse = diffuse * (one_minus / ((1.0 - F0) * (1.0 - m).max(1e-4)));
    let from_specular = (specular - Vec3::splat(F0 * (1.0 - m))) / m.max(1e-4);
    let base = from_diffuse
        .lerp(from_specular, m * m)
        .clamp(Vec3::ZERO, Vec3::ONE);
    let base = if base.is_finite() { base } else { Vec3::ZERO };
    (base, m, (1.0 - gloss).clamp(0.0, 1.0))
}

fn factor<const N: usize>(v: &serde_json::Value, key: &str, default: [f32; N]) -> [f32; N] {
    let mut out = default;
    if let Some(a) = v
        .get(key)
        .and_then(|a| a.as_array())
        .filter(|a| a.len() == N)
    {
        for (o, x) in out.iter_mut().zip(a) {
            if let Some(f) = x.as_f64().filter(|f| f.is_finite()) {
                *o = (f as f32).clamp(0.0, 1.0);
            }
        }
    }
    out
}

/// Replace `out`'s base colour, metallic and roughness (and their textures) by the conversion
/// of the extension object `ext`.
pub fn apply(
    ctx: &mut Ctx,
    doc: &gltf::Document,
    ext: &serde_json::Value,
    out: &mut Material,
) -> Result<(), LoadError> {
    let diffuse = Vec4::from_array(factor(ext, "diffuseFactor", [1.0; 4]));
    let specular = Vec3::from_array(factor(ext, "specularFactor", [1.0; 3]));
    let gloss = ext
        .get("glossinessFactor")
        .and_then(|g| g.as_f64())
        .filter(|g| g.is_finite())
        .map_or(1.0, |g| (g as f32).clamp(0.0, 1.0));
    let null = serde_json::Value::Null;
    let dtex = tex_ref_json(
        ctx,
        doc,
        ext.get("diffuseTexture").unwrap_or(&null),
        ColorSpace::Srgb,
    )?;
    // Specular RGB is sRGB-encoded; glossiness (A) is linear, as the sRGB decode keeps alpha.
    let stex = tex_ref_json(
        ctx,
        doc,
        ext.get("specularGlossinessTexture").unwrap_or(&null),
        ColorSpace::Srgb,
    )?;
    let label = format!("material `{}`", out.name);
    ctx.warn(format!(
        "{label}: {NAME} converted to metallic-roughness (an approximation, docs/conventions.md)"
    ));
    if dtex.is_none() && stex.is_none() {
        let (base, m, r) = to_metal_rough(diffuse.truncate(), specular, gloss);
        out.base_color = base.extend(diffuse.w);
        (out.metallic, out.roughness) = (m, r);
        out.base_color_tex = None;
        out.metallic_roughness_tex = None;
        return Ok(());
    }
    // Bake both textures into a base-colour and a metallic-roughness texture sampled on the
    // grid of the larger one, in the UV space of the first one present.
    let first = dtex.clone().or(stex.clone()).expect("one is present");
    if let (Some(a), Some(b)) = (&dtex, &stex)
        && (a.texcoord != b.texcoord
            || a.offset != b.offset
            || a.scale != b.scale
            || a.rotation != b.rotation)
    {
        ctx.warn(format!(
            "{label}: its diffuse and specular-glossiness textures use different UVs; both are sampled with the diffuse texture's"
        ));
    }
    let tex = |r: &Option<TexRef>| {
        r.as_ref()
            .map(|r| ctx.scene.textures[r.texture as usize].clone())
    };
    let (dt, st) = (tex(&dtex), tex(&stex));
    let grid: &Texture = match (&dt, &st) {
        (Some(a), Some(b))
            if (b.width as u64 * b.height as u64) > (a.width as u64 * a.height as u64) =>
        {
            b
        }
        (Some(a), _) => a,
        (None, Some(b)) => b,
        (None, None) => unreachable!(),
    };
    let (w, h) = (grid.width, grid.height);
    let (wrap_s, wrap_t, filter) = (grid.wrap_s, grid.wrap_t, grid.filter);
    let n = (w as usize) * (h as usize);
    let (mut base_px, mut mr_px) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for y in 0..h {
        for x in 0..w {
            let uv = Vec2::new((x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32);
            let dv = dt.as_ref().map_or(Vec4::ONE, |t| t.sample(uv)) * diffuse;
            let sv = st.as_ref().map_or(Vec4::ONE, |t| t.sample(uv));
            let (base, m, r) =
                to_metal_rough(dv.truncate(), sv.truncate() * specular, sv.w * gloss);
            base_px.push(base.extend(dv.w));
            mr_px.push(Vec4::new(0.0, r, m, 1.0));
        }
    }
    let mut push = |suffix: &str, texels: Vec<Vec4>| {
        ctx.scene.textures.push(Texture {
            name: format!("{}_{suffix}", out.name),
            width: w,
            height: h,
            texels: texels.into(),
            wrap_s,
            wrap_t,
            filter,
        });
        let mut r = first.clone();
        r.texture = ctx.scene.textures.len() as u32 - 1;
        r
    };
    out.base_color_tex = Some(push("specgloss_base", base_px));
    out.metallic_roughness_tex = Some(push("specgloss_metal_rough", mr_px));
    out.base_color = Vec4::ONE;
    (out.metallic, out.roughness) = (1.0, 1.0);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ends_are_exact() {
        let (b, m, r) = to_metal_rough(Vec3::new(0.8, 0.2, 0.1), Vec3::splat(0.04), 0.75);
        assert!(m.abs() < 1e-6 && (r - 0.25).abs() < 1e-6);
        assert!((b - Vec3::new(0.8, 0.2, 0.1)).length() < 1e-5, "{b}");
        let gold = Vec3::new(1.0, 0.78, 0.34);
        let (b, m, _) = to_metal_rough(Vec3::ZERO, gold, 1.0);
        assert!((m - 1.0).abs() < 1e-5, "{m}");
        assert!((b - gold).length() < 1e-4, "{b}");
    }
}
