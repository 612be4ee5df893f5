//! The compositor's input: named image planes (the buffers of X, from a render folder or from
//! anywhere else), the camera intrinsics and the names behind the ids, with the checks every
//! input passes (sizes, NaN, infinities) before anything is composed.

use super::ComposeError;
use glam::Vec3;
use std::collections::HashMap;

/// A channel group the compositor knows (a closed set: each has its x.exr names).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Ch {
    N,
    D,
    Alpha,
    A,
    R,
    M,
    T,
    Ior,
    Ks,
    Ksm,
    Le,
    E,
    S1,
    S2,
    Q,
    B,
    Lem,
    Ld,
    Ls,
    Lt,
    Lm,
    Beauty,
    ObjectId,
    MaterialId,
}

impl Ch {
    pub const ALL: [Ch; 24] = [
        Ch::N,
        Ch::D,
        Ch::Alpha,
        Ch::A,
        Ch::R,
        Ch::M,
        Ch::T,
        Ch::Ior,
        Ch::Ks,
        Ch::Ksm,
        Ch::Le,
        Ch::E,
        Ch::S1,
        Ch::S2,
        Ch::Q,
        Ch::B,
        Ch::Lem,
        Ch::Ld,
        Ch::Ls,
        Ch::Lt,
        Ch::Lm,
        Ch::Beauty,
        Ch::ObjectId,
        Ch::MaterialId,
    ];

    /// The name of the group in x.exr (the prefix of its channels) and in mapping files.
    pub fn key(self) -> &'static str {
        match self {
            Ch::N => "N",
            Ch::D => "D",
            Ch::Alpha => "alpha",
            Ch::A => "A",
            Ch::R => "R",
            Ch::M => "M",
            Ch::T => "T",
            Ch::Ior => "ior",
            Ch::Ks => "ks",
            Ch::Ksm => "ksm",
            Ch::Le => "Le",
            Ch::E => "E",
            Ch::S1 => "S1",
            Ch::S2 => "S2",
            Ch::Q => "Q",
            Ch::B => "B",
            Ch::Lem => "Lem",
            Ch::Ld => "Ld",
            Ch::Ls => "Ls",
            Ch::Lt => "Lt",
            Ch::Lm => "Lm",
            Ch::Beauty => "beauty",
            Ch::ObjectId => "object_id",
            Ch::MaterialId => "material_id",
        }
    }

    pub fn from_key(key: &str) -> Option<Ch> {
        Ch::ALL.into_iter().find(|c| c.key() == key)
    }

    /// EXR channel names of the group as the renderer writes them (`beauty.exr` for Beauty).
    pub fn exr_names(self) -> &'static [&'static str] {
        match self {
            Ch::N => &["N.X", "N.Y", "N.Z"],
            Ch::D => &["D.Z"],
            Ch::Alpha => &["alpha.A"],
            Ch::A => &["A.R", "A.G", "A.B"],
            Ch::R => &["R.Y"],
            Ch::M => &["M.Y"],
            Ch::T => &["T.Y"],
            Ch::Ior => &["ior.Y"],
            Ch::Ks => &["ks.Y"],
            Ch::Ksm => &["ksm.Y"],
            Ch::Le => &["Le.R", "Le.G", "Le.B"],
            Ch::E => &["E.R", "E.G", "E.B"],
            Ch::S1 => &["S1.R", "S1.G", "S1.B"],
            Ch::S2 => &["S2.R", "S2.G", "S2.B"],
            Ch::Q => &["Q.R", "Q.G", "Q.B"],
            Ch::B => &["B.R", "B.G", "B.B"],
            Ch::Lem => &crate::channels::LEM,
            Ch::Ld => &["Ld.R", "Ld.G", "Ld.B"],
            Ch::Ls => &["Ls.R", "Ls.G", "Ls.B"],
            Ch::Lt => &["Lt.R", "Lt.G", "Lt.B"],
            Ch::Lm => &crate::channels::MIRROR,
            Ch::Beauty => &["R", "G", "B"],
            Ch::ObjectId => &["object_id.I"],
            Ch::MaterialId => &["material_id.I"],
        }
    }

    pub fn arity(self) -> usize {
        self.exr_names().len()
    }

    /// Colour (radiance or reflectance) held in a PNG as sRGB-encoded values.
    pub fn is_colour(self) -> bool {
        matches!(
            self,
            Ch::A
                | Ch::Le
                | Ch::E
                | Ch::S1
                | Ch::S2
                | Ch::Q
                | Ch::B
                | Ch::Lem
                | Ch::Ld
                | Ch::Ls
                | Ch::Lt
                | Ch::Lm
                | Ch::Beauty
        )
    }

    /// Needs HDR values: a PNG for it is an error (E from a PNG is accepted with a warning).
    pub fn needs_hdr(self) -> bool {
        self.is_colour() && !matches!(self, Ch::A | Ch::E) || self == Ch::D
    }

    /// Integer ids (u32 in x.exr).
    pub fn is_id(self) -> bool {
        matches!(self, Ch::ObjectId | Ch::MaterialId)
    }
}

