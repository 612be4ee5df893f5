//! The state a batch carries between stages: one [`Cam`] per camera sample of the tile, the
//! live [`PathState`]s (each a radiance estimate in flight: the scalar tracer's `radiance`
//! call), and the shadow requests of the current stage. `Batch::run` drives the stages.

use super::{bounce, camera, extend};
use crate::accel::Ray;
use crate::bsdf::{Kernels, LobeWeights};
use crate::math::sampler::Sampler;
use crate::render::RenderSettings;
use crate::render::buffers::SampleRecord;
use crate::render::camera::RayGen;
use crate::render::film::PixelAccum;
use crate::render::nee::LightRay;
use crate::render::path::{PathSettings, Prev, Walk};
use crate::render::surface::SurfaceHit;
use crate::render::world::World;
use glam::Vec3;

/// What a path's radiance estimates for its camera sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// The continuation of the first hit's BSDF sample: weighted into E, S1, S2, Q.
    Main,
    /// The straight continuation behind a transparent first hit: B.
    Background,
    /// Along the mirror direction at the first hit: Lm.
    Mirror,
    /// The whole beauty (camera rays that skip transparent first hits, a debug mode).
    Beauty,
}

/// One camera sample while its paths are in flight.
#[derive(Clone, Debug, Default)]
pub struct Cam {
    pub rec: SampleRecord,
    /// The first hit's lobe weights, which split the light buffers into the layers; `None`
    /// when the sample has no surface to compose (a miss, or the beauty path).
    pub weights: Option<LobeWeights>,
    /// The kernel weights of the first hit's BSDF sample, which multiply the main path's
    /// radiance.
    pub main_kw: Kernels,
    /// The mirror ray (and the primitive it leaves), traced once the B path is done: both
    /// draw from the same buffer stream, B first.
    pub mirror: Option<(Ray, u32)>,
}

/// A radiance estimate in flight.
#[derive(Clone, Debug)]
pub struct PathState {
    pub cam: u32,
    pub role: Role,
    pub sampler: Sampler,
    pub ray: Ray,
    /// The primitive the ray leaves.
    pub skip: u32,
    pub walk: Walk,
    pub prev: Prev,
    /// Radiance gathered so far.
    pub l: Vec3,
}

impl PathState {
    pub fn new(
        cam: u32,
        role: Role,
        sampler: Sampler,
        ray: Ray,
        skip: u32,
        depth: u32,
        prev: Prev,
    ) -> Self {
        PathState {
            cam,
            role,
            sampler,
            ray,
            skip,
            walk: Walk::new(depth),
            prev,
            l: Vec3::ZERO,
        }
    }
}

/// Where the light a shadow request lets through goes.
#[derive(Clone, Copy, Debug)]
pub enum Target {
    /// Into a path's radiance, times `bf` = throughput x BSDF value at the light direction.
    Path { index: u32, bf: Vec3 },
    /// Into a camera sample's light buffers, times the first hit's kernels.
    Cam { index: u32, k: Kernels },
}

/// A light sample waiting for its shadow ray, and where its light goes.
#[derive(Clone, Copy, Debug)]
pub struct ShadowReq {
    pub target: Target,
    pub light: LightRay,
}

pub struct Batch<'w, 's> {
    pub world: &'w World<'s>,
    pub rays: &'w RayGen,
    pub settings: &'w RenderSettings,
    pub ps: PathSettings,
    pub cams: Vec<Cam>,
    pub paths: Vec<PathState>,
    /// The closest hit of each path's ray (filled by the extend stage).
    pub hits: Vec<Option<SurfaceHit>>,
    pub shadows: Vec<ShadowReq>,
    /// The paths that ended in the current shade stage, by index, ascending.
    pub dead: Vec<u32>,
    /// The SIMD instruction set the stages use.
    pub isa: crate::math::simd::Isa,
    /// The camera stage's samplers and rays.
    pub cam_samplers: Vec<Sampler>,
    pub cam_rays: Vec<Ray>,
    /// The random-number stage's lanes (sampler states in, raw numbers out).
    pub lanes: super::uniforms::Lanes,
}

/// A worker's buffers, kept between batches (a batch is one tile for one sample, so
/// allocating and growing them per batch cost more than a tenth of the render).
#[derive(Default)]
struct Scratch {
    cams: Vec<Cam>,
    paths: Vec<PathState>,
    hits: Vec<Option<SurfaceHit>>,
    shadows: Vec<ShadowReq>,
    dead: Vec<u32>,
    cam_samplers: Vec<Sampler>,
    cam_rays: Vec<Ray>,
    lanes: super::uniforms::Lanes,
}

