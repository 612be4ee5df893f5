//! Resolving the references a scene makes (glTF URIs, scene-file paths, MTL libraries and
//! texture names) to files inside the scene's folder, and reading them with a size limit.
//!
//! Rule: a reference is relative to the folder of the file that makes it and must stay inside
//! the scene's root folder (the folder of the scene file, or of the glTF/OBJ when it is loaded
//! alone). Absolute paths, Windows drive or UNC prefixes, URL schemes other than `data:`, NUL
//! bytes, and `..` steps that climb above the root are refused — after percent-decoding, so
//! `%2e%2e/` is caught too. The check is lexical: symbolic links that the user placed inside
//! the scene folder are followed (they are the user's choice, not the file's).

use super::error::LoadError;
use std::path::{Component, Path, PathBuf};

/// What a reference resolved to.
#[derive(Debug)]
pub enum Resource {
    /// A file inside the scene's root folder (not yet checked for existence).
    File(PathBuf),
    /// The decoded payload of a `data:` URI.
    Data(Vec<u8>),
}

/// Where references are resolved: the referencing file's folder and the root no reference
/// may leave. `base` is always `root` or a folder below it.
#[derive(Clone, Debug)]
pub struct Resolver {
    pub root: PathBuf,
    pub base: PathBuf,
    /// The file whose references these are (for error messages).
    pub file: PathBuf,
}

impl Resolver {
    /// Resolver for a file loaded on its own: its folder is both the base and the root.
    pub fn for_file(file: &Path) -> Self {
        let base = parent_dir(file);
        Resolver {
            root: base.clone(),
            base,
            file: file.to_path_buf(),
        }
    }

    /// Resolver for `file` (already resolved inside `self.root`) referenced from this one.
    pub fn child(&self, file: &Path) -> Self {
        Resolver {
            root: self.root.clone(),
            base: parent_dir(file),
            file: file.to_path_buf(),
        }
    }

    /// Resolve a glTF URI: percent-decoded, `data:` allowed.
    pub fn uri(&self, uri: &str) -> Result<Resource, LoadError> {
        if let Some(rest) = strip_prefix_ci(uri, "data:") {
            return decode_data_uri(rest)
                .map(Resource::Data)
                .ok_or_else(|| LoadError::invalid(&self.file, "malformed data: URI"));
        }
        let decoded =
            percent_decode(uri).ok_or_else(|| self.refuse(uri, "malformed percent-encoding"))?;
        self.path(&decoded)
            .map(Resource::File)
            .map_err(|e| match e {
                LoadError::UnsafePath { file, reason, .. } => LoadError::UnsafePath {
                    file,
                    uri: uri.to_string(),
                    reason,
                },
                e => e,
            })
    }

    /// Resolve a plain relative path (scene file, MTL, OBJ texture names).
    pub fn path(&self, rel: &str) -> Result<PathBuf, LoadError> {
        if rel.is_empty() {
            return Err(self.refuse(rel, "empty path"));
        }
        if rel.contains('\0') {
            return Err(self.refuse(rel, "NUL byte in path"));
        }
        if rel.starts_with('/') || rel.starts_with('\\') {
            return Err(self.refuse(rel, "absolute paths are not allowed"));
        }
        if has_scheme_or_drive(rel) {
            return Err(self.refuse(rel, "absolute paths and URL schemes are not allowed"));
        }
        // The base's position below the root, as plain names.
        let mut parts: Vec<String> = Vec::new();
        if let Ok(below) = self.base.strip_prefix(&self.root) {
            for c in below.components() {
                if let Component::Normal(s) = c {
                    parts.push(s.to_string_lossy().into_owned());
                }
            }
        }
        // Both separators count, so a Windows-style `..\..\x` is caught on every platform.
        for step in rel.split(['/', '\\']) {
            match step {
                "" | "." => {}
                ".." => {
                    if parts.pop().is_none() {
                        return Err(self.refuse(rel, "the path leaves the scene's folder"));
                    }
                }
                s => parts.push(s.to_string()),
            }
        }
        if parts.is_empty() {
            return Err(self.refuse(rel, "the path names the scene folder itself"));
        }
        let mut out = self.root.clone();
        out.extend(parts);
        Ok(out)
    }

    fn refuse(&self, uri: &str, reason: &'static str) -> LoadError {
        LoadError::UnsafePath {
            file: self.file.clone(),
            uri: uri.to_string(),
            reason,
        }
    }
}