/// One image plane.
#[derive(Clone, Debug)]
pub enum Plane {
    Scalar(Vec<f32>),
    Rgb(Vec<Vec3>),
    Id(Vec<u32>),
}

impl Plane {
    fn len(&self) -> usize {
        match self {
            Plane::Scalar(v) => v.len(),
            Plane::Rgb(v) => v.len(),
            Plane::Id(v) => v.len(),
        }
    }
}

/// A pinhole camera in pixel units: camera space looks down -Z, +Y up, +X right; pixel (x, y)
/// covers [x, x+1) x [y, y+1) with (0, 0) at the top left.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Intrinsics {
    pub focal_px: f32,
    pub cx: f32,
    pub cy: f32,
}

impl Intrinsics {
    /// The camera-space direction through image point (x, y), with z = -1.
    #[inline]
    pub fn dir(&self, x: f32, y: f32) -> Vec3 {
        Vec3::new(
            (x - self.cx) / self.focal_px,
            (self.cy - y) / self.focal_px,
            -1.0,
        )
    }

    /// Image point of a camera-space point in front of the camera (p.z < 0).
    #[inline]
    pub fn project(&self, p: Vec3) -> (f32, f32) {
        let k = self.focal_px / -p.z;
        (self.cx + p.x * k, self.cy - p.y * k)
    }
}

/// Names of materials and objects by id (0 = nothing), for edits.
#[derive(Clone, Debug, Default)]
pub struct Names {
    pub materials: Vec<(u32, String)>,
    pub objects: Vec<(u32, String)>,
}

/// Every input of a composition, checked.
#[derive(Clone, Debug, Default)]
pub struct Buffers {
    pub width: usize,
    pub height: usize,
    pub camera: Option<Intrinsics>,
    pub names: Names,
    planes: HashMap<Ch, Plane>,
    /// Where each plane came from ("x.exr channel A.R..." or a file), for messages.
    origin: HashMap<Ch, String>,
    /// Where the buffers came from (a folder), for messages.
    pub source: String,
    pub warnings: Vec<String>,
}

impl Buffers {
    pub fn new(width: usize, height: usize, source: String) -> Self {
        Buffers {
            width,
            height,
            source,
            ..Default::default()
        }
    }