thread_local! {
    static SCRATCH: std::cell::Cell<Scratch> = std::cell::Cell::new(Scratch::default());
}

impl<'w, 's> Batch<'w, 's> {
    /// A batch with this thread's buffers (handed back when it is dropped).
    pub fn new(world: &'w World<'s>, rays: &'w RayGen, settings: &'w RenderSettings) -> Self {
        let sc = SCRATCH.take();
        Batch {
            world,
            rays,
            settings,
            ps: settings.path_settings(),
            cams: sc.cams,
            paths: sc.paths,
            hits: sc.hits,
            shadows: sc.shadows,
            dead: sc.dead,
            isa: crate::math::simd::Isa::detect(),
            cam_samplers: sc.cam_samplers,
            cam_rays: sc.cam_rays,
            lanes: sc.lanes,
        }
    }

    /// Samples `s0..s1` of the pixels from `first` on, added to their accumulators `pixels`
    /// (in pixel order, each pixel's samples in sample order) straight from the batch's
    /// camera samples.
    pub fn run(&mut self, first: u32, pixels: &mut [PixelAccum], s0: u32, s1: u32) {
        let m = s1 - s0;
        camera::first_hits(self, first, pixels.len(), s0, m);
        extend::shadows(self);
        while !self.paths.is_empty() {
            extend::closest(self);
            bounce::shade(self);
            extend::shadows(self);
            self.retire();
        }
        let with_x = self.settings.want_x;
        for (cams, acc) in self.cams.chunks_exact_mut(m as usize).zip(pixels) {
            for cam in cams {
                let rec = &mut cam.rec;
                if let Some(w) = &cam.weights {
                    let x = &mut rec.x;
                    [x.ld, x.ls, x.lt] = w.split(x.e, x.s1, x.s2, x.q);
                    rec.beauty = x.le + x.ld + x.ls + x.lt;
                }
                acc.add_with(rec, with_x, self.isa);
            }
        }
    }

    /// Hand the radiance of every finished path to its camera sample (and start the mirror
    /// path a finished B path was holding back), then drop them from the batch.
    fn retire(&mut self) {
        // From the last dead path down, so that each swap_remove moves a live path into the
        // gap (every dead path after it is already gone); only the dead paths are touched.
        // The order of the paths left decides no value: each accumulates only its own
        // radiance, and each camera sample's buffers get one add per path role.
        while let Some(i) = self.dead.pop() {
            let p = self.paths.swap_remove(i as usize);
            let cam = &mut self.cams[p.cam as usize];
            let l = p.l;
            match p.role {
                Role::Main => {
                    let (k, x) = (cam.main_kw, &mut cam.rec.x);
                    x.e += k.diffuse * l;
                    x.s1 += k.s1 * l;
                    x.s2 += k.s2 * l;
                    x.q += k.q * l;
                }
                Role::Background => {
                    cam.rec.x.b = l;
                    if let Some((ray, skip)) = cam.mirror.take() {
                        self.paths.push(mirror_path(p.cam, p.sampler, ray, skip));
                    }
                }
                Role::Mirror => cam.rec.x.lm = l,
                Role::Beauty => {
                    cam.rec.beauty = l;
                    cam.rec.miss_le = l;
                }
            }
        }
    }
}

impl Drop for Batch<'_, '_> {
    fn drop(&mut self) {
        use std::mem::take;
        let mut sc = Scratch {
            cams: take(&mut self.cams),
            paths: take(&mut self.paths),
            hits: take(&mut self.hits),
            shadows: take(&mut self.shadows),
            dead: take(&mut self.dead),
            cam_samplers: take(&mut self.cam_samplers),
            cam_rays: take(&mut self.cam_rays),
            lanes: take(&mut self.lanes),
        };
        sc.cams.clear();
        sc.paths.clear();
        sc.shadows.clear();
        sc.dead.clear();
        SCRATCH.set(sc);
    }
}

/// The path that estimates Lm (segment 2, lights found with weight 1, as after a mirror).
pub fn mirror_path(cam: u32, sampler: Sampler, ray: Ray, skip: u32) -> PathState {
    PathState::new(cam, Role::Mirror, sampler, ray, skip, 2, Prev::Delta)
}
