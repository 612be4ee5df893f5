//! The render's results as files: the film turned into named channels (`images`), and the
//! resumable checkpoint. Image formats and atomic writes live in `crate::imageio`.
//!
//! Depends on `render` (the film), `channels` and `imageio`; knows no scene.

pub mod checkpoint;
pub mod images;
