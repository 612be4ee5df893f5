//! Reading what `epbr compare` compares, with every check done before anything is computed or
//! written: an HDR RGB image (OpenEXR with channels R, G, B, finite everywhere), and the
//! reference's X (`x.exr`: alpha, transparency, metallic, roughness) for the masks. Each error
//! names the file and the problem.

use crate::imageio::exr::read_exr;
use std::path::{Path, PathBuf};

/// An RGB image, row-major, row 0 at the top.
#[derive(Clone, Debug)]
pub struct Image {
    pub width: usize,
    pub height: usize,
    pub px: Vec<[f32; 3]>,
}

/// Why a comparison could not be made.
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    /// A file that cannot be used, with the reason.
    #[error("{}: {message}", path.display())]
    Input { path: PathBuf, message: String },
    /// Arguments that do not fit together.
    #[error("{0}")]
    Usage(String),
    /// Writing an output failed.
    #[error(transparent)]
    Output(#[from] crate::imageio::OutputError),
}

pub(crate) fn bad(path: &Path, message: impl Into<String>) -> CompareError {
    CompareError::Input {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

/// What the first bytes of a file say it is.
fn sniff(path: &Path) -> Result<&'static str, CompareError> {
    use std::io::Read;
    let mut head = [0u8; 4];
    let mut f = std::fs::File::open(path).map_err(|e| bad(path, format!("cannot open: {e}")))?;
    let n = f
        .read(&mut head)
        .map_err(|e| bad(path, format!("cannot read: {e}")))?;
    Ok(match &head[..n] {
        [0x76, 0x2f, 0x31, 0x01] => "exr",
        [0x89, b'P', b'N', b'G'] => "PNG",
        [0xff, 0xd8, 0xff, _] => "JPEG",
        _ => "unknown",
    })
}

/// Read the EXR at `path` (after checking it is one), returning (width, height, channels).
fn open_exr(path: &Path) -> Result<crate::imageio::exr::ExrImage, CompareError> {
    if !path.exists() {
        return Err(bad(path, "no such file"));
    }
    if path.is_dir() {
        return Err(bad(path, "is a folder, not an image"));
    }
    match sniff(path)? {
        "exr" => {}
        kind @ ("PNG" | "JPEG") => {
            return Err(bad(
                path,
                format!(
                    "is a {kind} (8-bit display values); epbr compare needs linear HDR values: \
                     an OpenEXR image such as a render's beauty.exr or epbr compose's output"
                ),
            ));
        }
        _ => return Err(bad(path, "is not an OpenEXR image")),
    }
    read_exr(path).map_err(|e| bad(path, format!("cannot read the EXR: {e}")))
}

/// The first non-finite value of `data` (channel `name`), as an error naming the pixel.
fn check_finite(path: &Path, name: &str, data: &[f32], width: usize) -> Result<(), CompareError> {
    let n = data.iter().filter(|v| !v.is_finite()).count();
    if let Some(i) = data.iter().position(|v| !v.is_finite()) {
        return Err(bad(
            path,
            format!(
                "channel {name} has {n} non-finite value(s) (NaN or infinity), the first {} at \
                 pixel ({}, {})",
                data[i],
                i % width,
                i / width
            ),
        ));
    }
    Ok(())
}

/// Read an HDR RGB image: an OpenEXR with channels R, G, B, all finite.
pub fn read_hdr(path: &Path) -> Result<Image, CompareError> {
    let exr = open_exr(path)?;
    let names: Vec<&str> = exr.channels.iter().map(|(n, _)| n.as_str()).collect();
    let mut rgb = Vec::with_capacity(3);
    for c in ["R", "G", "B"] {
        let data = exr.channel(c).ok_or_else(|| {
            bad(
                path,
                format!(
                    "has no channel {c} (channels: {}); an RGB image is needed",
                    names.join(" ")
                ),
            )
        })?;
        check_finite(path, c, data, exr.width)?;
        rgb.push(data);
    }
    let px = (0..exr.width * exr.height)
        .map(|i| [rgb[0][i], rgb[1][i], rgb[2][i]])
        .collect();
    Ok(Image {
        width: exr.width,
        height: exr.height,
        px,
    })
}

/// The X channels the masks need, per pixel.
pub struct XChannels {
    pub width: usize,
    pub height: usize,
    pub alpha: Vec<f32>,
    pub t: Vec<f32>,
    pub m: Vec<f32>,
    pub r: Vec<f32>,
}

/// Read the mask channels `alpha.A`, `T.Y`, `M.Y`, `R.Y` of an `x.exr`.
pub fn read_x(path: &Path) -> Result<XChannels, CompareError> {
    let exr = open_exr(path)?;
    let want = ["alpha.A", "T.Y", "M.Y", "R.Y"];
    let missing: Vec<&str> = want
        .iter()
        .copied()
        .filter(|c| exr.channel(c).is_none())
        .collect();
    if !missing.is_empty() {
        return Err(bad(
            path,
            format!(
                "is missing the channel(s) {} that the masks need (an x.exr written by epbr \
                 render has them)",
                missing.join(", ")
            ),
        ));
    }
    let mut out = Vec::new();
    for c in want {
        let data = exr.channel(c).unwrap();
        check_finite(path, c, data, exr.width)?;
        out.push(data.to_vec());
    }
    let r = out.pop().unwrap();
    let m = out.pop().unwrap();
    let t = out.pop().unwrap();
    let alpha = out.pop().unwrap();
    Ok(XChannels {
        width: exr.width,
        height: exr.height,
        alpha,
        t,
        m,
        r,
    })
}

/// Error unless `a` (from `pa`) and `b` (from `pb`) have the same size.
pub fn same_size(
    pa: &Path,
    (wa, ha): (usize, usize),
    pb: &Path,
    (wb, hb): (usize, usize),
) -> Result<(), CompareError> {
    if (wa, ha) != (wb, hb) {
        return Err(bad(
            pa,
            format!(
                "is {wa}x{ha} but {} is {wb}x{hb}; the images must have the same size",
                pb.display()
            ),
        ));
    }
    Ok(())
}
