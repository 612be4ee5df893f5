//! Buffers from a render folder: `x.exr` (every channel checked), `beauty.exr` when asked,
//! and from `meta.json` the camera intrinsics and the names of materials and objects.

use super::ComposeError;
use super::buffers::{Buffers, Ch, Intrinsics, Names, Plane, check_finite};
use crate::imageio::exr::{ExrImage, read_exr};
use glam::Vec3;
use std::path::Path;

/// Read `dir/x.exr` (and `dir/beauty.exr` when `with_beauty`), `dir/meta.json` if present.
pub fn read_render_dir(dir: &Path, with_beauty: bool) -> Result<Buffers, ComposeError> {
    let xp = dir.join("x.exr");
    let x = read_exr(&xp).map_err(|e| ComposeError::Input(e.to_string()))?;
    let file = xp.display().to_string();
    let mut buf = Buffers::new(x.width, x.height, file.clone());
    // Background (alpha = 0) decides where D and dist may be +inf.
    let alpha = x.channel("alpha.A");
    if let Some(a) = alpha {
        check_finite(&file, "alpha.A", x.width, a, |_| false)?;
    }
    for (name, v) in &x.channels {
        if name.ends_with(".I") {
            continue;
        }
        let depth_like = name == "D.Z" || name == "dist.Z";
        check_finite(&file, name, x.width, v, |i| {
            depth_like && alpha.is_some_and(|a| a[i] == 0.0)
        })?;
    }
    for ch in Ch::ALL {
        if ch == Ch::Beauty {
            continue;
        }
        if let Some(p) = plane(&x, ch) {
            buf.insert(ch, p, format!("{file} ({})", ch.exr_names().join(" ")))?;
        }
    }
    if with_beauty {
        let bp = dir.join("beauty.exr");
        let b = read_exr(&bp).map_err(|e| ComposeError::Input(e.to_string()))?;
        let bfile = bp.display().to_string();
        if (b.width, b.height) != (x.width, x.height) {
            return Err(ComposeError::Input(format!(
                "{bfile} is {}x{}, {file} is {}x{}",
                b.width, b.height, x.width, x.height
            )));
        }
        for (name, v) in &b.channels {
            check_finite(&bfile, name, b.width, v, |_| false)?;
        }
        let p = plane(&b, Ch::Beauty).ok_or_else(|| {
            ComposeError::Input(format!("{bfile} lacks one of the channels R, G, B"))
        })?;
        buf.insert(Ch::Beauty, p, bfile)?;
    }
    let meta = dir.join("meta.json");
    if meta.is_file() {
        read_meta(&meta, &mut buf)?;
    }
    Ok(buf)
}

/// The group `ch` from an EXR read with the renderer's names, if every channel is there.
pub fn plane(img: &ExrImage, ch: Ch) -> Option<Plane> {
    let names = ch.exr_names();
    let data: Vec<&[f32]> = names
        .iter()
        .map(|n| img.channel(n))
        .collect::<Option<_>>()?;
    Some(if ch.is_id() {
        Plane::Id(data[0].iter().map(|&v| v as u32).collect())
    } else if data.len() == 3 {
        Plane::Rgb(
            (0..img.width * img.height)
                .map(|i| Vec3::new(data[0][i], data[1][i], data[2][i]))
                .collect(),
        )
    } else {
        Plane::Scalar(data[0].to_vec())
    })
}

/// Intrinsics and names from a render's `meta.json`.
fn read_meta(path: &Path, buf: &mut Buffers) -> Result<(), ComposeError> {
    let bad = |m: String| ComposeError::Input(format!("{}: {m}", path.display()));
    let text = std::fs::read(path).map_err(|e| bad(e.to_string()))?;
    let meta: serde_json::Value = serde_json::from_slice(&text).map_err(|e| bad(e.to_string()))?;
    let cam = &meta["camera"];
    if let (Some(f), Some(pp)) = (
        cam["focal_length_px"].as_f64(),
        cam["principal_point_px"].as_array(),
    ) {
        let (w, h) = (cam["width"].as_u64(), cam["height"].as_u64());
        if (w, h) != (Some(buf.width as u64), Some(buf.height as u64)) {
            return Err(bad(format!(
                "the camera is {w:?}x{h:?} but x.exr is {}x{}",
                buf.width, buf.height
            )));
        }
        let c = |i: usize| pp.get(i).and_then(|v| v.as_f64());
        match (c(0), c(1)) {
            (Some(cx), Some(cy)) if f > 0.0 && f.is_finite() => {
                buf.camera = Some(Intrinsics {
                    focal_px: f as f32,
                    cx: cx as f32,
                    cy: cy as f32,
                })
            }
            _ => {
                return Err(bad(
                    "camera.principal_point_px or focal_length_px is invalid".into(),
                ));
            }
        }
    }
    buf.names = Names {
        materials: names(&meta["materials"]),
        objects: names(&meta["objects"]),
    };
    Ok(())
}

fn names(v: &serde_json::Value) -> Vec<(u32, String)> {
    v.as_array()
        .map(|a| {
            a.iter()
                .filter_map(|e| Some((e["id"].as_u64()? as u32, e["name"].as_str()?.to_string())))
                .collect()
        })
        .unwrap_or_default()
}
