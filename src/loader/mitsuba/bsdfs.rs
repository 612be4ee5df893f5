//! Mitsuba BSDFs into ePBR materials, following the mapping table of `mapping.rs` (and
//! docs/mitsuba.md): what is exact, what approximate, and with which warning.

use super::Ctx;
use super::mapping::{self, Exactness};
use super::parse::Elem;
use super::props::{Props, Value};
use super::textures;
use crate::loader::error::LoadError;
use crate::scene::{AlphaMode, Material, TexRef};
use glam::{Vec3, Vec4};

/// A float parameter: a constant or a texture whose luminance is the value.
enum FloatParam {
    Const(f32),
    Tex(TexRef),
}

fn texture_of(ctx: &mut Ctx, v: Value) -> Result<Option<TexRef>, LoadError> {
    match v {
        Value::Const(_) => Ok(None),
        Value::Texture(t) => textures::load(ctx, t).map(Some),
        Value::Ref(e, id) => {
            let t = ctx.lookup(e, &id)?;
            if t.tag != "texture" {
                return Err(e.err(format!("`{id}` is a <{}>, not a texture", t.tag)));
            }
            textures::load(ctx, t).map(Some)
        }
    }
}

fn color_param(
    ctx: &mut Ctx,
    p: &Props,
    name: &str,
    d: Vec3,
) -> Result<(Vec3, Option<TexRef>), LoadError> {
    match p.value(name)? {
        None => Ok((d, None)),
        Some(Value::Const(c)) => Ok((c, None)),
        Some(v) => Ok((Vec3::ONE, texture_of(ctx, v)?)),
    }
}

fn float_param(ctx: &mut Ctx, p: &Props, name: &str, d: f32) -> Result<FloatParam, LoadError> {
    match p.value(name)? {
        None => Ok(FloatParam::Const(d)),
        Some(Value::Const(c)) => Ok(FloatParam::Const(c.x)),
        Some(v) => Ok(texture_of(ctx, v)?.map_or(FloatParam::Const(d), FloatParam::Tex)),
    }
}

/// An index of refraction given as a number or a Mitsuba material name.
fn ior(e: &Elem, p: &Props, name: &str, d: f32) -> Result<f32, LoadError> {
    let Some(c) = p.child(name) else {
        return Ok(d);
    };
    let v = c.attr("value").unwrap_or("");
    if c.tag == "string" {
        return mapping::named_ior(v).ok_or_else(|| {
            e.err(format!(
                "unknown IOR name `{v}` for `{name}` (give a number)"
            ))
        });
    }
    p.float_or(name, d)
}

/// Roughness r (GGX alpha = r^2) from Mitsuba's `alpha` (or `alpha_u`/`alpha_v`).
fn roughness_from_alpha(
    ctx: &mut Ctx,
    e: &Elem,
    p: &Props,
    d: f32,
) -> Result<FloatParam, LoadError> {
    if let (Some(u), Some(v)) = (p.float("alpha_u")?, p.float("alpha_v")?) {
        ctx.warn(e, "anisotropic roughness (alpha_u, alpha_v) is rendered isotropic at their geometric mean");
        return Ok(FloatParam::Const((u.abs() * v.abs()).sqrt().sqrt()));
    }
    if let Some(dist) = p.string("distribution")?
        && dist == "beckmann"
    {
        ctx.note_approx(
            e,
            "distribution beckmann (rendered as GGX with the same alpha)",
        );
    }
    Ok(match float_param(ctx, p, "alpha", d)? {
        FloatParam::Const(a) => FloatParam::Const(a.max(0.0).sqrt()),
        FloatParam::Tex(t) => FloatParam::Tex(t),
    })
}

/// Put a roughness and a metallic parameter into the material (baking textures into G / B).
fn set_rough_metal(
    ctx: &mut Ctx,
    m: &mut Material,
    r: FloatParam,
    met: FloatParam,
    alpha_tex: bool,
) {
    let (rt, mt) = match (&r, &met) {
        (FloatParam::Tex(a), FloatParam::Tex(b)) => (Some(a.clone()), Some(b.clone())),
        (FloatParam::Tex(a), _) => (Some(a.clone()), None),
        (_, FloatParam::Tex(b)) => (None, Some(b.clone())),
        _ => (None, None),
    };
    m.roughness = match r {
        FloatParam::Const(x) => x.clamp(0.0, 1.0),
        FloatParam::Tex(_) => 1.0,
    };
    m.metallic = match met {
        FloatParam::Const(x) => x.clamp(0.0, 1.0),
        FloatParam::Tex(_) => 1.0,
    };
    if rt.is_none() && mt.is_none() {
        return;
    }
    let name = format!("{}_roughness_metallic", m.name);
    let t = textures::combine(ctx, &name, rt.as_ref(), mt.as_ref(), |a, b| {
        let r = a.map_or(1.0, |t| {
            let l = textures::luminance(t).max(0.0);
            if alpha_tex { l.sqrt() } else { l }
        });
        let mm = b.map_or(1.0, textures::luminance);
        Vec4::new(0.0, r.clamp(0.0, 1.0), mm.clamp(0.0, 1.0), 1.0)
    });
    m.metallic_roughness_tex = Some(t);
}

