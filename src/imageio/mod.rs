//! Image files: scanline EXRs of named channels (read and write), 8-bit sRGB PNG previews,
//! and atomic writes (a temporary file beside the target, then a rename, so a reader never
//! sees half a file).
//!
//! Knows no film, no scene and no tracer: the renderer's output layer, the compositor and the
//! metrics all read and write images through it. Depends on `channels` and `math` only.

pub mod exposure;
pub mod exr;
mod exr_zip;
pub mod preview;

use std::io::Write;
use std::path::{Path, PathBuf};

/// Errors of reading or writing an image or file, each naming the file.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    #[error("cannot write {path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot write EXR {path}: {message}")]
    Exr { path: PathBuf, message: String },
    #[error("cannot read {path}: {message}")]
    Read { path: PathBuf, message: String },
}

fn tmp_path(path: &Path) -> PathBuf {
    let mut name = path
        .file_name()
        .map(|n| n.to_os_string())
        .unwrap_or_default();
    name.push(format!(".tmp{}", std::process::id()));
    path.with_file_name(name)
}

/// Write `path` atomically with the bytes `write` produces into a temporary file.
pub fn write_atomic(
    path: &Path,
    write: impl FnOnce(&Path) -> Result<(), OutputError>,
) -> Result<(), OutputError> {
    let tmp = tmp_path(path);
    let res = write(&tmp).and_then(|_| {
        std::fs::rename(&tmp, path).map_err(|e| OutputError::Io {
            path: path.to_path_buf(),
            source: e,
        })
    });
    if res.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    res
}

/// Write bytes atomically.
pub fn write_bytes_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    write_atomic(path, |tmp| {
        let io = |e| OutputError::Io {
            path: path.to_path_buf(),
            source: e,
        };
        let mut f = std::fs::File::create(tmp).map_err(io)?;
        f.write_all(bytes).map_err(io)?;
        f.sync_all().map_err(io)
    })
}

/// One image channel.
#[derive(Clone, Debug)]
pub enum ChannelData {
    F32(Vec<f32>),
    U32(Vec<u32>),
}

/// A named channel of a row-major image (row 0 at the top).
#[derive(Clone, Debug)]
pub struct Channel {
    pub name: String,
    pub data: ChannelData,
}

impl Channel {
    pub fn f32(name: &str, data: Vec<f32>) -> Self {
        Channel {
            name: name.to_string(),
            data: ChannelData::F32(data),
        }
    }
}

/// Find a float channel by name.
pub fn find<'a>(channels: &'a [Channel], name: &str) -> Option<&'a [f32]> {
    channels
        .iter()
        .find(|c| c.name == name)
        .and_then(|c| match &c.data {
            ChannelData::F32(v) => Some(v.as_slice()),
            ChannelData::U32(_) => None,
        })
}
