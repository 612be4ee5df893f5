//! Error metrics of an image against a reference, and `epbr compare`'s outputs: relMSE, MAE
//! and RMSE on HDR values; PSNR, SSIM and ꟻLIP on the tonemapped pair; HDR-ꟻLIP on the HDR
//! pair; each over the whole image and over the masks from the reference's X (background,
//! transparent, specular, diffuse). Definitions: docs/metrics.md; agreement with scikit-image,
//! OpenImageIO and NVIDIA's flip-evaluator: tests/metrics_reference.rs.
//!
//! - `input`: reading and checking the images and X (every bad input is an error naming the
//!   file); `masks`: the partition; `compare`: the per-pixel maps and masked means;
//!   `ssim`, `flip`: the two metrics written here (no faithful crate exists);
//!   `folder`: matching views by name; `report`: JSON, heat maps, HTML; `run`: the command.
//!
//! Needs only images: depends on `imageio`, `channels` and `math`, never on the renderer, the
//! scene, the loaders or the acceleration structures.

pub mod compare;
pub mod flip;
pub mod folder;
pub mod input;
pub mod masks;
pub mod report;
pub mod run;
pub mod ssim;

pub use compare::{MaskMetrics, Pair, compare};
pub use input::{CompareError, Image};
pub use masks::Mask;
pub use run::{CompareJob, CompareOutcome, run_compare};