/// Convert BSDF element `e` into a material named `name`.
pub fn convert(ctx: &mut Ctx, e: &Elem, name: &str) -> Result<Material, LoadError> {
    let mut m = Material {
        name: name.to_string(),
        double_sided: false,
        ..Default::default()
    };
    let p = Props::new(e);
    let ty = e.ty();
    let entry = mapping::bsdf(ty).ok_or_else(|| {
        e.err(format!(
            "BSDF `{ty}` is not supported (see docs/mitsuba.md); ignoring it would change the picture"
        ))
    })?;
    let nested = |ctx: &mut Ctx| -> Result<Material, LoadError> {
        let inner: Vec<&Elem> = e
            .children
            .iter()
            .filter(|c| c.tag == "bsdf" || (c.tag == "ref" && c.attr("name").is_none()))
            .collect();
        let Some(first) = inner.first() else {
            return Err(e.err(format!("`{ty}` needs a nested BSDF")));
        };
        if inner.len() > 1 && ty == "twosided" {
            ctx.warn(
                e,
                "twosided with two different BSDFs: the front one is used on both sides",
            );
        }
        let inner = if first.tag == "ref" {
            let id = first
                .attr("id")
                .ok_or_else(|| first.err("<ref> needs an id"))?;
            ctx.lookup(first, id)?
        } else {
            first
        };
        convert(ctx, inner, name)
    };
    match ty {
        "twosided" => {
            m = nested(ctx)?;
            m.double_sided = true;
        }
        "blendbsdf" => {
            ctx.warn(e, "blendbsdf is rendered as its first BSDF");
            m = nested(ctx)?;
        }
        "mask" => {
            m = nested(ctx)?;
            m.alpha_mode = AlphaMode::Blend;
            match float_param(ctx, &p, "opacity", 0.5)? {
                FloatParam::Const(o) => m.base_color.w *= o.clamp(0.0, 1.0),
                FloatParam::Tex(t) => {
                    let base = m.base_color_tex.clone();
                    let n = format!("{}_opacity", m.name);
                    m.base_color_tex = Some(textures::combine(
                        ctx,
                        &n,
                        base.as_ref(),
                        Some(&t),
                        |b, o| {
                            let rgb = b.map_or(Vec3::ONE, |b| b.truncate());
                            rgb.extend(o.map_or(1.0, textures::luminance).clamp(0.0, 1.0))
                        },
                    ));
                }
            }
        }
        "normalmap" => {
            m = nested(ctx)?;
            match p.value("normalmap")? {
                Some(v @ (Value::Texture(_) | Value::Ref(..))) => {
                    m.normal_tex = texture_of(ctx, v)?;
                }
                _ => return Err(e.err("normalmap needs a `normalmap` texture")),
            }
        }
        "bumpmap" => {
            ctx.warn(
                e,
                "bumpmap is not converted to a normal map: the bumps are not rendered",
            );
            m = nested(ctx)?;
        }
        "null" => {
            m.base_color.w = 0.0;
            m.alpha_mode = AlphaMode::Mask(0.5);
        }
        "diffuse" => {
            let (c, t) = color_param(ctx, &p, "reflectance", Vec3::splat(0.5))?;
            m.base_color = c.extend(1.0);
            m.base_color_tex = t;
            m.specular = 0.0;
            m.roughness = 1.0;
        }
        "conductor" | "roughconductor" => {
            let f0 = match (p.color("eta")?, p.color("k")?) {
                (Some(eta), k) => {
                    let k = k.unwrap_or(Vec3::ZERO);
                    let f =
                        |n: f32, k: f32| ((n - 1.0).powi(2) + k * k) / ((n + 1.0).powi(2) + k * k);
                    Vec3::new(f(eta.x, k.x), f(eta.y, k.y), f(eta.z, k.z))
                }
                (None, _) => {
                    let name = p.string("material")?.unwrap_or("none");
                    mapping::named_conductor_f0(name).ok_or_else(|| {
                        e.err(format!(
                            "unknown conductor material `{name}` (give eta and k)"
                        ))
                    })?
                }
            };
            let (sr, st) = color_param(ctx, &p, "specular_reflectance", Vec3::ONE)?;
            m.base_color = (f0 * sr).clamp(Vec3::ZERO, Vec3::ONE).extend(1.0);
            m.base_color_tex = st;
            let r = if ty == "conductor" {
                FloatParam::Const(0.0)
            } else {
                roughness_from_alpha(ctx, e, &p, 0.1)?
            };
            set_rough_metal(ctx, &mut m, r, FloatParam::Const(1.0), true);
        }
        "plastic" | "roughplastic" => {
            let (c, t) = color_param(ctx, &p, "diffuse_reflectance", Vec3::splat(0.5))?;
            m.base_color = c.extend(1.0);
            m.base_color_tex = t;
            m.specular = p
                .color("specular_reflectance")?
                .map_or(1.0, |s| (s.x + s.y + s.z) / 3.0)
                .clamp(0.0, 1.0);
            m.ior = ior(e, &p, "int_ior", 1.49)? / ior(e, &p, "ext_ior", 1.000277)?;
            let r = if ty == "plastic" {
                FloatParam::Const(0.0)
            } else {
                roughness_from_alpha(ctx, e, &p, 0.1)?
            };
            set_rough_metal(ctx, &mut m, r, FloatParam::Const(0.0), true);
            p.bool_or("nonlinear", false)?;
        }
        "dielectric" | "thindielectric" | "roughdielectric" => {
            if ty != "thindielectric" {
                ctx.warn(
                    e,
                    &format!("{ty} (thick glass that refracts) is rendered as a thin pane"),
                );
            }
            m.ior = ior(e, &p, "int_ior", 1.5046)? / ior(e, &p, "ext_ior", 1.000277)?;
            m.transmission = 1.0;
            m.base_color = Vec4::ONE;
            m.double_sided = true;
            let r = if ty == "roughdielectric" {
                roughness_from_alpha(ctx, e, &p, 0.1)?
            } else {
                FloatParam::Const(0.0)
            };
            set_rough_metal(ctx, &mut m, r, FloatParam::Const(0.0), true);
            for k in ["specular_reflectance", "specular_transmittance"] {
                if p.color(k)?.is_some_and(|c| c != Vec3::ONE) {
                    ctx.warn(
                        e,
                        &format!("{k} other than 1 is ignored (ePBR glass is untinted)"),
                    );
                }
            }
        }
        "principled" | "principledthin" => {
            let (c, t) = color_param(ctx, &p, "base_color", Vec3::splat(0.5))?;
            m.base_color = c.extend(1.0);
            m.base_color_tex = t;
            let r = float_param(ctx, &p, "roughness", 0.5)?;
            let met = if ty == "principled" {
                float_param(ctx, &p, "metallic", 0.0)?
            } else {
                FloatParam::Const(0.0)
            };
            set_rough_metal(ctx, &mut m, r, met, false);
            m.transmission = p.float_or("spec_trans", 0.0)?.clamp(0.0, 1.0);
            let specular = p.float_or("specular", 0.5)?;
            let eta_from_spec = 2.0 / (1.0 - (0.08 * specular).clamp(0.0, 0.99).sqrt()) - 1.0;
            m.ior = p.float("eta")?.unwrap_or(eta_from_spec).max(1.0);
            m.double_sided = ty == "principledthin";
            if ty == "principled" && m.transmission > 0.0 {
                ctx.warn(
                    e,
                    "principled with spec_trans (thick glass) is rendered as a thin pane",
                );
            }
            for k in [
                "anisotropic",
                "sheen",
                "clearcoat",
                "spec_tint",
                "diff_trans",
                "flatness",
            ] {
                if p.float(k)?.is_some_and(|x| x != 0.0) {
                    ctx.warn(
                        e,
                        &format!("`{k}` is not part of the ePBR model and is ignored"),
                    );
                }
            }
        }
        _ => unreachable!("every bsdf of the mapping table is handled"),
    }
    if entry.exactness == Exactness::Approximate {
        ctx.note_approx(e, entry.note);
    }
    ctx.unused(&p, "bsdf");
    Ok(m)
}
