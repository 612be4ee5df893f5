//! The render's results as files: the film turned into named channels (`images`), the image
//! files of a view written together in parallel (`view`), and the resumable checkpoint. Image formats and atomic writes live in `crate::imageio`.
//!
//! Depends on `render` (the film), `channels` and `imageio`; knows no scene.

pub mod checkpoint;
pub mod images;
pub mod view;

/// How the outputs are stored (one serde struct, written into every meta.json as `output`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSettings {
    /// Store the channels whose content allows it as half floats
    /// ([`crate::channels::half_allowed`]), each only when all its values fit the half range;
    /// meta.json lists the channels stored so.
    #[serde(default)]
    pub half: bool,
}
