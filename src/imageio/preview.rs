//! 8-bit sRGB PNG previews. Tonemap (documented in the README): linear radiance is clamped
//! to [0, 1] and sRGB-encoded, with no exposure change, so a preview pixel is exactly the
//! display value of the HDR pixel where it is below 1. Scalar buffers are grey (one-channel
//! PNGs). Rows are converted in parallel and the previews of a view are encoded in parallel
//! (on the caller's rayon pool).

use super::{Channel, find};
use super::{OutputError, write_atomic};
use crate::math::color::linear_to_srgb;
use image::ImageEncoder;
use image::codecs::png::{CompressionType, FilterType, PngEncoder};
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// Encode 8-bit pixels (`channels` = 1 grey or 3 RGB per pixel) as a PNG at `path`.
pub fn save_png(
    path: &Path,
    width: u32,
    height: u32,
    channels: u8,
    pixels: &[u8],
) -> Result<(), OutputError> {
    let color = match channels {
        1 => image::ExtendedColorType::L8,
        _ => image::ExtendedColorType::Rgb8,
    };
    write_atomic(path, |tmp| {
        let io = |e| OutputError::Io {
            path: path.to_path_buf(),
            source: e,
        };
        let file = std::fs::File::create(tmp).map_err(io)?;
        let mut w = std::io::BufWriter::with_capacity(1 << 20, file);
        PngEncoder::new_with_quality(&mut w, CompressionType::Fast, FilterType::Adaptive)
            .write_image(pixels, width, height, color)
            .map_err(|e| OutputError::Exr {
                path: path.to_path_buf(),
                message: e.to_string(),
            })?;
        std::io::Write::flush(&mut w).map_err(io)
    })
}

fn to_u8(v: f32) -> u8 {
    (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
}

/// How a buffer is mapped to display values.
#[derive(Clone, Copy, Debug)]
pub enum Map {
    /// Radiance-like: multiply by a scale (1 = no exposure change), sRGB-encode, clamp.
    Srgb(f32),
    /// Unit vectors: n * 0.5 + 0.5.
    Normal,
    /// Scalars in [0, 1] as grey.
    Linear,
    /// Depths: grey, 0 at the nearest and 1 at the farthest finite value.
    Range,
}

/// One preview to write: a file, the channels it shows (1 or 3) and the mapping.
pub struct Preview {
    pub path: PathBuf,
    pub names: Vec<String>,
    pub map: Map,
}

impl Preview {
    pub fn new(path: PathBuf, names: &[&str], map: Map) -> Self {
        Preview {
            path,
            names: names.iter().map(|s| s.to_string()).collect(),
            map,
        }
    }
}

/// Write one preview; channels it names that are absent make it a no-op.
fn write_preview(
    p: &Preview,
    width: u32,
    height: u32,
    channels: &[Channel],
) -> Result<(), OutputError> {
    let data: Vec<&[f32]> = p.names.iter().filter_map(|n| find(channels, n)).collect();
    if data.len() != p.names.len() || data.is_empty() {
        return Ok(());
    }
    let (lo, hi) = match p.map {
        Map::Range => data[0]
            .par_iter()
            .filter(|v| v.is_finite())
            .fold(
                || (f32::INFINITY, f32::NEG_INFINITY),
                |(a, b), &v| (a.min(v), b.max(v)),
            )
            .reduce(
                || (f32::INFINITY, f32::NEG_INFINITY),
                |x, y| (x.0.min(y.0), x.1.max(y.1)),
            ),
        _ => (0.0, 1.0),
    };
    let map = |v: f32| match p.map {
        Map::Srgb(scale) => to_u8(linear_to_srgb(v * scale)),
        Map::Normal => to_u8(v * 0.5 + 0.5),
        Map::Linear => to_u8(v),
        Map::Range => {
            if v.is_finite() && hi > lo {
                to_u8((v - lo) / (hi - lo))
            } else {
                0
            }
        }
    };
    let k = data.len();
    let w = width as usize;
    let mut px = vec![0u8; w * height as usize * k];
    px.par_chunks_mut(w * k).enumerate().for_each(|(y, row)| {
        for x in 0..w {
            for (c, d) in data.iter().enumerate() {
                row[x * k + c] = map(d[y * w + x]);
            }
        }
    });
    save_png(&p.path, width, height, k as u8, &px)
}

/// Write previews in parallel.
pub fn write_previews(
    previews: &[Preview],
    width: u32,
    height: u32,
    channels: &[Channel],
) -> Result<(), OutputError> {
    previews
        .par_iter()
        .try_for_each(|p| write_preview(p, width, height, channels))
}

/// The beauty preview.
pub fn write_beauty_png(
    path: &Path,
    width: u32,
    height: u32,
    beauty: &[Channel],
) -> Result<(), OutputError> {
    write_previews(&[beauty_preview(path)], width, height, beauty)
}

/// The preview of the beauty channels R, G, B (no exposure change).
pub fn beauty_preview(path: &Path) -> Preview {
    Preview::new(path.to_path_buf(), &["R", "G", "B"], Map::Srgb(1.0))
}

/// One PNG per intrinsic buffer (those absent from the channels are skipped), into `dir`.
pub fn x_previews(dir: &Path) -> Vec<Preview> {
    let mut out = Vec::new();
    for p in [
        "A", "Le", "E", "S1", "S2", "Q", "B", "Lem", "Ld", "Ls", "Lt", "Lm",
    ] {
        let names = [format!("{p}.R"), format!("{p}.G"), format!("{p}.B")];
        let names: Vec<&str> = names.iter().map(|s| s.as_str()).collect();
        out.push(Preview::new(
            dir.join(format!("{p}.png")),
            &names,
            Map::Srgb(1.0),
        ));
    }
    out.push(Preview::new(
        dir.join("N.png"),
        &["N.X", "N.Y", "N.Z"],
        Map::Normal,
    ));
    out.push(Preview::new(
        dir.join("Nw.png"),
        &["Nw.X", "Nw.Y", "Nw.Z"],
        Map::Normal,
    ));
    for (file, ch) in [
        ("R", "R.Y"),
        ("M", "M.Y"),
        ("T", "T.Y"),
        ("ks", "ks.Y"),
        ("ksm", "ksm.Y"),
        ("alpha", "alpha.A"),
    ] {
        out.push(Preview::new(
            dir.join(format!("{file}.png")),
            &[ch],
            Map::Linear,
        ));
    }
    out.push(Preview::new(dir.join("D.png"), &["D.Z"], Map::Range));
    out
}

/// One PNG per intrinsic buffer, into folder `dir` (created).
pub fn write_x_pngs(dir: &Path, width: u32, height: u32, x: &[Channel]) -> Result<(), OutputError> {
    std::fs::create_dir_all(dir).map_err(|e| OutputError::Io {
        path: dir.to_path_buf(),
        source: e,
    })?;
    write_previews(&x_previews(dir), width, height, x)
}
