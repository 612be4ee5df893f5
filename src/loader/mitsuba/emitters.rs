//! Mitsuba emitters that are not surfaces: `point`, `spot`, `directional`, `constant` and
//! `envmap` (area emitters belong to their shape, see `mod.rs`).
//!
//! Environment orientation: Mitsuba's envmap looks up u = atan2(x, -z) / 2pi, v = acos(y) / pi
//! in its local frame (so u = 0 looks down -Z), ours u = 0.5 + atan2(x, -z) / 2pi (the image
//! centre looks down -Z; `src/scene/environment.rs`). A Mitsuba map with to_world = Ry(a) is
//! therefore ours with `rotation_y = a + pi`; any other to_world is resampled into our frame.

use super::Ctx;
use super::parse::Elem;
use super::props::Props;
use crate::loader::error::LoadError;
use crate::scene::environment::EnvironmentKind;
use crate::scene::{Environment, Light};
use glam::{Mat3, Mat4, Vec2, Vec3};
use std::f32::consts::PI;

fn to_world(p: &Props) -> Result<Mat4, LoadError> {
    match p.child("to_world") {
        Some(t) if t.tag == "transform" => super::transform::parse(t),
        _ => Ok(Mat4::IDENTITY),
    }
}

/// Add emitter `e` (top level) to the scene.
pub fn add(ctx: &mut Ctx, e: &Elem) -> Result<(), LoadError> {
    let p = Props::new(e);
    let ty = e.ty();
    let m = to_world(&p)?;
    let forward = |v: Option<Vec3>| -> Result<Vec3, LoadError> {
        v.unwrap_or_else(|| m.transform_vector3(Vec3::Z))
            .try_normalize()
            .ok_or_else(|| e.err("the emitter's direction is zero"))
    };
    match ty {
        "point" => {
            let position = p
                .vec3("position")?
                .unwrap_or_else(|| m.transform_point3(Vec3::ZERO));
            let intensity = p.color("intensity")?.unwrap_or(Vec3::ONE);
            ctx.scene.lights.push(Light::Point {
                position,
                intensity,
            });
        }
        "spot" => {
            let cutoff = p.float_or("cutoff_angle", 20.0)?.clamp(1e-3, 90.0);
            let beam = p.float_or("beam_width", cutoff * 0.75)?.clamp(0.0, cutoff);
            ctx.scene.lights.push(Light::Spot {
                position: m.transform_point3(Vec3::ZERO),
                direction: forward(None)?,
                intensity: p.color("intensity")?.unwrap_or(Vec3::ONE),
                inner_cone: beam.to_radians(),
                outer_cone: cutoff.to_radians(),
            });
        }
        "directional" => {
            ctx.scene.lights.push(Light::Directional {
                direction: forward(p.vec3("direction")?)?,
                irradiance: p.color("irradiance")?.unwrap_or(Vec3::ONE),
            });
        }
        "constant" => {
            let c = p.color("radiance")?.unwrap_or(Vec3::ONE);
            set_env(ctx, e, Environment::constant(c.max(Vec3::ZERO)));
        }
        "envmap" => {
            let name = p
                .string("filename")?
                .ok_or_else(|| e.err("an envmap needs a filename"))?;
            let path = ctx.resolver.path(&name.replace('\\', "/"))?;
            let (w, h, texels) = crate::loader::image::load_environment_exr(&path, &e.file)
                .map_err(|err| match e.referencing(err) {
                    LoadError::Invalid { file, message } => LoadError::Invalid {
                        file,
                        message: format!("{message} (convert .hdr maps to EXR, e.g. `oiiotool in.hdr -o out.exr`)"),
                    },
                    other => other,
                })?;
            let scale = p.float_or("scale", 1.0)?.max(0.0);
            let env = from_mitsuba(w, h, texels, &m, scale);
            set_env(ctx, e, env);
        }
        other => {
            return Err(e.err(format!(
                "emitter `{other}` is not supported (point, spot, directional, constant, envmap, and area on shapes); ignoring it would change the picture"
            )));
        }
    }
    ctx.unused(&p, "emitter");
    Ok(())
}

fn set_env(ctx: &mut Ctx, e: &Elem, env: Environment) {
    if ctx.scene.environment.is_some() {
        ctx.warn(
            e,
            "a second environment emitter replaces the first (epbr has one environment)",
        );
    }
    ctx.scene.environment = Some(env);
}

/// Our environment for Mitsuba's envmap texels under `to_world` (its linear part).
pub fn from_mitsuba(w: u32, h: u32, texels: Vec<Vec3>, to_world: &Mat4, scale: f32) -> Environment {
    let r = Mat3::from_mat4(*to_world);
    let x = r * Vec3::X;
    // A pure turn about +Y: keep the texels, set rotation_y.
    let is_y_turn = (r * Vec3::Y - Vec3::Y).length() < 1e-4
        && (x.length() - 1.0).abs() < 1e-4
        && x.y.abs() < 1e-4
        && r.determinant() > 0.0;
    if is_y_turn {
        let a = (-x.z).atan2(x.x);
        return Environment {
            kind: EnvironmentKind::Map {
                width: w,
                height: h,
                texels,
            },
            rotation_y: a + PI,
            scale,
        };
    }
    // Otherwise resample: for each of our texels, the direction it sees, looked up in Mitsuba's.
    let inv = r.inverse();
    let ours = Environment::constant(Vec3::ZERO);
    let src = crate::scene::Texture {
        name: String::new(),
        width: w,
        height: h,
        texels: texels
            .iter()
            .map(|t| t.extend(1.0))
            .collect::<Vec<_>>()
            .into(),
        wrap_s: crate::scene::WrapMode::Repeat,
        wrap_t: crate::scene::WrapMode::ClampToEdge,
        filter: crate::scene::texture::Filter::Bilinear,
    };
    let mut out = Vec::with_capacity((w * h) as usize);
    for j in 0..h {
        for i in 0..w {
            let d = ours.uv_to_direction((i as f32 + 0.5) / w as f32, (j as f32 + 0.5) / h as f32);
            let l = (inv * d).normalize_or_zero();
            let uv = mitsuba_uv(l);
            out.push(src.sample(uv).truncate());
        }
    }
    Environment {
        kind: EnvironmentKind::Map {
            width: w,
            height: h,
            texels: out,
        },
        rotation_y: 0.0,
        scale,
    }
}

/// Mitsuba's envmap coordinates of a local direction.
pub fn mitsuba_uv(d: Vec3) -> Vec2 {
    let u = (d.x.atan2(-d.z) / (2.0 * PI)).rem_euclid(1.0);
    let v = d.y.clamp(-1.0, 1.0).acos() / PI;
    Vec2::new(u, v)
}
