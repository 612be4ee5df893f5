//! 8-bit sRGB PNG previews. Tonemap (documented in the README): linear radiance is clamped
//! to [0, 1] and sRGB-encoded, with no exposure change, so a preview pixel is exactly the
//! display value of the HDR pixel where it is below 1.

use super::{Channel, find};
use super::{OutputError, write_atomic};
use crate::math::color::linear_to_srgb;
use std::path::Path;

fn save_rgb(path: &Path, width: u32, height: u32, rgb: Vec<u8>) -> Result<(), OutputError> {
    write_atomic(path, |tmp| {
        image::save_buffer_with_format(
            tmp,
            &rgb,
            width,
            height,
            image::ColorType::Rgb8,
            image::ImageFormat::Png,
        )
        .map_err(|e| OutputError::Exr {
            path: path.to_path_buf(),
            message: e.to_string(),
        })
    })
}

fn to_u8(v: f32) -> u8 {
    (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
}

/// How a buffer is mapped to display values.
#[derive(Clone, Copy)]
enum Map {
    /// Radiance-like: sRGB-encode, clamp.
    Srgb,
    /// Unit vectors: n * 0.5 + 0.5.
    Normal,
    /// Scalars in [0, 1] as grey.
    Linear,
    /// Depths: grey, 0 at the nearest and 1 at the farthest finite value.
    Range,
}

/// Write a preview of channels `names` (1 or 3 of them) to `path`.
fn preview(
    path: &Path,
    width: u32,
    height: u32,
    channels: &[Channel],
    names: &[&str],
    map: Map,
) -> Result<(), OutputError> {
    let data: Vec<&[f32]> = names.iter().filter_map(|n| find(channels, n)).collect();
    if data.len() != names.len() {
        return Ok(());
    }
    let (lo, hi) = data[0]
        .iter()
        .filter(|v| v.is_finite())
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let n = width as usize * height as usize;
    let mut rgb = Vec::with_capacity(n * 3);
    for i in 0..n {
        for c in 0..3 {
            let v = data[c.min(data.len() - 1)][i];
            rgb.push(match map {
                Map::Srgb => to_u8(linear_to_srgb(v)),
                Map::Normal => to_u8(v * 0.5 + 0.5),
                Map::Linear => to_u8(v),
                Map::Range => {
                    if v.is_finite() && hi > lo {
                        to_u8((v - lo) / (hi - lo))
                    } else {
                        0
                    }
                }
            });
        }
    }
    save_rgb(path, width, height, rgb)
}

/// The beauty preview.
pub fn write_beauty_png(
    path: &Path,
    width: u32,
    height: u32,
    beauty: &[Channel],
) -> Result<(), OutputError> {
    preview(path, width, height, beauty, &["R", "G", "B"], Map::Srgb)
}

/// One PNG per intrinsic buffer present in `x`, into folder `dir`.
pub fn write_x_pngs(dir: &Path, width: u32, height: u32, x: &[Channel]) -> Result<(), OutputError> {
    std::fs::create_dir_all(dir).map_err(|e| OutputError::Io {
        path: dir.to_path_buf(),
        source: e,
    })?;
    let rgb = |p: &str| [format!("{p}.R"), format!("{p}.G"), format!("{p}.B")];
    for p in [
        "A", "Le", "E", "S1", "S2", "Q", "B", "Lem", "Ld", "Ls", "Lt", "Lm",
    ] {
        let n = rgb(p);
        let names: Vec<&str> = n.iter().map(|s| s.as_str()).collect();
        preview(
            &dir.join(format!("{p}.png")),
            width,
            height,
            x,
            &names,
            Map::Srgb,
        )?;
    }
    preview(
        &dir.join("N.png"),
        width,
        height,
        x,
        &["N.X", "N.Y", "N.Z"],
        Map::Normal,
    )?;
    preview(
        &dir.join("Nw.png"),
        width,
        height,
        x,
        &["Nw.X", "Nw.Y", "Nw.Z"],
        Map::Normal,
    )?;
    for (file, ch) in [
        ("R", "R.Y"),
        ("M", "M.Y"),
        ("T", "T.Y"),
        ("ks", "ks.Y"),
        ("ksm", "ksm.Y"),
        ("alpha", "alpha.A"),
    ] {
        preview(
            &dir.join(format!("{file}.png")),
            width,
            height,
            x,
            &[ch],
            Map::Linear,
        )?;
    }
    preview(&dir.join("D.png"), width, height, x, &["D.Z"], Map::Range)?;
    Ok(())
}
