//! Reading glTF accessors with every bound checked.
//!
//! The `gltf` crate's reader slices buffers without checking that an accessor fits its view
//! or a view its buffer; this reader does, with checked arithmetic, before allocating for the
//! elements. It decodes every component type (normalised or not) to `f32`, so quantised
//! attributes work too. Sparse accessors and accessors without a buffer view are refused
//! (no exporter writes them for the attributes read here).

use crate::loader::error::LoadError;
use crate::loader::limits::MAX_ACCESSOR_ELEMENTS;
use gltf::accessor::{DataType, Dimensions};
use std::path::Path;

/// Raw bytes of accessor `acc`: (bytes of the view from the accessor's start, stride,
/// element size, count, component type).
struct Layout<'b> {
    bytes: &'b [u8],
    stride: usize,
    count: usize,
    comps: usize,
    ty: DataType,
}

fn layout<'b>(
    acc: &gltf::Accessor,
    buffers: &'b [Vec<u8>],
    file: &Path,
) -> Result<Layout<'b>, LoadError> {
    let what = format!("accessor {}", acc.index());
    let bad = |m: &str| LoadError::invalid(file, format!("{what}: {m}"));
    let count = acc.count();
    if count > MAX_ACCESSOR_ELEMENTS {
        return Err(LoadError::too_large(
            file,
            format!("{what} element count"),
            count as u64,
            MAX_ACCESSOR_ELEMENTS as u64,
        ));
    }
    if acc.sparse().is_some() {
        return Err(bad("sparse accessors are not supported"));
    }
    let Some(view) = acc.view() else {
        return Err(bad("has no bufferView (all-zero data is not supported)"));
    };
    let ty = acc.data_type();
    let comps = acc.dimensions().multiplicity();
    let elem = comps * ty.size();
    let stride = view.stride().unwrap_or(elem);
    if stride < elem {
        return Err(bad(&format!(
            "byteStride {stride} is smaller than the element size {elem}"
        )));
    }
    let buffer = buffers
        .get(view.buffer().index())
        .ok_or_else(|| bad("buffer index out of range"))?;
    let view_end = view
        .offset()
        .checked_add(view.length())
        .ok_or_else(|| bad("bufferView range overflows"))?;
    if view_end > buffer.len() {
        return Err(bad(&format!(
            "bufferView {} (bytes {}..{}) lies outside buffer {} of {} bytes",
            view.index(),
            view.offset(),
            view_end,
            view.buffer().index(),
            buffer.len()
        )));
    }
    let view_bytes = &buffer[view.offset()..view_end];
    if count == 0 {
        return Ok(Layout {
            bytes: &[],
            stride,
            count,
            comps,
            ty,
        });
    }
    let need = (count - 1)
        .checked_mul(stride)
        .and_then(|n| n.checked_add(elem))
        .and_then(|n| n.checked_add(acc.offset()))
        .ok_or_else(|| bad("size overflows"))?;
    if need > view_bytes.len() {
        return Err(bad(&format!(
            "{count} elements from byte offset {} need {need} bytes, but bufferView {} has {}",
            acc.offset(),
            view.index(),
            view_bytes.len()
        )));
    }
    Ok(Layout {
        bytes: &view_bytes[acc.offset()..need],
        stride,
        count,
        comps,
        ty,
    })
}

fn component(b: &[u8], ty: DataType, normalized: bool) -> f32 {
    match ty {
        DataType::I8 => {
            let v = b[0] as i8 as f32;
            if normalized { (v / 127.0).max(-1.0) } else { v }
        }
        DataType::U8 => {
            let v = b[0] as f32;
            if normalized { v / 255.0 } else { v }
        }
        DataType::I16 => {
            let v = i16::from_le_bytes([b[0], b[1]]) as f32;
            if normalized {
                (v / 32767.0).max(-1.0)
            } else {
                v
            }
        }
        DataType::U16 => {
            let v = u16::from_le_bytes([b[0], b[1]]) as f32;
            if normalized { v / 65535.0 } else { v }
        }
        DataType::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f32,
        DataType::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
    }
}

/// Read a float-valued accessor of `N` components per element (`dims` must match).
pub fn read_floats<const N: usize>(
    acc: &gltf::Accessor,
    dims: Dimensions,
    buffers: &[Vec<u8>],
    file: &Path,
) -> Result<Vec<[f32; N]>, LoadError> {
    if acc.dimensions() != dims {
        return Err(LoadError::invalid(
            file,
            format!(
                "accessor {}: expected type {dims:?}, found {:?}",
                acc.index(),
                acc.dimensions()
            ),
        ));
    }
    let l = layout(acc, buffers, file)?;
    debug_assert_eq!(l.comps, N);
    let size = l.ty.size();
    let normalized = acc.normalized();
    let mut out = Vec::with_capacity(l.count);
    for i in 0..l.count {
        let e = &l.bytes[i * l.stride..];
        let mut v = [0.0f32; N];
        for (c, x) in v.iter_mut().enumerate() {
            *x = component(&e[c * size..], l.ty, normalized);
        }
        out.push(v);
    }
    Ok(out)
}

/// Read an index accessor (scalar u8/u16/u32).
pub fn read_indices(
    acc: &gltf::Accessor,
    buffers: &[Vec<u8>],
    file: &Path,
) -> Result<Vec<u32>, LoadError> {
    let l = layout(acc, buffers, file)?;
    if l.comps != 1 || !matches!(l.ty, DataType::U8 | DataType::U16 | DataType::U32) {
        return Err(LoadError::invalid(
            file,
            format!("accessor {}: indices must be unsigned scalars", acc.index()),
        ));
    }
    let mut out = Vec::with_capacity(l.count);
    for i in 0..l.count {
        let e = &l.bytes[i * l.stride..];
        out.push(match l.ty {
            DataType::U8 => e[0] as u32,
            DataType::U16 => u16::from_le_bytes([e[0], e[1]]) as u32,
            _ => u32::from_le_bytes([e[0], e[1], e[2], e[3]]),
        });
    }
    Ok(out)
}
