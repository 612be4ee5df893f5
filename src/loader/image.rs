//! Decoding texture and environment images into linear float texels.
//!
//! PNG, JPEG and WebP (8- and 16-bit, grey or colour, with or without alpha; WebP lossy or
//! lossless, for `EXT_texture_webp`) go through the `image` crate; OpenEXR (half or float,
//! R/G/B with optional A) through the `exr` crate. The format is told by the file's first
//! bytes, not its name. Colour textures (base colour, emission) are sRGB-decoded here, alpha
//! and data textures (normals, roughness/metallic, transmission, specular) are kept as
//! stored, EXR is linear already. Image sizes are read from the header and checked against
//! [`limits`](super::limits) before any pixel memory is allocated.

use super::error::LoadError;
use super::limits::{MAX_TEXTURE_DIM, MAX_TEXTURE_PIXELS};
use crate::math::color::srgb_to_linear;
use crate::scene::texture::Filter;
use crate::scene::{Texture, WrapMode};
use glam::{Vec3, Vec4};
use std::io::Cursor;
use std::path::Path;

/// How a texture's RGB channels are encoded in the file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ColorSpace {
    /// sRGB-encoded colour (decoded to linear at load).
    Srgb,
    /// Linear data, stored as read.
    Linear,
}

/// Decoded pixels, row 0 at the top.
pub struct Pixels {
    pub width: u32,
    pub height: u32,
    pub texels: Vec<Vec4>,
}

const EXR_MAGIC: [u8; 4] = [0x76, 0x2f, 0x31, 0x01];
/// `«KTX 20»\r\n\x1a\n`: a KTX2 (Basis Universal) texture, which is not decoded.
const KTX2_MAGIC: [u8; 12] = [
    0xAB, 0x4B, 0x54, 0x58, 0x20, 0x32, 0x30, 0xBB, 0x0D, 0x0A, 0x1A, 0x0A,
];

/// Decode an image held in memory. `file` names it in errors (the image file, or the glTF
/// that embeds it).
pub fn decode(bytes: &[u8], space: ColorSpace, file: &Path) -> Result<Pixels, LoadError> {
    if bytes.starts_with(&EXR_MAGIC) {
        // EXR is scene-linear by definition: no transfer function to undo.
        return decode_exr(bytes, file);
    }
    if bytes.starts_with(&KTX2_MAGIC) {
        return Err(LoadError::invalid(
            file,
            format!(
                "a KTX2/Basis texture: {}",
                super::gltf::conversion_hint("KHR_texture_basisu")
            ),
        ));
    }
    let mut px = decode_ldr(bytes, file)?;
    if space == ColorSpace::Srgb {
        for t in &mut px.texels {
            *t = Vec4::new(
                srgb_to_linear(t.x),
                srgb_to_linear(t.y),
                srgb_to_linear(t.z),
                t.w,
            );
        }
    }
    Ok(px)
}

/// Read and decode an image file into a [`Texture`] with the given sampler state.
pub fn load_texture_file(
    path: &Path,
    referenced_by: Option<&Path>,
    space: ColorSpace,
    wrap: (WrapMode, WrapMode),
    filter: Filter,
) -> Result<Texture, LoadError> {
    let bytes =
        super::paths::read_limited(path, referenced_by, super::limits::MAX_IMAGE_FILE_BYTES)?;
    let px = decode(&bytes, space, path)?;
    let name = path
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    Ok(to_texture(name, px, wrap, filter))
}

pub fn to_texture(name: String, px: Pixels, wrap: (WrapMode, WrapMode), filter: Filter) -> Texture {
    Texture {
        name,
        width: px.width,
        height: px.height,
        texels: px.texels,
        wrap_s: wrap.0,
        wrap_t: wrap.1,
        filter,
    }
}

