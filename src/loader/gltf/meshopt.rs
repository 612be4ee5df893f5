//! `EXT_meshopt_compression` (written by gltfpack and gltf-transform): buffer views whose
//! bytes are stored compressed in another buffer. Each such view is decoded once, right after
//! the buffers are loaded, into the bytes it would hold uncompressed, so the accessor reader
//! never sees the difference. Decoding goes through meshoptimizer's own decoder (the `meshopt`
//! crate); every argument its C++ code asserts on is checked here first, so a hostile file is
//! an error, not an abort.
//!
//! Buffers marked `"fallback": true` carry no data (no `uri`): they are allocated as zeros of
//! their `byteLength` (checked against the file limit) and filled by the decoded views.

use crate::loader::error::LoadError;
use crate::loader::limits::MAX_FILE_BYTES;
use serde_json::Value;
use std::path::Path;

pub const NAME: &str = "EXT_meshopt_compression";

/// Whether buffer `b` (its raw JSON) is a meshopt fallback buffer (data-less placeholder).
pub fn is_fallback(b: &gltf::json::Buffer) -> bool {
    b.extensions
        .as_ref()
        .and_then(|e| e.others.get(NAME))
        .and_then(|v| v.get("fallback"))
        .and_then(Value::as_bool)
        == Some(true)
}

/// Zero bytes standing in for a fallback buffer of `len` bytes.
pub fn fallback_bytes(len: usize, file: &Path) -> Result<Vec<u8>, LoadError> {
    if len as u64 > MAX_FILE_BYTES {
        return Err(LoadError::too_large(
            file,
            "meshopt fallback buffer",
            len as u64,
            MAX_FILE_BYTES,
        ));
    }
    Ok(vec![0; len])
}

struct Compressed {
    buffer: usize,
    offset: usize,
    length: usize,
    stride: usize,
    count: usize,
    mode: String,
    filter: String,
}

fn parse(v: &Value) -> Option<Compressed> {
    let u = |k: &str| v.get(k).and_then(Value::as_u64).map(|x| x as usize);
    Some(Compressed {
        buffer: u("buffer")?,
        offset: u("byteOffset").unwrap_or(0),
        length: u("byteLength")?,
        stride: u("byteStride")?,
        count: u("count")?,
        mode: v.get("mode")?.as_str()?.to_string(),
        filter: v
            .get("filter")
            .and_then(Value::as_str)
            .unwrap_or("NONE")
            .to_string(),
    })
}

/// Decode every compressed buffer view of `json` into `buffers` (in place, at the view's own
/// buffer and offset).
pub fn decode_views(
    json: &gltf::json::Root,
    buffers: &mut [Vec<u8>],
    file: &Path,
) -> Result<(), LoadError> {
    for (vi, view) in json.buffer_views.iter().enumerate() {
        let Some(ext) = view.extensions.as_ref().and_then(|e| e.others.get(NAME)) else {
            continue;
        };
        let bad = |m: String| LoadError::invalid(file, format!("bufferView {vi} ({NAME}): {m}"));
        let c = parse(ext)
            .ok_or_else(|| bad("needs buffer, byteLength, byteStride, count and mode".into()))?;
        let out_len = c
            .count
            .checked_mul(c.stride)
            .filter(|n| (*n as u64) <= MAX_FILE_BYTES)
            .ok_or_else(|| bad(format!("{} x {} bytes is too large", c.count, c.stride)))?;
        let src_end = c.offset.checked_add(c.length);
        let src: Vec<u8> = buffers
            .get(c.buffer)
            .and_then(|b| b.get(c.offset..src_end?))
            .ok_or_else(|| bad("its compressed bytes lie outside their buffer".into()))?
            .to_vec();
        let mut out = vec![0u8; out_len];
        decode(&mut out, &c, &src).map_err(bad)?;
        let dst_off = view.byte_offset.map_or(0, |o| o.0 as usize);
        let dst = buffers
            .get_mut(view.buffer.value())
            .and_then(|b| b.get_mut(dst_off..dst_off.checked_add(out_len)?))
            .ok_or_else(|| {
                bad(format!(
                    "{out_len} decoded bytes do not fit the view's place in buffer {}",
                    view.buffer.value()
                ))
            })?;
        dst.copy_from_slice(&out);
    }
    Ok(())
}

fn decode(out: &mut [u8], c: &Compressed, src: &[u8]) -> Result<(), String> {
    use meshopt::ffi;
    use std::os::raw::c_void;
    let (n, s) = (c.count, c.stride);
    let rc = match c.mode.as_str() {
        "ATTRIBUTES" => {
            if s == 0 || s > 256 || s % 4 != 0 {
                return Err(format!("byteStride {s} must be a multiple of 4 in 4..=256"));
            }
            // SAFETY: `out` holds exactly count x stride bytes; arguments checked above.
            unsafe {
                ffi::meshopt_decodeVertexBuffer(
                    out.as_mut_ptr() as *mut c_void,
                    n,
                    s,
                    src.as_ptr(),
                    src.len(),
                )
            }
        }
        "TRIANGLES" | "INDICES" => {
            if s != 2 && s != 4 {
                return Err(format!("index byteStride {s} must be 2 or 4"));
            }
            if c.mode == "TRIANGLES" {
                if n % 3 != 0 {
                    return Err(format!("TRIANGLES count {n} is not a multiple of 3"));
                }
                // SAFETY: as above.
                unsafe {
                    ffi::meshopt_decodeIndexBuffer(
                        out.as_mut_ptr() as *mut c_void,
                        n,
                        s,
                        src.as_ptr(),
                        src.len(),
                    )
                }
            } else {
                // SAFETY: as above.
                unsafe {
                    ffi::meshopt_decodeIndexSequence(
                        out.as_mut_ptr() as *mut c_void,
                        n,
                        s,
                        src.as_ptr(),
                        src.len(),
                    )
                }
            }
        }
        m => return Err(format!("unknown mode `{m}`")),
    };
    if rc != 0 {
        return Err(format!("corrupt compressed data (decoder error {rc})"));
    }
    let ptr = out.as_mut_ptr() as *mut c_void;
    match c.filter.as_str() {
        "NONE" => {}
        // SAFETY (each filter): `out` holds count x stride bytes and the stride is one the
        // filter accepts.
        "OCTAHEDRAL" if s == 4 || s == 8 => unsafe { ffi::meshopt_decodeFilterOct(ptr, n, s) },
        "QUATERNION" if s == 8 => unsafe { ffi::meshopt_decodeFilterQuat(ptr, n, s) },
        "EXPONENTIAL" if s % 4 == 0 => unsafe { ffi::meshopt_decodeFilterExp(ptr, n, s) },
        f => return Err(format!("filter `{f}` with byteStride {s} is not valid")),
    }
    Ok(())
}
