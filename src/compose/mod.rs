//! The compositor: images recomposed from the intrinsic buffers X, with material edits.
//! Three modes (`docs/compositor.md` has the formulas): `exact` (the identity from the factor
//! buffers and the traced lobe integrals), `layers` (the per-lobe radiance layers) and
//! `screen-space` (only what a decomposition network could predict: split-sum specular with
//! our own DFG table, screen-space reflections, blurred background).
//!
//! Files: `buffers` (the named input planes and their checks), `read` (a render folder),
//! `mapping` (separate images from elsewhere, by a TOML mapping file), `edit`, `exact` (exact
//! and layers), `dfg` (the split-sum table), `pyramid` (the directional pre-filter), `ssr`
//! (the screen-space march), `screen` (the screen-space composition).
//!
//! It needs only images: it depends on `channels`, `imageio`, `math` and `bsdf`, never on the
//! renderer, the scene, the loaders or the acceleration structures, so it works the same on
//! buffers from anywhere (e.g. a network's predictions).

pub mod buffers;
pub mod dfg;
pub mod edit;
pub mod exact;
pub mod mapping;
pub mod pyramid;
pub mod read;
pub mod screen;
pub mod ssr;

pub use buffers::{Buffers, Ch};
pub use edit::Edit;
pub use screen::ReflectionStats;

use glam::Vec3;

/// Errors of a composition: each names the file, channel or edit at fault.
#[derive(Debug, thiserror::Error)]
pub enum ComposeError {
    #[error("{0}")]
    Input(String),
    #[error("{0}")]
    Edit(String),
}

/// Which composition.
#[derive(
    Clone,
    Copy,
    Debug,
    Default,
    PartialEq,
    Eq,
    serde::Serialize,
    serde::Deserialize,
    clap::ValueEnum,
)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    /// The identity from the factor buffers and the traced lobe integrals E, S1, S2, Q.
    #[default]
    Exact,
    /// The per-lobe radiance layers Lem + Ld + Ls + Lt.
    Layers,
    /// Only N, D, A, R, M, T, ior, ks, E, B, Le and the camera: split-sum + screen-space rays.
    ScreenSpace,
}

impl Mode {
    pub fn name(self) -> &'static str {
        match self {
            Mode::Exact => "exact",
            Mode::Layers => "layers",
            Mode::ScreenSpace => "screen-space",
        }
    }
}

/// The radiance image screen-space reflections march in.
#[derive(
    Clone,
    Copy,
    Debug,
    Default,
    PartialEq,
    Eq,
    serde::Serialize,
    serde::Deserialize,
    clap::ValueEnum,
)]
#[serde(rename_all = "lowercase")]
pub enum SsrSource {
    /// The image being composed from X (emission, diffuse and transmission): all a network
    /// pipeline has.
    #[default]
    Composed,
    /// The traced beauty image (beauty.exr).
    Beauty,
}

/// Everything that decides a composition (written beside it).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Settings {
    pub mode: Mode,
    /// Screen-space mode: the traced Lm replaces the march.
    pub oracle: bool,
    pub ssr_source: SsrSource,
    /// The `--edit` specs, in order.
    pub edits: Vec<String>,
}

/// A composed image and what it took.
pub struct Composed {
    pub width: usize,
    pub height: usize,
    pub rgb: Vec<Vec3>,
    /// Screen-space mode: how the reflections were found.
    pub reflections: Option<ReflectionStats>,
    /// Pixels an edit changed.
    pub edited_pixels: usize,
    pub warnings: Vec<String>,
}

/// Does this composition need beauty.exr?
pub fn needs_beauty(s: &Settings) -> bool {
    s.mode == Mode::ScreenSpace && s.ssr_source == SsrSource::Beauty && !s.oracle
}

/// The channel groups a composition with these settings reads (a render folder's x.exr
/// keeps only these as planes; every channel of the file is checked all the same).
pub fn needed(s: &Settings) -> Vec<Ch> {
    use Ch::*;
    let mut v = vec![Alpha, ObjectId, MaterialId, Ksm];
    let factors = [A, M, T, Ior, Ks, E];
    match s.mode {
        Mode::Exact => v.extend(factors.iter().chain(&[Le, S1, S2, Q, Lem])),
        Mode::Layers => {
            v.extend([Lem, Ld, Ls, Lt]);
            if !s.edits.is_empty() {
                v.extend(factors.iter().chain(&[S1, S2, Q]));
            }
        }
        Mode::ScreenSpace => {
            v.extend(factors.iter().chain(&[N, D, R, Le, B]));
            if s.oracle {
                v.push(Lm);
            }
            if needs_beauty(s) {
                v.push(Beauty);
            }
        }
    }
    v
}

/// Check the settings against each other before any file is read.
pub fn check_settings(s: &Settings) -> Result<Vec<Edit>, ComposeError> {
    if s.mode != Mode::ScreenSpace && s.oracle {
        return Err(ComposeError::Input(format!(
            "--oracle replaces the screen-space reflections: it needs --mode screen-space, not {}",
            s.mode.name()
        )));
    }
    if s.mode != Mode::ScreenSpace && s.ssr_source != SsrSource::Composed {
        return Err(ComposeError::Input(format!(
            "--ssr-source applies to --mode screen-space, not {}",
            s.mode.name()
        )));
    }
    let edits: Vec<Edit> = s
        .edits
        .iter()
        .map(|e| edit::parse(e))
        .collect::<Result<_, _>>()?;
    for e in &edits {
        if let Some((p, _)) = e.ops.iter().find(|(p, _)| !p.honoured_by(s.mode)) {
            return Err(edit::not_honoured(e, *p, s.mode));
        }
    }
    Ok(edits)
}

/// Compose `buf` (consumed: edits change it) with `settings`.
pub fn compose(mut buf: Buffers, settings: &Settings) -> Result<Composed, ComposeError> {
    let edits = check_settings(settings)?;
    let orig = (settings.mode == Mode::Layers && !edits.is_empty()).then(|| buf.clone());
    let mask = edit::apply(&mut buf, &edits, settings.mode)?;
    let edited_pixels = mask.iter().filter(|&&m| m).count();
    let (rgb, reflections) = match settings.mode {
        Mode::Exact => (exact::exact(&buf)?, None),
        Mode::Layers => (
            exact::layers(orig.as_ref().unwrap_or(&buf), &buf, &mask)?,
            None,
        ),
        Mode::ScreenSpace => {
            let (rgb, stats) = screen::compose(&buf, settings, &mask)?;
            (rgb, Some(stats))
        }
    };
    Ok(Composed {
        width: buf.width,
        height: buf.height,
        rgb,
        reflections,
        edited_pixels,
        warnings: buf.warnings,
    })
}