/// Read an equirectangular EXR environment map: (width, height, RGB texels).
pub fn load_environment_exr(
    path: &Path,
    referenced_by: &Path,
) -> Result<(u32, u32, Vec<Vec3>), LoadError> {
    let bytes = super::paths::read_limited(
        path,
        Some(referenced_by),
        super::limits::MAX_IMAGE_FILE_BYTES,
    )?;
    if !bytes.starts_with(&EXR_MAGIC) {
        return Err(LoadError::invalid(
            path,
            "an environment map must be an OpenEXR file",
        ));
    }
    let px = decode_exr(&bytes, path)?;
    let mut texels = Vec::with_capacity(px.texels.len());
    for t in &px.texels {
        let c = t.truncate();
        // Negative or non-finite radiance would poison the integrator's sampling tables.
        texels.push(if c.is_finite() {
            c.max(Vec3::ZERO)
        } else {
            Vec3::ZERO
        });
    }
    Ok((px.width, px.height, texels))
}

fn check_size(w: u64, h: u64, file: &Path) -> Result<(), LoadError> {
    if w == 0 || h == 0 {
        return Err(LoadError::invalid(file, "image has zero width or height"));
    }
    let dim = w.max(h);
    if dim > MAX_TEXTURE_DIM as u64 {
        return Err(LoadError::too_large(
            file,
            format!("image of {w}x{h} pixels"),
            dim,
            MAX_TEXTURE_DIM as u64,
        ));
    }
    if w * h > MAX_TEXTURE_PIXELS {
        return Err(LoadError::too_large(
            file,
            format!("image of {w}x{h} pixels"),
            w * h,
            MAX_TEXTURE_PIXELS,
        ));
    }
    Ok(())
}

fn decode_ldr(bytes: &[u8], file: &Path) -> Result<Pixels, LoadError> {
    let bad =
        |e: &dyn std::fmt::Display| LoadError::invalid(file, format!("cannot decode image: {e}"));
    let reader = || {
        image::ImageReader::new(Cursor::new(bytes))
            .with_guessed_format()
            .map_err(|e| bad(&e))
    };
    // Step 1: the header alone, to refuse absurd sizes before allocating.
    let (w, h) = reader()?.into_dimensions().map_err(|e| bad(&e))?;
    check_size(w as u64, h as u64, file)?;
    // Step 2: decode, with the library's own allocation limit as a second fence.
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_TEXTURE_DIM);
    limits.max_image_height = Some(MAX_TEXTURE_DIM);
    limits.max_alloc = Some(MAX_TEXTURE_PIXELS * 8);
    let mut r = reader()?;
    r.limits(limits);
    let img = r.decode().map_err(|e| bad(&e))?;
    let rgba = img.to_rgba32f();
    let texels = rgba.pixels().map(|p| Vec4::from_array(p.0)).collect();
    Ok(Pixels {
        width: w,
        height: h,
        texels,
    })
}

fn decode_exr(bytes: &[u8], file: &Path) -> Result<Pixels, LoadError> {
    use exr::prelude::*;
    let bad =
        |e: &dyn std::fmt::Display| LoadError::invalid(file, format!("cannot decode EXR: {e}"));
    let meta =
        exr::meta::MetaData::read_from_buffered(Cursor::new(bytes), false).map_err(|e| bad(&e))?;
    for h in meta.headers.iter() {
        check_size(
            h.layer_size.width() as u64,
            h.layer_size.height() as u64,
            file,
        )?;
    }
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .rgba_channels(
            |res, _| (res.width(), vec![Vec4::ZERO; res.width() * res.height()]),
            |px: &mut (usize, Vec<Vec4>), pos, (r, g, b, a): (f32, f32, f32, f32)| {
                let i = pos.y() * px.0 + pos.x();
                if let Some(t) = px.1.get_mut(i) {
                    *t = Vec4::new(r, g, b, a);
                }
            },
        )
        .first_valid_layer()
        .all_attributes()
        .from_buffered(Cursor::new(bytes))
        .map_err(|e| bad(&e))?;
    let size = image.layer_data.size;
    let (_, texels) = image.layer_data.channel_data.pixels;
    Ok(Pixels {
        width: size.width() as u32,
        height: size.height() as u32,
        texels,
    })
}
