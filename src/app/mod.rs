//! The jobs the command line runs, as library functions (so tests can call them): `render`
//! loads a scene, renders one or more cameras progressively with checkpoints, and writes
//! each view's beauty, intrinsic buffers, previews and metadata.
//!
//! This is the only module that ties loading, rendering and output together.

pub mod meta;
pub mod render_job;

pub use render_job::{RenderJob, RenderOutcome, run_render};

/// Errors of a job, each naming what failed.
#[derive(Debug, thiserror::Error)]
pub enum JobError {
    #[error(transparent)]
    Load(#[from] crate::loader::LoadError),
    #[error(transparent)]
    Output(#[from] crate::imageio::OutputError),
    #[error("{0}")]
    Invalid(String),
    #[error("interrupted; the progress so far is saved in {0} (continue with --resume)")]
    Interrupted(std::path::PathBuf),
}
