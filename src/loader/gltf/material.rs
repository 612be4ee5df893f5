//! glTF metallic-roughness materials (with the KHR extensions of the ePBR parameter table in
//! `docs/conventions.md`) into [`Material`].
//!
//! | ePBR | glTF source |
//! |---|---|
//! | a | `baseColorFactor` x `baseColorTexture` (sRGB-decoded) |
//! | r, m | `roughnessFactor`, `metallicFactor` x texture G, B |
//! | t | `KHR_materials_transmission` factor x texture R |
//! | eta | `KHR_materials_ior` (default 1.5) |
//! | k_s | `KHR_materials_specular` `specularFactor` x texture A (default 1) |
//! | emission | `emissiveFactor` x `KHR_materials_emissive_strength` x texture (sRGB) |
//! | a, r, m from `KHR_materials_pbrSpecularGlossiness` | the approximation of `specgloss.rs` |

use super::Ctx;
use super::texture::{normal_tex_ref, tex_ref};
use crate::loader::error::LoadError;
use crate::loader::image::ColorSpace;
use crate::scene::{AlphaMode, Material};
use glam::{Vec3, Vec4};

fn unit(x: f32) -> f32 {
    if x.is_finite() {
        x.clamp(0.0, 1.0)
    } else {
        0.0
    }
}

/// Convert glTF material `m` (its index, or the default material) and register it in
/// `ctx.materials`; returns its index in `scene.materials`.
pub fn convert(ctx: &mut Ctx, doc: &gltf::Document, m: &gltf::Material) -> Result<u32, LoadError> {
    if let Some(&i) = ctx.materials.get(&m.index()) {
        return Ok(i);
    }
    let name = m
        .name()
        .map(String::from)
        .unwrap_or_else(|| match m.index() {
            Some(i) => format!("material{i}"),
            None => "default".to_string(),
        });
    let label = format!("material `{name}`");
    let pbr = m.pbr_metallic_roughness();
    let mut out = Material {
        name: name.clone(),
        ..Default::default()
    };

    // Base colour, metallic, roughness.
    let bc = Vec4::from_array(pbr.base_color_factor());
    out.base_color = Vec4::new(unit(bc.x), unit(bc.y), unit(bc.z), unit(bc.w));
    out.base_color_tex = pbr
        .base_color_texture()
        .map(|i| tex_ref(ctx, &i, ColorSpace::Srgb))
        .transpose()?;
    out.metallic = unit(pbr.metallic_factor());
    out.roughness = unit(pbr.roughness_factor());
    out.metallic_roughness_tex = pbr
        .metallic_roughness_texture()
        .map(|i| tex_ref(ctx, &i, ColorSpace::Linear))
        .transpose()?;

    // Specular-glossiness (archived extension) replaces the metallic-roughness values.
    if let Some(ext) = m.extension_value(super::specgloss::NAME) {
        super::specgloss::apply(ctx, doc, ext, &mut out)?;
    }

    // Normal map.
    if let Some(n) = m.normal_texture() {
        out.normal_scale = if n.scale().is_finite() {
            n.scale()
        } else {
            1.0
        };
        out.normal_tex = Some(normal_tex_ref(ctx, &n)?);
    }

    // Emission: factor x strength, no photometric conversion.
    let strength = m.emissive_strength().unwrap_or(1.0);
    let e = Vec3::from_array(m.emissive_factor()) * strength;
    out.emission = if e.is_finite() {
        e.max(Vec3::ZERO)
    } else {
        Vec3::ZERO
    };
    out.emission_tex = m
        .emissive_texture()
        .map(|i| tex_ref(ctx, &i, ColorSpace::Srgb))
        .transpose()?;

    // Transmission, IOR, specular weight.
    if let Some(t) = m.transmission() {
        out.transmission = unit(t.transmission_factor());
        out.transmission_tex = t
            .transmission_texture()
            .map(|i| tex_ref(ctx, &i, ColorSpace::Linear))
            .transpose()?;
    }
    if let Some(ior) = m.ior() {
        if ior.is_finite() && ior >= 1.0 {
            out.ior = ior;
        } else {
            ctx.warn(format!(
                "{label}: ior {ior} is outside [1, inf); 1.5 is used"
            ));
        }
    }
    if let Some(s) = m.specular() {
        out.specular = unit(s.specular_factor());
        out.specular_tex = s
            .specular_texture()
            .map(|i| tex_ref(ctx, &i, ColorSpace::Linear))
            .transpose()?;
        if s.specular_color_factor() != [1.0, 1.0, 1.0] || s.specular_color_texture().is_some() {
            ctx.warn(format!(
                "{label}: specularColorFactor/Texture is not part of the ePBR model and is ignored"
            ));
        }
    }
    if m.volume().is_some() {
        ctx.warn(format!(
            "{label}: KHR_materials_volume (thick glass) is rendered as a thin surface"
        ));
    }
    if (out.transmission > 0.0 || out.transmission_tex.is_some())
        && (out.base_color.truncate() != Vec3::ONE || out.base_color_tex.is_some())
    {
        ctx.warn(format!(
            "{label}: transmissive with a non-white base colour; glTF tints transmitted light by it, the ePBR model does not"
        ));
    }

    // Sides and coverage.
    out.double_sided = m.double_sided();
    out.alpha_mode = match m.alpha_mode() {
        gltf::material::AlphaMode::Opaque => AlphaMode::Opaque,
        gltf::material::AlphaMode::Mask => {
            AlphaMode::Mask(m.alpha_cutoff().filter(|c| c.is_finite()).unwrap_or(0.5))
        }
        gltf::material::AlphaMode::Blend => {
            ctx.warn(format!("{label}: alphaMode BLEND is rendered as stochastic coverage (alpha = hit probability)"));
            AlphaMode::Blend
        }
    };
    if m.extension_value("KHR_materials_unlit").is_some() {
        ctx.warn(format!(
            "{label}: KHR_materials_unlit is ignored (shaded as a lit material)"
        ));
    }

    let i = ctx.scene.materials.len() as u32;
    ctx.scene.materials.push(out);
    ctx.materials.insert(m.index(), i);
    Ok(i)
}
