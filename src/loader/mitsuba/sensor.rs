//! Mitsuba sensors into epbr cameras: `perspective` (and `thinlens` without its lens), `fov`
//! with `fov_axis` (x, y, diagonal, smaller, larger) or `focal_length`, `to_world`, the film's
//! size, its reconstruction filter and the sampler's `sample_count`.
//!
//! Frames: a Mitsuba camera looks down its local +Z with +Y up, and image-right is local -X
//! (`lookat` puts +X at up x forward); an epbr camera looks down -Z with +X image-right. So
//! `world_from_camera` = (-X, +Y, -Z, origin) of Mitsuba's `to_world`, normalised.

use super::Ctx;
use super::parse::Elem;
use super::props::Props;
use crate::loader::error::LoadError;
use crate::scene::Camera;
use glam::Mat4;

/// Mitsuba's default film size.
pub const DEFAULT_FILM: (u32, u32) = (768, 576);

/// Vertical field of view (radians) of a `fov` (degrees) along `axis` for a w x h image.
pub fn yfov(fov_deg: f32, axis: &str, w: u32, h: u32) -> Option<f32> {
    let t = (0.5 * fov_deg.to_radians()).tan();
    let (w, h) = (w as f32, h as f32);
    let axis = match axis {
        "smaller" => {
            if w < h {
                "x"
            } else {
                "y"
            }
        }
        "larger" => {
            if w > h {
                "x"
            } else {
                "y"
            }
        }
        a => a,
    };
    let ty = match axis {
        "x" => t * h / w,
        "y" => t,
        "diagonal" => t * h / (w * w + h * h).sqrt(),
        _ => return None,
    };
    Some(2.0 * ty.atan())
}

/// Mitsuba's `to_world` of a sensor as an epbr world-from-camera matrix.
pub fn world_from_camera(m: &Mat4) -> Option<Mat4> {
    let right = (-m.x_axis.truncate()).try_normalize()?;
    let up = m.y_axis.truncate().try_normalize()?;
    let back = (-m.z_axis.truncate()).try_normalize()?;
    Some(Mat4::from_cols(
        right.extend(0.0),
        up.extend(0.0),
        back.extend(0.0),
        m.w_axis.truncate().extend(1.0),
    ))
}

/// Add sensor `e` as a camera; returns the sampler's sample count if it gives one.
pub fn add(ctx: &mut Ctx, e: &Elem) -> Result<Option<u32>, LoadError> {
    let p = Props::new(e);
    let ty = e.ty();
    match ty {
        "perspective" => {}
        "thinlens" => {
            ctx.warn(
                e,
                "thinlens is rendered as a pinhole camera (no depth of field)",
            );
            p.float("aperture_radius")?;
            p.float("focus_distance")?;
        }
        other => {
            return Err(e.err(format!(
                "sensor `{other}` is not supported (perspective, thinlens)"
            )));
        }
    }
    let (mut w, mut h) = DEFAULT_FILM;
    let mut spp = None;
    for c in &e.children {
        let cp = Props::new(c);
        match c.tag.as_str() {
            "film" => {
                if c.ty() != "hdrfilm" {
                    ctx.warn(c, &format!("film `{}` is read as an hdrfilm", c.ty()));
                }
                let dim = |k: &str, d: u32| -> Result<u32, LoadError> {
                    match cp.int(k)? {
                        Some(v) if (1..=32768).contains(&v) => Ok(v as u32),
                        Some(v) => Err(c.err(format!("film {k} {v} is out of range (1..=32768)"))),
                        None => Ok(d),
                    }
                };
                w = dim("width", w)?;
                h = dim("height", h)?;
                if cp.int("crop_width")?.is_some() || cp.int("crop_offset_x")?.is_some() {
                    ctx.warn(c, "film crop window ignored: the whole image is rendered");
                }
                for k in [
                    "pixel_format",
                    "component_format",
                    "file_format",
                    "sample_border",
                ] {
                    let _ = cp.child(k);
                }
                let filt = c.children.iter().find(|f| f.tag == "rfilter");
                match filt.map(|f| f.ty()) {
                    Some("box") => {}
                    Some(f) => ctx.warn(c, &format!("rfilter `{f}` is rendered with epbr's one-pixel box filter (slightly sharper)")),
                    None => ctx.warn(c, "no rfilter: Mitsuba's default gaussian is rendered with epbr's one-pixel box filter (slightly sharper)"),
                }
                ctx.unused(&cp, "film");
            }
            "sampler" => {
                if let Some(n) = cp.int("sample_count")? {
                    spp = Some(n.clamp(1, 1 << 24) as u32);
                }
                let _ = cp.child("seed");
            }
            _ => {}
        }
    }
    let m = match p.child("to_world") {
        Some(t) if t.tag == "transform" => super::transform::parse(t)?,
        _ => Mat4::IDENTITY,
    };
    let Some(world) = world_from_camera(&m) else {
        return Err(e.err("the sensor's to_world is degenerate"));
    };
    let mirrored = world
        .x_axis
        .truncate()
        .cross(world.y_axis.truncate())
        .dot(world.z_axis.truncate())
        < 0.0;
    if mirrored {
        ctx.warn(
            e,
            "the sensor's to_world mirrors the image; it is kept (the camera frame is left-handed)",
        );
    }
    let axis = p.string("fov_axis")?.unwrap_or("x");
    let fov = match (p.float("fov")?, p.string("focal_length")?) {
        (Some(f), _) => f,
        (None, fl) => {
            // 35 mm film: fov_x = 2 atan(36 / (2 f)).
            let f = fl.unwrap_or("50mm").trim_end_matches("mm").trim();
            let f: f32 = f
                .parse()
                .ok()
                .filter(|f: &f32| *f > 0.0)
                .ok_or_else(|| e.err(format!("focal_length `{f}`")))?;
            (2.0 * (18.0 / f).atan()).to_degrees()
        }
    };
    let axis = if p.string("focal_length")?.is_some() && p.float("fov")?.is_none() {
        "x"
    } else {
        axis
    };
    if !(fov > 0.0 && fov < 180.0) {
        return Err(e.err(format!("fov {fov} is outside (0, 180)")));
    }
    let yfov = yfov(fov, axis, w, h).ok_or_else(|| {
        e.err(format!(
            "fov_axis `{axis}` (x, y, diagonal, smaller or larger)"
        ))
    })?;
    if let Some(nc) = p.float("near_clip")?
        && nc > 0.011
    {
        ctx.warn(
            e,
            &format!("near_clip {nc} is not applied: epbr cameras see from the pinhole on"),
        );
    }
    p.float("far_clip")?;
    let name = e.attr("id").map(String::from).unwrap_or_else(|| {
        if ctx.scene.cameras.is_empty() {
            "main".into()
        } else {
            format!("camera{}", ctx.scene.cameras.len())
        }
    });
    ctx.scene.cameras.push(Camera {
        name,
        world_from_camera: world,
        yfov,
        width: w,
        height: h,
    });
    ctx.unused(&p, "sensor");
    Ok(spp)
}
