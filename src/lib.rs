//! epbr: a physically based CPU path tracer for the ePBR material model that writes, beside
//! every image, the intrinsic buffers X that describe it. See ARCHITECTURE.md.

pub mod accel;
pub mod app;
pub mod bsdf;
pub mod channels;
pub mod compose;
pub mod dataset;
pub mod export;
pub mod imageio;
pub mod loader;
pub mod math;
pub mod metrics;
pub mod output;
pub mod render;
pub mod scene;
