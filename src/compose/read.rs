//! Buffers from a render folder: `x.exr` (every channel checked; the groups a composition
//! needs become planes), `beauty.exr` when asked,
//! and from `meta.json` the camera intrinsics and the names of materials and objects.

use super::ComposeError;
use super::buffers::{Buffers, Ch, Intrinsics, Names, Plane, check_finite};
use crate::imageio::exr::{ExrImage, read_exr};
use glam::Vec3;
use rayon::prelude::*;
use std::collections::HashMap;
use std::path::Path;

/// Read `dir/x.exr` (and `dir/beauty.exr` when `needed` has [`Ch::Beauty`]) and
/// `dir/meta.json` if present. Every channel of the files is checked; the groups in `needed`
/// that the file has become planes (the caller reports the ones it lacks).
pub fn read_render_dir(dir: &Path, needed: &[Ch]) -> Result<Buffers, ComposeError> {
    let xp = dir.join("x.exr");
    let x = read_exr(&xp).map_err(|e| ComposeError::Input(e.to_string()))?;
    let file = xp.display().to_string();
    let mut buf = Buffers::new(x.width, x.height, file.clone());
    check_all(&x, &file)?;
    let (w, h) = (x.width, x.height);
    let mut channels: HashMap<String, Vec<f32>> = x.channels.into_iter().collect();
    for &ch in needed.iter().filter(|&&c| c != Ch::Beauty) {
        if let Some(p) = take_plane(&mut channels, ch, w * h) {
            buf.insert(ch, p, format!("{file} ({})", ch.exr_names().join(" ")))?;
        }
    }
    if needed.contains(&Ch::Beauty) {
        let bp = dir.join("beauty.exr");
        let b = read_exr(&bp).map_err(|e| ComposeError::Input(e.to_string()))?;
        let bfile = bp.display().to_string();
        if (b.width, b.height) != (w, h) {
            return Err(ComposeError::Input(format!(
                "{bfile} is {}x{}, {file} is {w}x{h}",
                b.width, b.height
            )));
        }
        check_all(&b, &bfile)?;
        let mut bc: HashMap<String, Vec<f32>> = b.channels.into_iter().collect();
        let p = take_plane(&mut bc, Ch::Beauty, w * h).ok_or_else(|| {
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

/// Every float channel of a render's file: no NaN, infinities only as +inf of D and dist on
/// background pixels (alpha = 0). Channels are checked in parallel; the first bad one in the
/// file's order is reported.
fn check_all(img: &ExrImage, file: &str) -> Result<(), ComposeError> {
    let alpha = img.channel("alpha.A");
    let results: Vec<Result<(), ComposeError>> = img
        .channels
        .par_iter()
        .map(|(name, v)| {
            if name.ends_with(".I") {
                return Ok(());
            }
            let depth_like = name == "D.Z" || name == "dist.Z";
            check_finite(file, name, img.width, v, |i| {
                depth_like && alpha.is_some_and(|a| a[i] == 0.0)
            })
        })
        .collect();
    results.into_iter().collect()
}

/// Take the group `ch` out of channels read with the renderer's names, if all are there.
fn take_plane(channels: &mut HashMap<String, Vec<f32>>, ch: Ch, n: usize) -> Option<Plane> {
    let names = ch.exr_names();
    if !names.iter().all(|c| channels.contains_key(*c)) {
        return None;
    }
    let mut data: Vec<Vec<f32>> = names.iter().map(|c| channels.remove(*c).unwrap()).collect();
    Some(if ch.is_id() {
        Plane::Id(data[0].par_iter().map(|&v| v as u32).collect())
    } else if data.len() == 3 {
        Plane::Rgb(
            (0..n)
                .into_par_iter()
                .map(|i| Vec3::new(data[0][i], data[1][i], data[2][i]))
                .collect(),
        )
    } else {
        Plane::Scalar(data.pop().unwrap())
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
