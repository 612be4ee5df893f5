//! Decoding texture and environment images into texels.
//!
//! PNG, JPEG and WebP (8- and 16-bit, grey or colour, with or without alpha; WebP lossy or
//! lossless, for `EXT_texture_webp`) go through the `image` crate; OpenEXR (half or float,
//! R/G/B with optional A) through the `exr` crate. The format is told by the file's first
//! bytes, not its name. 8-bit images keep their bytes ([`Texels::Rgba8`], decoded at lookup
//! through a table: sRGB for colour textures); 16-bit ones become linear floats, colour
//! textures (base colour, emission) sRGB-decoded here; alpha and data textures (normals,
//! roughness/metallic, transmission, specular) are kept as stored, EXR is linear already. Image sizes are read from the header and checked against
//! [`limits`](super::limits) before any pixel memory is allocated.

use super::error::LoadError;
use super::limits::{MAX_TEXTURE_DIM, MAX_TEXTURE_PIXELS};
use crate::math::color::srgb_to_linear;
use crate::scene::texture::{Filter, Table8, Texels};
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
    pub texels: Texels,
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
        match &mut px.texels {
            Texels::F32(v) => {
                for t in v {
                    *t = Vec4::new(
                        srgb_to_linear(t.x),
                        srgb_to_linear(t.y),
                        srgb_to_linear(t.z),
                        t.w,
                    );
                }
            }
            Texels::Rgba8 { colour, .. } => *colour = colour.srgb(),
            Texels::Pal8 { .. } => unreachable!("decode_ldr keeps 8-bit texels as Rgba8"),
        }
    }
    // At most 256 distinct texels: a byte each (a palette of the same floats).
    px.texels.compact();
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
    for t in px.texels.iter() {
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
    Ok(Pixels {
        width: w,
        height: h,
        texels: texels_of(img),
    })
}

/// An 8-bit image keeps its bytes (grey expanded to RGB, missing alpha 255: `to_rgba8`),
/// decoded through the tables that give the floats `to_rgba32f` gives (its grey and its RGB
/// conversions differ; the tests below check both against it); anything deeper becomes
/// floats by `to_rgba32f`.
fn texels_of(img: image::DynamicImage) -> Texels {
    use image::ColorType::*;
    let (colour, alpha) = match img.color() {
        // Grey expands by v * (1/255); a missing alpha is 1.0 = Div's 255.
        L8 => (Table8::MulRecip, Table8::Div),
        La8 => (Table8::MulRecip, Table8::MulRecip),
        // RGB(A) converts channel by channel, v / 255.
        Rgb8 | Rgba8 => (Table8::Div, Table8::Div),
        _ => {
            return Texels::F32(
                img.to_rgba32f()
                    .pixels()
                    .map(|p| Vec4::from_array(p.0))
                    .collect(),
            );
        }
    };
    Texels::Rgba8 {
        data: img.into_rgba8().pixels().map(|p| p.0).collect(),
        colour,
        alpha,
    }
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
        texels: Texels::F32(texels),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::{DynamicImage, ImageBuffer};

    /// The loader's floats before 8-bit texels were kept compact: `to_rgba32f`, then the sRGB
    /// decode of R, G, B for colour textures.
    fn old_floats(bytes: &[u8], space: ColorSpace) -> Vec<Vec4> {
        let img = image::load_from_memory(bytes).unwrap();
        img.to_rgba32f()
            .pixels()
            .map(|p| {
                let t = Vec4::from_array(p.0);
                match space {
                    ColorSpace::Srgb => Vec4::new(
                        srgb_to_linear(t.x),
                        srgb_to_linear(t.y),
                        srgb_to_linear(t.z),
                        t.w,
                    ),
                    ColorSpace::Linear => t,
                }
            })
            .collect()
    }

    fn png(img: &DynamicImage) -> Vec<u8> {
        let mut buf = Vec::new();
        img.write_to(&mut Cursor::new(&mut buf), image::ImageFormat::Png)
            .unwrap();
        buf
    }

    #[test]
    fn eight_bit_images_stay_compact_and_decode_to_the_old_floats() {
        // Every byte value in every channel position, for each 8-bit layout PNG holds.
        let v = |i: u32, k: u32| ((i * 7 + k * 61) % 256) as u8;
        let (w, h) = (256u32, 2u32);
        let n = w * h;
        let images = [
            DynamicImage::ImageLuma8(ImageBuffer::from_fn(w, h, |x, y| {
                image::Luma([v(y * w + x, 0)])
            })),
            DynamicImage::ImageLumaA8(ImageBuffer::from_fn(w, h, |x, y| {
                image::LumaA([v(y * w + x, 0), v(y * w + x, 3)])
            })),
            DynamicImage::ImageRgb8(ImageBuffer::from_fn(w, h, |x, y| {
                let i = y * w + x;
                image::Rgb([v(i, 0), v(i, 1), v(i, 2)])
            })),
            DynamicImage::ImageRgba8(ImageBuffer::from_fn(w, h, |x, y| {
                let i = y * w + x;
                image::Rgba([v(i, 0), v(i, 1), v(i, 2), v(i, 3)])
            })),
        ];
        let file = Path::new("test.png");
        for img in &images {
            let bytes = png(img);
            for space in [ColorSpace::Srgb, ColorSpace::Linear] {
                let px = decode(&bytes, space, file).unwrap();
                assert!(
                    matches!(px.texels, Texels::Rgba8 { .. }),
                    "{:?} should stay 8-bit",
                    img.color()
                );
                assert_eq!(px.texels.bytes(), 4 * n as usize);
                let want = old_floats(&bytes, space);
                assert_eq!(px.texels.len(), want.len());
                for (i, (got, want)) in px.texels.iter().zip(&want).enumerate() {
                    for k in 0..4 {
                        assert_eq!(
                            got[k].to_bits(),
                            want[k].to_bits(),
                            "{:?} {space:?} texel {i} channel {k}",
                            img.color()
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn sixteen_bit_images_stay_float() {
        let img = DynamicImage::ImageRgba16(ImageBuffer::from_fn(16, 4, |x, y| {
            let a = (x * 4099 + y * 997) as u16;
            image::Rgba([a, a.wrapping_mul(3), 65535 - a, a ^ 0x5555])
        }));
        let bytes = png(&img);
        for space in [ColorSpace::Srgb, ColorSpace::Linear] {
            let px = decode(&bytes, space, Path::new("t16.png")).unwrap();
            let Texels::F32(got) = &px.texels else {
                panic!("16-bit texels must stay float");
            };
            let want = old_floats(&bytes, space);
            assert!(
                got.iter()
                    .zip(&want)
                    .all(|(a, b)| (0..4).all(|k| a[k].to_bits() == b[k].to_bits()))
            );
        }
    }
}
