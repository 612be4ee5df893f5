//! The wavefront (stream) integrator: the path tracer of [`super::path`] with another
//! schedule. Each worker takes a tile of image rows and carries all its camera samples at
//! once, as a batch of paths that moves through stages:
//!
//! 1. **camera** (`camera.rs`): camera rays for every pixel of the tile, extended together;
//!    the first hits fill the intrinsic buffers and spawn the paths that estimate them;
//! 2. **extend** (`extend.rs`): the closest hit of every live path's ray, its surface data
//!    built a few rays later, once `pipeline.rs` has had its chain of loads brought in;
//! 3. **shade** (`bounce.rs`): emission found, a light sample and its shadow request, the
//!    BSDF sample and Russian roulette, for every path that hit something, with the random
//!    numbers of the whole stage drawn beforehand in SIMD lanes (`uniforms.rs`, every light
//!    group's included), the environment sample's entries asked for a few paths ahead
//!    (`pipeline.rs`), and the BSDF samples of eight paths drawn together in SIMD lanes
//!    (`scatter.rs`, over [`crate::bsdf::lanes`]);
//! 4. **shadow** (`extend.rs`): every shadow request of the stage traced as one batch, and
//!    the light it lets through accumulated;
//! 5. **accumulate and compact** (`batch.rs`): finished paths hand their radiance to their
//!    camera sample (beauty, E/S1/S2/Q, B, Lm, the layers) and leave the batch.
//!
//! One physics, two schedules: every stage calls the scalar tracer's own pieces
//! ([`Shading`](super::surface::Shading), the BSDF, [`LightSet`](super::lights::LightSet),
//! [`Walk`](super::path::Walk), the shadow transmittance, the sampler), or their lanes, which
//! give each lane the scalar piece's bits (`bsdf::lanes`), and consumes each
//! path's random numbers in the same order, so a wavefront sample is the scalar tracer's
//! sample, bit for bit, whatever the batch. Images are therefore bit-identical for any thread
//! count, and resuming works as for the scalar tracer. The tests compare both with the
//! scalar tracer's committed references, per pixel.
//!
//! Depends on what `super::path` depends on; nothing outside `render` depends on it except
//! the pass loop's dispatch.

mod batch;
mod bounce;
mod camera;
mod extend;
mod pipeline;
mod scatter;
mod uniforms;

use super::RenderSettings;
use super::camera::RayGen;
use super::film::Film;
use super::world::World;
use rayon::prelude::*;

/// About this many camera samples go through the stages together.
pub const BATCH: usize = 2048;

/// At most this many samples of a pixel go through the stages together, when a pass asks for
/// several: a batch is then `BATCH / SAMPLES` pixels of a tile, each with its samples side by
/// side (coherent camera rays, and a film of a few dozen kilobytes that stays in cache).
pub const SAMPLES: u32 = 16;

/// Accumulate samples `[s0, s1)` of every pixel into `film` (the contract of
/// [`super::render_pass`]).
pub fn render_pass(
    world: &World,
    rays: &RayGen,
    settings: &RenderSettings,
    film: &mut Film,
    s0: u32,
    s1: u32,
    progress: &(dyn Fn(u64) + Sync),
) {
    let w = film.width as usize;
    // A tile is whole rows; a batch is a run of its pixels with up to SAMPLES samples each.
    let rows = (BATCH / w).max(1);
    let per_pixel = (s1 - s0).clamp(1, SAMPLES);
    let pixels_per_batch = (BATCH / per_pixel as usize).max(1);
    film.pixels
        .par_chunks_mut(w * rows)
        .enumerate()
        .for_each(|(tile, pixels)| {
            let mut b = batch::Batch::new(world, rays, settings);
            let mut first = (tile * rows * w) as u32;
            for block in pixels.chunks_mut(pixels_per_batch) {
                let mut s = s0;
                while s < s1 {
                    let e = (s + per_pixel).min(s1);
                    b.run(first, block, s, e);
                    s = e;
                }
                first += block.len() as u32;
            }
            progress((pixels.len() / w) as u64 * (s1 - s0) as u64);
        });
    film.spp_done = s1;
}
