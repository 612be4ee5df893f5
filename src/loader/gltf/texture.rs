//! glTF textures: image decoding (embedded or by URI), sampler wrap and filter modes, and
//! `KHR_texture_transform` on every texture reference.
//!
//! One glTF image used both as colour (sRGB) and as data (linear) becomes two textures, since
//! texels are stored decoded.

use super::Ctx;
use crate::loader::error::LoadError;
use crate::loader::image::{self, ColorSpace};
use crate::loader::limits::MAX_IMAGE_FILE_BYTES;
use crate::loader::paths::{Resource, read_limited};
use crate::scene::texture::Filter;
use crate::scene::{TexRef, WrapMode};
use glam::Vec2;
use gltf::texture::{MagFilter, WrappingMode};

/// Where an image's bytes are, read from the raw JSON (the `gltf` crate's `Image::source`
/// unwraps a `mimeType` that a file may lack).
#[derive(Clone, Debug)]
pub enum ImageSource {
    View {
        buffer: usize,
        offset: usize,
        length: usize,
    },
    Uri(String),
    Missing,
}

/// `EXT_texture_webp`: a texture whose extension names a WebP image uses it (Blender's WebP
/// option writes it as the only source, the extension required; a core `source` is then a
/// fallback for viewers without WebP). Done on the JSON before validation, which refuses a
/// texture without a core source.
pub fn prefer_webp_sources(json: &mut gltf::json::Root) {
    for t in &mut json.textures {
        let webp = t
            .extensions
            .as_ref()
            .and_then(|e| e.others.get("EXT_texture_webp"))
            .and_then(|w| w.get("source"))
            .and_then(|s| s.as_u64());
        if let Some(i) = webp.and_then(|i| u32::try_from(i).ok()) {
            t.source = gltf::json::Index::new(i);
        }
    }
}

/// The source of every image of the document, in order.
pub fn image_sources(doc: &gltf::Document) -> Vec<ImageSource> {
    let json = doc.as_json();
    json.images
        .iter()
        .map(|im| match (&im.uri, &im.buffer_view) {
            (Some(uri), _) => ImageSource::Uri(uri.clone()),
            (None, Some(v)) => match json.buffer_views.get(v.value()) {
                Some(view) => ImageSource::View {
                    buffer: view.buffer.value(),
                    offset: view.byte_offset.map_or(0, |o| o.0 as usize),
                    length: view.byte_length.0 as usize,
                },
                None => ImageSource::Missing,
            },
            (None, None) => ImageSource::Missing,
        })
        .collect()
}

fn wrap(m: WrappingMode) -> WrapMode {
    match m {
        WrappingMode::ClampToEdge => WrapMode::ClampToEdge,
        WrappingMode::MirroredRepeat => WrapMode::MirroredRepeat,
        WrappingMode::Repeat => WrapMode::Repeat,
    }
}

/// Index in `scene.textures` of glTF texture `tex` decoded in `space` (loaded once).
fn texture_index(ctx: &mut Ctx, tex: &gltf::Texture, space: ColorSpace) -> Result<u32, LoadError> {
    if let Some(&i) = ctx.textures.get(&(tex.index(), space)) {
        return Ok(i);
    }
    let img = tex.source();
    let source = ctx
        .image_sources
        .get(img.index())
        .cloned()
        .unwrap_or(ImageSource::Missing);
    let (px, name) = match source {
        ImageSource::Missing => {
            return Err(LoadError::invalid(
                &ctx.file,
                format!("image {} has neither a uri nor a bufferView", img.index()),
            ));
        }
        ImageSource::View {
            buffer,
            offset,
            length,
        } => {
            let bad = || {
                LoadError::invalid(
                    &ctx.file,
                    format!(
                        "image {}: its bufferView lies outside its buffer",
                        img.index()
                    ),
                )
            };
            let end = offset.checked_add(length).ok_or_else(bad)?;
            let bytes = ctx
                .buffers
                .get(buffer)
                .and_then(|b| b.get(offset..end))
                .ok_or_else(bad)?;
            (
                image::decode(bytes, space, &ctx.file)?,
                img.name()
                    .map(String::from)
                    .unwrap_or_else(|| format!("image{}", img.index())),
            )
        }
        ImageSource::Uri(uri) => {
            let uri = uri.as_str();
            let resolver = match &ctx.resolver {
                Some(r) => r.clone(),
                None if uri.starts_with("data:") => {
                    crate::loader::paths::Resolver::for_file(&ctx.file)
                }
                None => {
                    return Err(LoadError::invalid(
                        &ctx.file,
                        format!("external image `{uri}` cannot be loaded from memory"),
                    ));
                }
            };
            match resolver.uri(uri)? {
                Resource::Data(d) => (
                    image::decode(&d, space, &ctx.file)?,
                    format!("image{}", img.index()),
                ),
                Resource::File(p) => {
                    let bytes = read_limited(&p, Some(&ctx.file), MAX_IMAGE_FILE_BYTES)?;
                    let name = p
                        .file_name()
                        .map(|s| s.to_string_lossy().into_owned())
                        .unwrap_or_default();
                    (image::decode(&bytes, space, &p)?, name)
                }
            }
        }
    };
    let s = tex.sampler();
    let filter = if s.mag_filter() == Some(MagFilter::Nearest) {
        Filter::Nearest
    } else {
        Filter::Bilinear
    };
    let t = image::to_texture(name, px, (wrap(s.wrap_s()), wrap(s.wrap_t())), filter);
    let i = ctx.scene.textures.len() as u32;
    ctx.scene.textures.push(t);
    ctx.textures.insert((tex.index(), space), i);
    Ok(i)
}