    pub fn len(&self) -> usize {
        self.width * self.height
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub fn has(&self, ch: Ch) -> bool {
        self.planes.contains_key(&ch)
    }

    pub fn origin(&self, ch: Ch) -> &str {
        self.origin.get(&ch).map(|s| s.as_str()).unwrap_or("")
    }

    /// Add a plane; its size must be the image's.
    pub fn insert(&mut self, ch: Ch, plane: Plane, origin: String) -> Result<(), ComposeError> {
        if plane.len() != self.len() {
            return Err(ComposeError::Input(format!(
                "{origin}: {} has {} pixels, the other buffers {}x{} = {}",
                ch.key(),
                plane.len(),
                self.width,
                self.height,
                self.len()
            )));
        }
        self.planes.insert(ch, plane);
        self.origin.insert(ch, origin);
        Ok(())
    }

    /// Set a plane to a constant (a documented default), with a warning.
    pub fn default_scalar(&mut self, ch: Ch, value: f32, why: &str) {
        self.warnings.push(format!(
            "{}: no {} buffer; using {} = {value} everywhere ({why})",
            self.source,
            ch.key(),
            ch.key()
        ));
        self.planes
            .insert(ch, Plane::Scalar(vec![value; self.len()]));
        self.origin.insert(ch, format!("default {value}"));
    }

    pub fn default_rgb(&mut self, ch: Ch, value: Vec3, why: &str) {
        self.warnings.push(format!(
            "{}: no {} buffer; using {} = {value} everywhere ({why})",
            self.source,
            ch.key(),
            ch.key()
        ));
        self.planes.insert(ch, Plane::Rgb(vec![value; self.len()]));
        self.origin.insert(ch, format!("default {value}"));
    }

    fn missing(&self, ch: Ch, what: &str) -> ComposeError {
        ComposeError::Input(format!(
            "{}: the {} buffer ({}) is missing; {what} needs it",
            self.source,
            ch.key(),
            ch.exr_names().join(" ")
        ))
    }

    /// A scalar plane that `what` needs.
    pub fn scalar(&self, ch: Ch, what: &str) -> Result<&[f32], ComposeError> {
        match self.planes.get(&ch) {
            Some(Plane::Scalar(v)) => Ok(v),
            _ => Err(self.missing(ch, what)),
        }
    }

    pub fn rgb(&self, ch: Ch, what: &str) -> Result<&[Vec3], ComposeError> {
        match self.planes.get(&ch) {
            Some(Plane::Rgb(v)) => Ok(v),
            _ => Err(self.missing(ch, what)),
        }
    }

    pub fn ids(&self, ch: Ch, what: &str) -> Result<&[u32], ComposeError> {
        match self.planes.get(&ch) {
            Some(Plane::Id(v)) => Ok(v),
            _ => Err(self.missing(ch, what)),
        }
    }

    pub fn scalar_opt(&self, ch: Ch) -> Option<&[f32]> {
        match self.planes.get(&ch) {
            Some(Plane::Scalar(v)) => Some(v),
            _ => None,
        }
    }

    pub fn rgb_opt(&self, ch: Ch) -> Option<&[Vec3]> {
        match self.planes.get(&ch) {
            Some(Plane::Rgb(v)) => Some(v),
            _ => None,
        }
    }

    /// Replace a scalar plane (edits).
    pub fn set_scalar(&mut self, ch: Ch, v: Vec<f32>) {
        self.planes.insert(ch, Plane::Scalar(v));
    }

    pub fn set_rgb(&mut self, ch: Ch, v: Vec<Vec3>) {
        self.planes.insert(ch, Plane::Rgb(v));
    }

    /// Background pixels: alpha = 0 where alpha is known, else D = +inf, else none.
    pub fn background(&self) -> Vec<bool> {
        if let Some(a) = self.scalar_opt(Ch::Alpha) {
            a.iter().map(|&a| a == 0.0).collect()
        } else if let Some(d) = self.scalar_opt(Ch::D) {
            d.iter().map(|&d| d == f32::INFINITY).collect()
        } else {
            vec![false; self.len()]
        }
    }
}

/// Check one channel's raw values: NaN nowhere, infinities only where `inf_ok(pixel)` (+inf
/// of D and dist on background pixels). The error names the file, the channel and the pixel.
pub fn check_finite(
    file: &str,
    channel: &str,
    width: usize,
    values: &[f32],
    inf_ok: impl Fn(usize) -> bool,
) -> Result<(), ComposeError> {
    if values.iter().all(|v| v.is_finite()) {
        return Ok(());
    }
    for (i, &v) in values.iter().enumerate() {
        if v.is_finite() || (v == f32::INFINITY && inf_ok(i)) {
            continue;
        }
        let what = if v.is_nan() {
            "NaN".to_string()
        } else {
            format!("{v}")
        };
        let hint = if v.is_infinite() && (channel.starts_with("D.") || channel.starts_with("dist."))
        {
            " (+inf is allowed there only on background pixels, alpha = 0)"
        } else {
            ""
        };
        return Err(ComposeError::Input(format!(
            "{file}: channel {channel} is {what} at pixel ({}, {}){hint}",
            i % width.max(1),
            i / width.max(1)
        )));
    }
    Ok(())
}