/// The folder holding `file` (`.` for a bare file name).
pub fn parent_dir(file: &Path) -> PathBuf {
    match file.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Read a whole file, refusing files above `limit` bytes before allocating for them.
pub fn read_limited(
    path: &Path,
    referenced_by: Option<&Path>,
    limit: u64,
) -> Result<Vec<u8>, LoadError> {
    let meta = std::fs::metadata(path).map_err(|e| LoadError::io(path, referenced_by, e))?;
    if !meta.is_file() {
        return Err(LoadError::invalid(path, "not a regular file"));
    }
    if meta.len() > limit {
        return Err(LoadError::too_large(path, "file", meta.len(), limit));
    }
    std::fs::read(path).map_err(|e| LoadError::io(path, referenced_by, e))
}

fn strip_prefix_ci<'a>(s: &'a str, prefix: &str) -> Option<&'a str> {
    let head = s.get(..prefix.len())?;
    head.eq_ignore_ascii_case(prefix)
        .then(|| &s[prefix.len()..])
}

/// `C:`, `C:\x`, `file:`, `http:` ... (a scheme is letters, digits, `+-.` before a colon).
fn has_scheme_or_drive(s: &str) -> bool {
    match s.find(':') {
        Some(i) if i > 0 => {
            let scheme = &s[..i];
            scheme.starts_with(|c: char| c.is_ascii_alphabetic())
                && scheme
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || "+-.".contains(c))
        }
        _ => false,
    }
}

/// Decode `%XX` escapes; `None` for a truncated escape or a result that is not UTF-8.
pub fn percent_decode(s: &str) -> Option<String> {
    if !s.contains('%') {
        return Some(s.to_string());
    }
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = bytes.get(i + 1..i + 3)?;
            let hi = (hex[0] as char).to_digit(16)?;
            let lo = (hex[1] as char).to_digit(16)?;
            out.push((hi * 16 + lo) as u8);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

/// Payload of `data:[<mediatype>][;base64],<data>` (the part after `data:`).
fn decode_data_uri(rest: &str) -> Option<Vec<u8>> {
    let comma = rest.find(',')?;
    let (meta, payload) = (&rest[..comma], &rest[comma + 1..]);
    if meta.ends_with(";base64") {
        base64_decode(payload)
    } else {
        percent_decode(payload).map(String::into_bytes)
    }
}

/// Standard (and URL-safe) base64, padding optional, ASCII whitespace ignored.
pub fn base64_decode(s: &str) -> Option<Vec<u8>> {
    let mut out = Vec::with_capacity(s.len() / 4 * 3 + 3);
    let (mut acc, mut bits) = (0u32, 0u32);
    let mut seen_pad = false;
    for c in s.bytes() {
        let v = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' | b'-' => 62,
            b'/' | b'_' => 63,
            b'=' => {
                seen_pad = true;
                continue;
            }
            b' ' | b'\n' | b'\r' | b'\t' => continue,
            _ => return None,
        };
        if seen_pad {
            return None;
        }
        acc = (acc << 6) | v as u32;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn r() -> Resolver {
        Resolver {
            root: PathBuf::from("/s"),
            base: PathBuf::from("/s/models"),
            file: PathBuf::from("/s/models/a.gltf"),
        }
    }

    #[test]
    fn escapes_are_refused() {
        for bad in [
            "../../etc/passwd",
            "/etc/passwd",
            "%2e%2e/%2e%2e/etc/passwd",
            "..\\..\\x",
            "C:\\x",
            "file:///etc/passwd",
            "http://x/y.png",
            "a/../../../b",
        ] {
            assert!(
                matches!(r().uri(bad), Err(LoadError::UnsafePath { .. })),
                "{bad}"
            );
        }
    }

    #[test]
    fn inside_root_is_resolved() {
        let Resource::File(p) = r().uri("../tex/a%20b.png").unwrap() else {
            panic!()
        };
        assert_eq!(p, PathBuf::from("/s/tex/a b.png"));
        let Resource::File(p) = r().uri("./x/./y.bin").unwrap() else {
            panic!()
        };
        assert_eq!(p, PathBuf::from("/s/models/x/y.bin"));
    }

    #[test]
    fn data_uris() {
        let Resource::Data(d) = r()
            .uri("data:application/octet-stream;base64,AAECAw==")
            .unwrap()
        else {
            panic!()
        };
        assert_eq!(d, vec![0, 1, 2, 3]);
        assert_eq!(base64_decode("aGVsbG8").unwrap(), b"hello");
        assert!(base64_decode("a*b").is_none());
    }
}