/// `KHR_texture_transform` read from raw JSON (normal textures expose it only that way).
fn transform_from_json(r: &mut TexRef, v: &serde_json::Value) {
    let pair = |k: &str, d: Vec2| {
        v.get(k)
            .and_then(|a| a.as_array())
            .filter(|a| a.len() == 2)
            .and_then(|a| Some(Vec2::new(a[0].as_f64()? as f32, a[1].as_f64()? as f32)))
            .unwrap_or(d)
    };
    r.offset = pair("offset", Vec2::ZERO);
    r.scale = pair("scale", Vec2::ONE);
    r.rotation = v.get("rotation").and_then(|x| x.as_f64()).unwrap_or(0.0) as f32;
    if let Some(tc) = v.get("texCoord").and_then(|x| x.as_u64()) {
        r.texcoord = tc.min(u32::MAX as u64) as u32;
    }
}

fn finish(ctx: &mut Ctx, mut r: TexRef) -> TexRef {
    if r.texcoord > 1 {
        ctx.warn(format!(
            "texture coordinate set {} is not supported; set 0 is used",
            r.texcoord
        ));
        r.texcoord = 0;
    }
    if !(r.offset.is_finite() && r.scale.is_finite() && r.rotation.is_finite()) {
        ctx.warn("non-finite KHR_texture_transform ignored");
        (r.offset, r.scale, r.rotation) = (Vec2::ZERO, Vec2::ONE, 0.0);
    }
    r
}

/// A texture reference from a `textureInfo`.
pub fn tex_ref(
    ctx: &mut Ctx,
    info: &gltf::texture::Info,
    space: ColorSpace,
) -> Result<TexRef, LoadError> {
    let mut r = TexRef::new(texture_index(ctx, &info.texture(), space)?);
    r.texcoord = info.tex_coord();
    if let Some(t) = info.texture_transform() {
        r.offset = Vec2::from_array(t.offset());
        r.rotation = t.rotation();
        r.scale = Vec2::from_array(t.scale());
        if let Some(tc) = t.tex_coord() {
            r.texcoord = tc;
        }
    }
    Ok(finish(ctx, r))
}

/// A texture reference from a `normalTextureInfo` (always linear).
pub fn normal_tex_ref(
    ctx: &mut Ctx,
    info: &gltf::material::NormalTexture,
) -> Result<TexRef, LoadError> {
    let mut r = TexRef::new(texture_index(ctx, &info.texture(), ColorSpace::Linear)?);
    r.texcoord = info.tex_coord();
    if let Some(v) = info.extension_value("KHR_texture_transform") {
        transform_from_json(&mut r, v);
    }
    Ok(finish(ctx, r))
}

/// A texture reference from a raw-JSON `textureInfo` (`{"index", "texCoord", extensions}`),
/// as extensions the `gltf` crate does not model carry them.
pub fn tex_ref_json(
    ctx: &mut Ctx,
    doc: &gltf::Document,
    v: &serde_json::Value,
    space: ColorSpace,
) -> Result<Option<TexRef>, LoadError> {
    let Some(index) = v.get("index").and_then(|i| i.as_u64()) else {
        return Ok(None);
    };
    let Some(tex) = doc.textures().nth(index as usize) else {
        return Err(LoadError::invalid(
            &ctx.file,
            format!("texture index {index} is out of range"),
        ));
    };
    let mut r = TexRef::new(texture_index(ctx, &tex, space)?);
    r.texcoord = v
        .get("texCoord")
        .and_then(|x| x.as_u64())
        .map_or(0, |t| t.min(u32::MAX as u64) as u32);
    if let Some(t) = v
        .get("extensions")
        .and_then(|e| e.get("KHR_texture_transform"))
    {
        transform_from_json(&mut r, t);
    }
    Ok(Some(finish(ctx, r)))
}
