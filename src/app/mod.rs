//! The jobs the command line runs, as library functions (so tests can call them): `render`
//! loads a scene, renders one or more cameras progressively with checkpoints, and writes
//! each view's beauty, intrinsic buffers, previews and metadata; `compose` recomposes an image
//! from the buffers (`crate::compose`) and writes it.
//!
//! This is the only module that ties loading, rendering and output together.

pub mod compose_job;
pub mod meta;
pub mod render_job;

pub use compose_job::{ComposeJob, ComposeOutcome, run_compose};
pub use render_job::{RenderJob, RenderOutcome, run_render};

/// Errors of a job, each naming what failed.
#[derive(Debug, thiserror::Error)]
pub enum JobError {
    #[error(transparent)]
    Load(#[from] crate::loader::LoadError),
    #[error(transparent)]
    Output(#[from] crate::imageio::OutputError),
    #[error(transparent)]
    Compose(#[from] crate::compose::ComposeError),
    #[error("{0}")]
    Invalid(String),
    #[error("interrupted; the progress so far is saved in {0} (continue with --resume)")]
    Interrupted(std::path::PathBuf),
}
