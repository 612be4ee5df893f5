//! Writing results: scanline EXRs (beauty, intrinsic buffers), sRGB PNG previews, the
//! metadata JSON and the resumable checkpoint. Every file is written atomically: to a
//! temporary file beside it, then renamed, so a reader never sees half a file.
//!
//! Depends on `render` (the film) only; knows no scene.

pub mod checkpoint;
pub mod exr_io;
pub mod images;
pub mod preview;

use std::io::Write;
use std::path::{Path, PathBuf};

/// Errors of the output layer, each naming the file.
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
