//! Rendering: the scene prepared for tracing (`world`), surfaces and the shading-normal
//! policy (`surface`), lights (`lights`), shadow rays through panes (`shadow`, with the panes' own structure
//! `panes`), the path
//! tracer with its first-hit buffers (`path`), the naive cross-check (`naive`), cameras,
//! film accumulation and the pass loop that drives them (this file).
//!
//! Depends on `math`, `bsdf`, `scene` and `accel`; knows no file format (outputs are
//! written by `crate::output`).

pub mod buffers;
pub mod camera;
pub mod film;
pub mod lights;
pub mod naive;
pub mod nee;
pub mod panes;
pub mod path;
pub mod shadow;
pub mod surface;
pub mod wavefront;
pub mod world;

use crate::math::sampler::{Sampler, SamplerKind};
use camera::RayGen;
use film::Film;
use path::PathSettings;
use rayon::prelude::*;
use world::World;

/// Which integrator to run.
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
pub enum Integrator {
    /// Path tracing with light sampling and MIS, one path at a time: the reference (the
    /// library's default; `epbr render` and `epbr dataset` default to `wavefront`).
    #[default]
    Path,
    /// BSDF sampling only (a cross-check; cannot find point or directional lights).
    Naive,
    /// The path tracer scheduled as a wavefront: batches of paths through stages
    /// (`render::wavefront`); the same samples as `path`, bit for bit, in fewer instructions.
    Wavefront,
}

/// Everything that decides the pixels of a render (written into each output's metadata).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RenderSettings {
    pub spp: u32,
    pub max_depth: u32,
    pub rr_depth: u32,
    pub seed: u32,
    pub width: u32,
    pub height: u32,
    pub integrator: Integrator,
    /// Acceleration backend (recorded; the world is built with it).
    #[serde(default)]
    pub accel: crate::accel::Backend,
    /// Random-number stream: Owen-scrambled Sobol (default) or independent.
    #[serde(default)]
    pub sampler: SamplerKind,
    /// How next-event estimation chooses a light (recorded; the world is built with it).
    #[serde(default)]
    pub light_sampler: lights::LightSampler,
    /// Every sample of a pixel uses the ray through the pixel centre.
    pub pixel_center: bool,
    /// Estimate the intrinsic buffers (first-hit lobe floor, B paths).
    pub want_x: bool,
    pub lobe_floor: f32,
    /// Debug: camera rays skip their first hit where it has T > 0 (renders what B estimates).
    #[serde(default)]
    pub camera_skips_transparent: bool,
    /// Optional buffers estimated beside the standard ones (`--x-extra`).
    #[serde(default)]
    pub x_extra: Vec<XExtra>,
}

/// An optional intrinsic buffer, estimated only when asked (each costs extra paths).
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, clap::ValueEnum,
)]
#[serde(rename_all = "lowercase")]
pub enum XExtra {
    /// `Lm.R..B`: the radiance arriving at the first hit along the mirror direction of the
    /// camera ray (one more path per sample), the compositor's screen-space-reflection oracle.
    Mirror,
}

impl Default for RenderSettings {
    fn default() -> Self {
        RenderSettings {
            spp: 64,
            max_depth: 64,
            rr_depth: 5,
            seed: 0,
            width: 640,
            height: 480,
            integrator: Integrator::Path,
            accel: crate::accel::Backend::Wide,
            sampler: SamplerKind::Sobol,
            light_sampler: lights::LightSampler::Tree,
            pixel_center: false,
            want_x: true,
            lobe_floor: 0.1,
            camera_skips_transparent: false,
            x_extra: Vec::new(),
        }
    }
}

impl RenderSettings {
    /// Is `Lm` estimated (and written)?
    pub fn want_mirror(&self) -> bool {
        self.want_x && self.x_extra.contains(&XExtra::Mirror)
    }

    pub(crate) fn path_settings(&self) -> PathSettings {
        PathSettings {
            max_depth: self.max_depth.max(1),
            rr_depth: self.rr_depth,
            lobe_floor: self.lobe_floor,
            camera_skips_transparent: self.camera_skips_transparent,
            mirror: self.want_mirror(),
        }
    }
}

/// Salt of the independent stream used by the B (background) paths.
pub(crate) const B_STREAM: u32 = 0xB0B0_1234;

/// Accumulate samples `[s0, s1)` of every pixel into `film` (each pixel's samples in order);
/// `progress(rows_done)` is called as rows finish, each row counting once per sample (from
/// worker threads; a pass reports `(s1 - s0) * height` in all).
pub fn render_pass(
    world: &World,
    rays: &RayGen,
    settings: &RenderSettings,
    film: &mut Film,
    s0: u32,
    s1: u32,
    progress: &(dyn Fn(u64) + Sync),
) {
    if settings.integrator == Integrator::Wavefront {
        return wavefront::render_pass(world, rays, settings, film, s0, s1, progress);
    }
    let ps = settings.path_settings();
    let isa = crate::math::simd::Isa::detect();
    let w = film.width as usize;
    film.pixels
        .par_chunks_mut(w)
        .enumerate()
        .for_each(|(y, row)| {
            for (x, acc) in row.iter_mut().enumerate() {
                let pixel = (y * w + x) as u32;
                for s in s0..s1 {
                    let mut sampler = Sampler::with_kind(settings.sampler, settings.seed, pixel, s);
                    let j = sampler.next_2d();
                    let (ox, oy) = if settings.pixel_center {
                        (0.5, 0.5)
                    } else {
                        (j.x, j.y)
                    };
                    let ray = rays.ray(x as f32 + ox, y as f32 + oy);
                    let rec = match settings.integrator {
                        Integrator::Path => {
                            let mut bs = Sampler::with_kind(
                                settings.sampler,
                                settings.seed ^ B_STREAM,
                                pixel,
                                s,
                            );
                            path::camera_sample(
                                world,
                                &ps,
                                ray,
                                &rays.camera_from_world,
                                settings.want_x,
                                &mut sampler,
                                &mut bs,
                            )
                        }
                        Integrator::Wavefront => unreachable!("dispatched above"),
                        Integrator::Naive => buffers::SampleRecord {
                            beauty: naive::radiance(world, &ps, ray, &mut sampler),
                            ..Default::default()
                        },
                    };
                    acc.add_with(&rec, settings.want_x, isa);
                }
            }
            progress((s1 - s0) as u64);
        });
    film.spp_done = s1;
}

/// Object and material ids of the first hit through each pixel centre.
pub fn render_ids(world: &World, rays: &RayGen, film: &mut Film) {
    let w = film.width as usize;
    let ids: Vec<(u32, u32)> = (0..film.pixels.len())
        .into_par_iter()
        .map(|i| {
            let ray = rays.ray((i % w) as f32 + 0.5, (i / w) as f32 + 0.5);
            match world.intersect(&ray, u32::MAX) {
                Some(h) => {
                    let pr = world.prims[h.prim as usize];
                    (
                        pr.mesh + 1,
                        world.scene.meshes[pr.mesh as usize].material + 1,
                    )
                }
                None => (0, 0),
            }
        })
        .collect();
    (film.object_id, film.material_id) = ids.into_iter().unzip();
}
