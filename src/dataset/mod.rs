//! Datasets: `epbr dataset run JOB.toml` renders many views of many scenes (paired RGB and
//! intrinsic buffers) with sampled cameras, lighting and materials, resumably and in shards;
//! `epbr dataset merge DIR` checks and indexes the result. A view is a pure function of
//! (job, view index): `job` (the file and its checks), `random` (per-view streams),
//! `cameras` (scene cameras or sampled ones passing a probe-ray test), `variations` (lights
//! and materials), `budget` (fixed spp or target noise), `layout` (files, completeness),
//! `render_view` (one view, with checkpoints), `runner` (a shard), `merge` and
//! `contact_sheet`. `docs/dataset.md` is the user's guide.
//!
//! Uses `app` (the interrupt flag, meta.json), `render`, `output`, `imageio`, `loader`,
//! `scene`; nothing but the binary uses it.

pub mod budget;
pub mod cameras;
pub mod contact_sheet;
pub mod job;
pub mod layout;
pub mod merge;
pub mod random;
pub mod render_view;
pub mod runner;
pub mod variations;

pub use merge::merge;
pub use runner::{RunArgs, RunOutcome, run};
