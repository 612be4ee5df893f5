//! Buffers from elsewhere: a folder of separate images (EXR or PNG, e.g. a network's albedo,
//! normal, roughness, metallic and irradiance outputs) mapped to channels by a small TOML
//! file (format: `docs/compositor.md`, "Buffers from elsewhere").
//!
//! PNG values are decoded per kind: colour (A, E) as sRGB, normals as `2 v - 1`, other data
//! linearly (`v / 255` or `v / 65535`). Channels that need HDR values (D, Le, B, the lobe
//! integrals, the layers, Lm, beauty) must come from EXR files. Documented defaults, each with
//! a warning: T = 0, ior = 1.5, ks = 1, Le = 0, B = 0; no D means no screen-space
//! reflections (the fallback everywhere).

use super::ComposeError;
use super::buffers::{Buffers, Ch, Intrinsics, Names, Plane, check_finite};
use crate::imageio::exr::read_exr;
use crate::math::color::srgb_to_linear;
use glam::Vec3;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;

/// The mapping file's name inside a buffers folder.
pub const MAPPING_FILE: &str = "compose.toml";

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MappingFile {
    camera: Option<CameraEntry>,
    channels: BTreeMap<String, Entry>,
    #[serde(default)]
    materials: BTreeMap<String, u32>,
    #[serde(default)]
    objects: BTreeMap<String, u32>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraEntry {
    yfov_deg: Option<f32>,
    focal_length_px: Option<f32>,
    principal_point_px: Option<[f32; 2]>,
}

#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum Entry {
    File(String),
    Table(EntryTable),
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct EntryTable {
    file: String,
    /// EXR channel names, in order (1 or 3 of them).
    channels: Option<Vec<String>>,
    /// PNG component for a one-channel buffer (0 = red, 1 = green, 2 = blue).
    component: Option<usize>,
    /// PNG decoding: "srgb", "linear" or "normal" (default by channel kind).
    encoding: Option<Encoding>,
    /// Multiply the values (e.g. an irradiance in other units).
    scale: Option<f32>,
}

#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(rename_all = "lowercase")]
enum Encoding {
    Srgb,
    Linear,
    Normal,
}

/// Read the buffers named by the mapping file `path` (relative files: from its folder).
pub fn read_mapping(path: &Path) -> Result<Buffers, ComposeError> {
    let bad = |m: String| ComposeError::Input(format!("{}: {m}", path.display()));
    let text = std::fs::read_to_string(path).map_err(|e| bad(e.to_string()))?;
    let map: MappingFile = toml::from_str(&text).map_err(|e| bad(e.to_string()))?;
    let root = path.parent().unwrap_or(Path::new("."));
    let mut buf: Option<Buffers> = None;
    // The first buffer read (its key and file): the size every other one must have.
    let mut first: Option<(String, String)> = None;
    for (key, entry) in &map.channels {
        let ch = Ch::from_key(key).ok_or_else(|| {
            let known: Vec<&str> = Ch::ALL.iter().map(|c| c.key()).collect();
            bad(format!(
                "unknown channel `{key}`; the compositor knows {}",
                known.join(", ")
            ))
        })?;
        let table = match entry {
            Entry::File(f) => EntryTable {
                file: f.clone(),
                channels: None,
                component: None,
                encoding: None,
                scale: None,
            },
            Entry::Table(t) => t.clone(),
        };
        let file = root.join(&table.file);
        let (w, h, values) = read_entry(&file, ch, &table)?;
        let b = buf.get_or_insert_with(|| Buffers::new(w, h, path.display().to_string()));
        let (first_key, first_file) =
            first.get_or_insert_with(|| (key.clone(), file.display().to_string()));
        if (w, h) != (b.width, b.height) {
            return Err(ComposeError::Input(format!(
                "{}: {key} is {w}x{h}, but {first_key} ({first_file}) is {}x{}: every buffer must have the same size",
                file.display(),
                b.width,
                b.height
            )));
        }
        let plane = match (ch.is_id(), values.len()) {
            (true, _) => Plane::Id(values[0].iter().map(|&v| v as u32).collect()),
            (false, 3) => Plane::Rgb(
                (0..w * h)
                    .map(|i| Vec3::new(values[0][i], values[1][i], values[2][i]))
                    .collect(),
            ),
            _ => Plane::Scalar(values[0].clone()),
        };
        b.insert(ch, plane, file.display().to_string())?;
        if ch == Ch::E && is_png(&file) {
            b.warnings.push(format!(
                "{}: the irradiance E comes from a PNG: the composition has no absolute scale (compare it with `epbr compare --fit-scale`)",
                file.display()
            ));
        }
    }
    let mut buf = buf.ok_or_else(|| bad("[channels] names no file".into()))?;
    // (D: +inf marks the background; other infinities were rejected while reading.)
    buf.camera = camera(&map.camera, buf.width, buf.height).map_err(bad)?;
    buf.names = Names {
        materials: map.materials.iter().map(|(n, &i)| (i, n.clone())).collect(),
        objects: map.objects.iter().map(|(n, &i)| (i, n.clone())).collect(),
    };
    apply_defaults(&mut buf);
    Ok(buf)
}

/// The documented defaults for channels a network does not predict.
pub fn apply_defaults(buf: &mut Buffers) {
    if !buf.has(Ch::T) {
        buf.default_scalar(Ch::T, 0.0, "opaque");
    }
    if !buf.has(Ch::Ior) {
        buf.default_scalar(Ch::Ior, 1.5, "F0 = 0.04");
    }
    if !buf.has(Ch::Ks) {
        buf.default_scalar(Ch::Ks, 1.0, "full specular weight");
    }
    if !buf.has(Ch::Le) {
        buf.default_rgb(Ch::Le, Vec3::ZERO, "no emission, black background");
    }
    if !buf.has(Ch::B) {
        buf.default_rgb(
            Ch::B,
            Vec3::ZERO,
            "nothing seen through transparent surfaces",
        );
    }
    if !buf.has(Ch::D) {
        buf.warnings.push(format!(
            "{}: no D buffer: no screen-space reflections; every reflection takes the fallback (E)",
            buf.source
        ));
    }
}

fn camera(c: &Option<CameraEntry>, w: usize, h: usize) -> Result<Option<Intrinsics>, String> {
    let Some(c) = c else { return Ok(None) };
    let focal = match (c.focal_length_px, c.yfov_deg) {
        (Some(f), None) => f,
        (None, Some(fov)) => 0.5 * h as f32 / (0.5 * fov.to_radians()).tan(),
        (Some(_), Some(_)) => {
            return Err("[camera]: give yfov_deg or focal_length_px, not both".into());
        }
        (None, None) => return Err("[camera] needs yfov_deg or focal_length_px".into()),
    };
    if !(focal.is_finite() && focal > 0.0) {
        return Err(format!("[camera]: focal length {focal} px is not positive"));
    }
    let [cx, cy] = c
        .principal_point_px
        .unwrap_or([w as f32 * 0.5, h as f32 * 0.5]);
    Ok(Some(Intrinsics {
        focal_px: focal,
        cx,
        cy,
    }))
}

fn is_png(p: &Path) -> bool {
    p.extension().is_some_and(|e| e.eq_ignore_ascii_case("png"))
}

/// (width, height, 1 or `ch.arity()` planes) of one mapped file, decoded and checked.
fn read_entry(
    file: &Path,
    ch: Ch,
    t: &EntryTable,
) -> Result<(usize, usize, Vec<Vec<f32>>), ComposeError> {
    let name = file.display().to_string();
    let err = |m: String| ComposeError::Input(format!("{name}: {m}"));
    let (w, h, mut planes) = if is_png(file) {
        if ch.needs_hdr() {
            return Err(err(format!(
                "{} needs HDR values; give an EXR file, not a PNG",
                ch.key()
            )));
        }
        if ch.is_id() {
            return Err(err("ids must come from an EXR file".into()));
        }
        read_png(file, ch, t).map_err(err)?
    } else {
        let img = read_exr(file).map_err(|e| ComposeError::Input(e.to_string()))?;
        let names = exr_names(&img, ch, t).map_err(err)?;
        let planes: Vec<Vec<f32>> = names
            .iter()
            .map(|n| img.channel(n).unwrap().to_vec())
            .collect();
        for (n, v) in names.iter().zip(&planes) {
            check_finite(&name, n, img.width, v, |_| ch == Ch::D)?;
        }
        (img.width, img.height, planes)
    };
    if let Some(s) = t.scale {
        for p in &mut planes {
            p.iter_mut().for_each(|v| *v *= s);
        }
    }
    Ok((w, h, planes))
}

/// Which EXR channels hold `ch`: the mapping's list, else the renderer's names, else R G B /
/// X Y Z (3-channel groups) or the file's only channel (or Y, Z, R) for scalars.
fn exr_names(
    img: &crate::imageio::exr::ExrImage,
    ch: Ch,
    t: &EntryTable,
) -> Result<Vec<String>, String> {
    let has = |n: &str| img.channel(n).is_some();
    let all: Vec<&str> = img.channels.iter().map(|(n, _)| n.as_str()).collect();
    let want = ch.arity();
    if let Some(list) = &t.channels {
        if list.len() != want {
            return Err(format!(
                "{} takes {want} channels, the mapping names {}",
                ch.key(),
                list.len()
            ));
        }
        if let Some(m) = list.iter().find(|n| !has(n)) {
            return Err(format!("no channel {m}; the file has {}", all.join(", ")));
        }
        return Ok(list.clone());
    }
    let candidates: Vec<Vec<String>> = if want == 3 {
        vec![
            ch.exr_names().iter().map(|s| s.to_string()).collect(),
            vec!["R".into(), "G".into(), "B".into()],
            vec!["X".into(), "Y".into(), "Z".into()],
        ]
    } else {
        let mut c = vec![vec![ch.exr_names()[0].to_string()]];
        if all.len() == 1 {
            c.push(vec![all[0].to_string()]);
        }
        c.extend(["Y", "Z", "R"].iter().map(|n| vec![n.to_string()]));
        c
    };
    candidates
        .into_iter()
        .find(|c| c.iter().all(|n| has(n)))
        .ok_or_else(|| {
            format!(
                "cannot tell which channels hold {}; the file has {} (name them with `channels = [...]`)",
                ch.key(),
                all.join(", ")
            )
        })
}

fn read_png(file: &Path, ch: Ch, t: &EntryTable) -> Result<(usize, usize, Vec<Vec<f32>>), String> {
    let img = image::open(file).map_err(|e| e.to_string())?;
    let (w, h) = (img.width() as usize, img.height() as usize);
    let rgb = img.into_rgb32f();
    let enc = t.encoding.unwrap_or(if ch.is_colour() {
        Encoding::Srgb
    } else if ch == Ch::N {
        Encoding::Normal
    } else {
        Encoding::Linear
    });
    let decode = |v: f32| match enc {
        Encoding::Srgb => srgb_to_linear(v),
        Encoding::Linear => v,
        Encoding::Normal => 2.0 * v - 1.0,
    };
    let comps: Vec<usize> = if ch.arity() == 3 {
        vec![0, 1, 2]
    } else {
        vec![t.component.unwrap_or(0)]
    };
    if comps.iter().any(|&c| c > 2) {
        return Err("component must be 0, 1 or 2".into());
    }
    let px = rgb.as_raw();
    let mut planes: Vec<Vec<f32>> = comps
        .iter()
        .map(|&c| (0..w * h).map(|i| decode(px[3 * i + c])).collect())
        .collect();
    if ch == Ch::N {
        // Decoded 8-bit normals are not unit length: renormalise.
        for i in 0..w * h {
            let n = Vec3::new(planes[0][i], planes[1][i], planes[2][i]).normalize_or_zero();
            planes[0][i] = n.x;
            planes[1][i] = n.y;
            planes[2][i] = n.z;
        }
    }
    Ok((w, h, planes))
}
