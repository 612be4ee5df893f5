//! Where a dataset's files go, and when a view counts as complete.
//!
//! ```text
//! OUT/views/000012/            a finished view: beauty.exr x.exr beauty.png ldr.png x/*.png,
//!                              and meta.json, written last
//! OUT/views/000012.inflight/   a view being rendered: checkpoint.bin, partial.png (never a
//!                              result; removed when the view is complete)
//! OUT/manifests/shard-K-of-N.jsonl   one line per complete view of a shard
//! OUT/manifest.jsonl, OUT/dataset.json, OUT/index.html   written by `epbr dataset merge`
//! ```
//!
//! A view is complete only when its meta.json says `complete: true`, carries the fingerprint
//! of the job and settings that should have made it, and lists every other file of the view
//! with a size and SHA-256 that match the files on disk. Anything else is rendered again.

use crate::imageio::{OutputError, write_bytes_atomic};
use serde_json::Value;
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Path, PathBuf};

/// The folder of view `v`.
pub fn view_dir(out: &Path, v: u32) -> PathBuf {
    out.join("views").join(format!("{v:06}"))
}

/// The in-flight folder of view `v` (checkpoint and partial preview).
pub fn inflight_dir(out: &Path, v: u32) -> PathBuf {
    out.join("views").join(format!("{v:06}.inflight"))
}

/// The manifest of shard `k` of `n`.
pub fn shard_manifest(out: &Path, k: u32, n: u32) -> PathBuf {
    out.join("manifests")
        .join(format!("shard-{k}-of-{n}.jsonl"))
}

/// Hex SHA-256 of bytes.
pub fn sha256_hex(bytes: &[u8]) -> String {
    hex(&Sha256::digest(bytes))
}

fn hex(d: &[u8]) -> String {
    d.iter().map(|b| format!("{b:02x}")).collect()
}

/// Hex SHA-256 and size of a file, read in pieces.
pub fn file_hash(path: &Path) -> std::io::Result<(String, u64)> {
    let mut f = std::fs::File::open(path)?;
    let mut h = Sha256::new();
    let mut buf = vec![0u8; 1 << 20];
    let mut n = 0u64;
    loop {
        let k = f.read(&mut buf)?;
        if k == 0 {
            break;
        }
        h.update(&buf[..k]);
        n += k as u64;
    }
    Ok((hex(&h.finalize()), n))
}

/// Every file of a view folder except meta.json, as paths relative to it (sorted).
pub fn view_files(dir: &Path) -> std::io::Result<Vec<String>> {
    fn walk(base: &Path, dir: &Path, out: &mut Vec<String>) -> std::io::Result<()> {
        for e in std::fs::read_dir(dir)? {
            let e = e?;
            let p = e.path();
            if e.file_type()?.is_dir() {
                walk(base, &p, out)?;
            } else {
                let rel = p
                    .strip_prefix(base)
                    .unwrap()
                    .to_string_lossy()
                    .replace('\\', "/");
                if rel != "meta.json" && !rel.contains(".tmp") {
                    out.push(rel);
                }
            }
        }
        Ok(())
    }
    let mut out = Vec::new();
    walk(dir, dir, &mut out)?;
    out.sort();
    Ok(out)
}

/// The `files` block of a meta.json: size and hash of every file of the view.
pub fn describe_files(dir: &Path) -> Result<Value, OutputError> {
    let io = |e| OutputError::Io {
        path: dir.to_path_buf(),
        source: e,
    };
    let mut files = BTreeMap::new();
    for rel in view_files(dir).map_err(io)? {
        let (sha, bytes) = file_hash(&dir.join(&rel)).map_err(io)?;
        files.insert(rel, serde_json::json!({ "bytes": bytes, "sha256": sha }));
    }
    Ok(serde_json::to_value(files).expect("serialises"))
}

/// Why a view folder is not complete (None: it is).
pub fn incomplete(dir: &Path, fingerprint: &str) -> Option<String> {
    let meta: Value = match std::fs::read(dir.join("meta.json")) {
        Ok(b) => match serde_json::from_slice(&b) {
            Ok(v) => v,
            Err(e) => return Some(format!("meta.json does not parse: {e}")),
        },
        Err(_) => return Some("no meta.json".into()),
    };
    if meta["complete"] != true {
        return Some("meta.json does not say complete".into());
    }
    if meta["dataset"]["fingerprint"] != fingerprint {
        return Some("made by another job or other settings".into());
    }
    let Some(files) = meta["files"].as_object() else {
        return Some("meta.json lists no files".into());
    };
    let on_disk = view_files(dir).unwrap_or_default();
    if on_disk.len() != files.len() || on_disk.iter().any(|f| !files.contains_key(f)) {
        return Some("the files differ from those meta.json lists".into());
    }
    for (rel, want) in files {
        match file_hash(&dir.join(rel)) {
            Ok((sha, bytes)) => {
                if want["bytes"] != bytes || want["sha256"] != sha.as_str() {
                    return Some(format!("{rel} does not match its size and hash"));
                }
            }
            Err(e) => return Some(format!("{rel}: {e}")),
        }
    }
    None
}

/// Write a shard's manifest: one JSON line per complete view, in view order.
pub fn write_manifest(path: &Path, lines: &BTreeMap<u32, Value>) -> Result<(), OutputError> {
    if let Some(d) = path.parent() {
        std::fs::create_dir_all(d).map_err(|e| OutputError::Io {
            path: d.to_path_buf(),
            source: e,
        })?;
    }
    let mut text = String::new();
    for v in lines.values() {
        text.push_str(&serde_json::to_string(v).expect("serialises"));
        text.push('\n');
    }
    write_bytes_atomic(path, text.as_bytes())
}
