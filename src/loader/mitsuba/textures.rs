//! Mitsuba textures: `bitmap` (`filename`, `filter_type`, `wrap_mode`, `raw`, `to_uv`) and
//! `checkerboard` (`color0`, `color1`, `to_uv`, baked exactly into a 2x2 nearest texture), as
//! scene textures with a [`TexRef`]. Float parameters from an RGB texture use its luminance, as
//! Mitsuba does; [`combine`] bakes such per-texel conversions into the channel layout the ePBR
//! material reads (G roughness, B metallic, A alpha).

use super::Ctx;
use super::parse::Elem;
use super::props::Props;
use crate::loader::error::LoadError;
use crate::loader::image::{self, ColorSpace};
use crate::scene::texture::Filter;
use crate::scene::{TexRef, Texture, WrapMode};
use glam::{Mat4, Vec2, Vec4};

/// Load texture element `t` (a `<texture>` or the target of a `<ref>`) into the scene.
pub fn load(ctx: &mut Ctx, t: &Elem) -> Result<TexRef, LoadError> {
    let key = t.key();
    if let Some(r) = ctx.texture_cache.get(&key) {
        return Ok(r.clone());
    }
    let p = Props::new(t);
    let to_uv = match p.child("to_uv") {
        Some(x) if x.tag == "transform" => super::transform::parse(x)?,
        _ => Mat4::IDENTITY,
    };
    let tex = match t.ty() {
        "bitmap" => {
            let name = p
                .string("filename")?
                .ok_or_else(|| t.err("a bitmap needs a filename"))?;
            let path = ctx.resolver.path(&name.replace('\\', "/"))?;
            let raw = p.bool_or("raw", false)?;
            let filter = match p.string("filter_type")?.unwrap_or("bilinear") {
                "nearest" => Filter::Nearest,
                "bilinear" => Filter::Bilinear,
                f => return Err(t.err(format!("filter_type `{f}` (nearest or bilinear)"))),
            };
            let wrap = match p.string("wrap_mode")?.unwrap_or("repeat") {
                "repeat" => WrapMode::Repeat,
                "mirror" => WrapMode::MirroredRepeat,
                "clamp" => WrapMode::ClampToEdge,
                w => return Err(t.err(format!("wrap_mode `{w}` (repeat, mirror or clamp)"))),
            };
            let space = if raw {
                ColorSpace::Linear
            } else {
                ColorSpace::Srgb
            };
            image::load_texture_file(&path, Some(&t.file), space, (wrap, wrap), filter)
                .map_err(|err| t.referencing(err))?
        }
        "checkerboard" => {
            let c0 = p
                .color("color0")?
                .unwrap_or(glam::Vec3::splat(0.4))
                .extend(1.0);
            let c1 = p
                .color("color1")?
                .unwrap_or(glam::Vec3::splat(0.2))
                .extend(1.0);
            Texture {
                name: "checkerboard".into(),
                width: 2,
                height: 2,
                texels: vec![c0, c1, c1, c0].into(),
                wrap_s: WrapMode::Repeat,
                wrap_t: WrapMode::Repeat,
                filter: Filter::Nearest,
            }
        }
        other => {
            return Err(t.err(format!(
                "texture `{other}` is not supported (bitmap, checkerboard)"
            )));
        }
    };
    ctx.unused(&p, "texture");
    ctx.scene.textures.push(tex);
    let mut r = TexRef::new(ctx.scene.textures.len() as u32 - 1);
    if !uv_transform(&mut r, &to_uv) {
        ctx.warn(t, "to_uv has a shear or projection that texture references cannot hold; only its scale and offset are used");
    }
    ctx.texture_cache.insert(key, r.clone());
    Ok(r)
}

/// Set `r`'s transform from Mitsuba's `to_uv` (uv' = M (u, v, 1)); false if only approximate.
pub fn uv_transform(r: &mut TexRef, m: &Mat4) -> bool {
    let (a, b, tx) = (m.x_axis.x, m.y_axis.x, m.w_axis.x);
    let (c, d, ty) = (m.x_axis.y, m.y_axis.y, m.w_axis.y);
    r.offset = Vec2::new(tx, ty);
    // Ours: uv' = offset + R(theta) (scale * uv), R = [[cos, sin], [-sin, cos]].
    let sx = (a * a + c * c).sqrt();
    let theta = (-c).atan2(a);
    let (sn, cs) = theta.sin_cos();
    let sy = if cs.abs() > sn.abs() { d / cs } else { b / sn };
    r.rotation = theta;
    r.scale = Vec2::new(sx, sy);
    let fits = (b - sn * sy).abs() <= 1e-5 * (1.0 + b.abs())
        && (d - cs * sy).abs() <= 1e-5 * (1.0 + d.abs());
    if !fits || !r.scale.is_finite() {
        (r.rotation, r.scale) = (0.0, Vec2::new(a, d));
        return false;
    }
    true
}

/// Bake a new texture from up to two textures (on the grid of the larger, sampled at its
/// texel centres in texture space) through `f`; returns a reference with `like`'s transform.
pub fn combine(
    ctx: &mut Ctx,
    name: &str,
    a: Option<&TexRef>,
    b: Option<&TexRef>,
    f: impl Fn(Option<Vec4>, Option<Vec4>) -> Vec4,
) -> TexRef {
    let ta = a.map(|r| ctx.scene.textures[r.texture as usize].clone());
    let tb = b.map(|r| ctx.scene.textures[r.texture as usize].clone());
    let like = a.or(b).expect("at least one texture").clone();
    let px = |t: &Option<Texture>| t.as_ref().map_or(0, |t| t.width as u64 * t.height as u64);
    let grid = if px(&tb) > px(&ta) {
        tb.as_ref()
    } else {
        ta.as_ref()
    }
    .unwrap();
    let (w, h) = (grid.width, grid.height);
    let mut texels = Vec::with_capacity((w * h) as usize);
    for y in 0..h {
        for x in 0..w {
            let uv = Vec2::new((x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32);
            texels.push(f(
                ta.as_ref().map(|t| t.sample(uv)),
                tb.as_ref().map(|t| t.sample(uv)),
            ));
        }
    }
    ctx.scene.textures.push(Texture {
        name: name.to_string(),
        width: w,
        height: h,
        texels: texels.into(),
        wrap_s: grid.wrap_s,
        wrap_t: grid.wrap_t,
        filter: grid.filter,
    });
    let mut r = like;
    r.texture = ctx.scene.textures.len() as u32 - 1;
    r
}

/// Luminance of a linear RGB texel (Rec. 709), Mitsuba's float value of an RGB texture.
pub fn luminance(t: Vec4) -> f32 {
    0.212671 * t.x + 0.715160 * t.y + 0.072169 * t.z
}
