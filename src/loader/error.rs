//! The loader's error type. Every variant names the file it is about and, where it applies,
//! the file that referenced it, so a user can find the problem without a debugger.

use std::path::{Path, PathBuf};

/// Why a scene could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// A file (the scene itself, a buffer, a texture, an MTL library) does not exist.
    #[error("{}: file not found{}", .path.display(), by(.referenced_by))]
    NotFound {
        path: PathBuf,
        referenced_by: Option<PathBuf>,
    },

    /// A file exists but could not be read.
    #[error("{}: cannot read{}: {source}", .path.display(), by(.referenced_by))]
    Io {
        path: PathBuf,
        referenced_by: Option<PathBuf>,
        #[source]
        source: std::io::Error,
    },

    /// A reference that is absolute, has a URL scheme, or leaves the scene's folder.
    #[error("{}: refused reference `{uri}`: {reason}", .file.display())]
    UnsafePath {
        file: PathBuf,
        uri: String,
        reason: &'static str,
    },

    /// Malformed content: bad JSON/TOML/OBJ, a truncated buffer, an accessor out of range,
    /// an undecodable image, an invalid value.
    #[error("{}: {message}", .file.display())]
    Invalid { file: PathBuf, message: String },

    /// A size claim above the loader's limits (checked before anything is allocated).
    #[error("{}: {what} is too large ({size}; the limit is {limit})", .file.display())]
    TooLarge {
        file: PathBuf,
        what: String,
        size: u64,
        limit: u64,
    },

    /// A glTF extension listed in `extensionsRequired` that the loader does not implement.
    #[error("{}: required glTF extension `{name}` is not supported: {hint}", .file.display())]
    UnsupportedExtension {
        file: PathBuf,
        name: String,
        /// How to convert the file into one epbr reads.
        hint: String,
    },

    /// The scene loaded but holds nothing a camera could see.
    #[error("{}: nothing to render: {reason}", .file.display())]
    Empty { file: PathBuf, reason: String },

    /// The path is not something the loader knows how to open.
    #[error(
        "{}: not a scene (expected a .gltf, .glb, .obj, .toml or Mitsuba .xml file, or a folder \
         holding scene.toml or a single glTF file)",
        .path.display()
    )]
    UnknownFormat { path: PathBuf },
}

fn by(referenced_by: &Option<PathBuf>) -> String {
    match referenced_by {
        Some(p) => format!(" (referenced by {})", p.display()),
        None => String::new(),
    }
}

impl LoadError {
    pub(crate) fn invalid(file: &Path, message: impl Into<String>) -> Self {
        LoadError::Invalid {
            file: file.to_path_buf(),
            message: message.into(),
        }
    }

    pub(crate) fn too_large(file: &Path, what: impl Into<String>, size: u64, limit: u64) -> Self {
        LoadError::TooLarge {
            file: file.to_path_buf(),
            what: what.into(),
            size,
            limit,
        }
    }

    /// Map an I/O error on `path` (read because `referenced_by` named it).
    pub(crate) fn io(path: &Path, referenced_by: Option<&Path>, e: std::io::Error) -> Self {
        let referenced_by = referenced_by.map(Path::to_path_buf);
        if e.kind() == std::io::ErrorKind::NotFound {
            LoadError::NotFound {
                path: path.to_path_buf(),
                referenced_by,
            }
        } else {
            LoadError::Io {
                path: path.to_path_buf(),
                referenced_by,
                source: e,
            }
        }
    }
}
