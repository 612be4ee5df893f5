//! The path tracer: next-event estimation and BSDF sampling combined with multiple
//! importance sampling (power heuristic), Russian roulette, and the first-hit estimates of
//! the light buffers made from the same paths as the image.
//!
//! Depth follows Mitsuba: `max_depth` counts path segments including the camera ray
//! (1 = emitters only, 2 = direct light). Crossing a smooth thin pane by its delta
//! transmission is not a bounce, for sampled paths and shadow rays alike; at most
//! [`MAX_PANE_CROSSINGS`] in a row.
//!
//! MIS through panes: a BSDF-sampled path that crosses smooth panes and then finds a light
//! is weighted with the density at the last non-delta vertex times the crossed panes'
//! transmission-lobe probabilities, against the light density from that vertex: the same
//! pair of numbers the shadow ray uses (see `shadow.rs`). After a delta reflection, or from
//! the camera through panes, a light found has weight 1.

use crate::accel::Ray;
use crate::bsdf::{BsdfSample, Kernels, Lobe};
use crate::math::sampler::Sampler;
use crate::render::buffers::{SampleRecord, XSample};
use crate::render::lights::{LightCtx, power_heuristic};
use crate::render::nee::light_requests;
use crate::render::shadow::MAX_PANE_CROSSINGS;
use crate::render::surface::{Shading, SurfaceHit};
use crate::render::world::World;
use glam::Vec3;

/// Settings of the path tracer.
#[derive(Clone, Copy, Debug)]
pub struct PathSettings {
    pub max_depth: u32,
    /// Russian roulette starts at this depth.
    pub rr_depth: u32,
    /// Floor on the first hit's lobe-selection probabilities (for the light buffers).
    pub lobe_floor: f32,
    /// Debug mode: camera rays skip their first hit where it has T > 0 (and only there), so
    /// the image shows what the B buffer estimates.
    pub camera_skips_transparent: bool,
    /// Estimate `Lm`, the radiance arriving at the first hit along the mirror direction.
    pub mirror: bool,
}

/// What the path remembers of its last scattering event, for MIS.
#[derive(Clone, Copy, Debug)]
pub enum Prev {
    /// The camera (possibly through panes): lights found have weight 1.
    Camera,
    /// A delta reflection: no light sample could have produced what follows.
    Delta,
    /// A non-delta vertex (as light selection saw it), whose BSDF density for this
    /// direction (times the transmission-lobe probabilities of the panes crossed since) is
    /// `pdf`.
    Vertex { ctx: LightCtx, pdf: f32 },
}

impl Prev {
    /// The depth and MIS state of the path that the first hit's BSDF sample `bs` continues
    /// (the first hit's light-selection context `ctx`): through a pane the camera's (depth 1,
    /// as if the pane were not there), after another delta lobe no density, else this vertex.
    #[inline(always)]
    pub fn after_first_hit(bs: &BsdfSample, ctx: &LightCtx) -> (u32, Prev) {
        match (crosses_pane(bs), bs.delta) {
            (true, _) => (1, Prev::Camera),
            (false, true) => (2, Prev::Delta),
            (false, false) => (
                2,
                Prev::Vertex {
                    ctx: *ctx,
                    pdf: bs.pdf,
                },
            ),
        }
    }

    /// The state after a bounce that sampled `bs` at a vertex whose light-selection context
    /// is `ctx`: panes multiply the density of the last non-delta vertex, other delta lobes
    /// leave no density, the rest make this vertex the last. Updated in place (see
    /// [`Prev::set_vertex`]).
    #[inline(always)]
    pub fn after_bounce(&mut self, bs: &BsdfSample, ctx: &LightCtx) {
        if crosses_pane(bs) {
            if let Prev::Vertex { pdf, .. } = self {
                *pdf *= bs.pdf;
            }
        } else if bs.delta {
            *self = Prev::Delta;
        } else {
            self.set_vertex(ctx, bs.pdf);
        }
    }

    /// Become `Vertex { ctx, pdf }`, written field by field: assigned as a whole new value,
    /// the state went through a stack temporary whose halves were read back across two
    /// stores just made (a store-forwarding stall at every bounce, perf).
    #[inline(always)]
    fn set_vertex(&mut self, ctx: &LightCtx, pdf: f32) {
        if let Prev::Vertex { ctx: c, pdf: p } = self {
            *c = *ctx;
            *p = pdf;
        } else {
            *self = Prev::Vertex { ctx: *ctx, pdf };
        }
    }
}

/// A path's throughput and depth bookkeeping, shared by every integrator.
#[derive(Clone, Copy, Debug)]
pub struct Walk {
    pub beta: Vec3,
    /// Segments so far, including the one being traced (the camera ray is 1).
    pub depth: u32,
    /// Consecutive smooth-pane crossings.
    crossings: u32,
}

impl Walk {
    pub fn new(depth: u32) -> Self {
        Walk {
            beta: Vec3::ONE,
            depth,
            crossings: 0,
        }
    }

    /// Account for a sampled bounce: throughput, depth (a delta pane crossing is not a
    /// bounce), then Russian roulette from `rr_depth` with the uniform number `u_rr`.
    /// False when the path ends here.
    #[inline]
    pub fn advance(&mut self, bs: &BsdfSample, u_rr: f32, rr_depth: u32) -> bool {
        self.beta *= bs.weight;
        if crosses_pane(bs) {
            self.crossings += 1;
            if self.crossings > MAX_PANE_CROSSINGS {
                return false;
            }
        } else {
            self.crossings = 0;
            self.depth += 1;
        }
        if self.depth >= rr_depth {
            let q = self.beta.max_element().min(0.95);
            if !(u_rr < q) {
                return false;
            }
            self.beta /= q;
        }
        self.beta.is_finite() && self.beta != Vec3::ZERO
    }
}

/// Is this sample the straight-through transmission of a smooth pane?
#[inline]
pub fn crosses_pane(bs: &BsdfSample) -> bool {
    bs.delta && bs.lobe == Lobe::Transmission
}

/// The random numbers of next-event estimation at one vertex: (`u_sel`, `u`) for the first
/// light group's sample, drawn before the BSDF sample's, and for any further group, drawn
/// after it (so that a scene with one group draws what it always did).
type LightUniforms = (f32, glam::Vec2);

/// Next-event estimation at `sh`, one light sample per light group of the scene
/// (`nee::light_requests`), each shadow ray traced at once. `add` receives, per sample that
/// arrives, the kernels at the light direction and the factor that multiplies them
/// (radiance x transmittance x MIS weight x cos / pdf).
fn direct(
    world: &World,
    sh: &Shading,
    first: LightUniforms,
    sampler: &mut Sampler,
    mut add: impl FnMut(&Kernels, Vec3),
) {
    let later = |_| (sampler.next_1d(), sampler.next_2d());
    light_requests(world, sh, first, later, |light, k| {
        if let Some(c) = light.arrive(world) {
            add(&k, c);
        }
    });
}

/// Emission found by a ray from `prev`, MIS-weighted.
#[inline]
pub fn emission_weight(world: &World, sh: &Shading, prev: Prev) -> f32 {
    match prev {
        Prev::Camera | Prev::Delta => 1.0,
        Prev::Vertex { ctx, pdf } => {
            power_heuristic(pdf, world.lights.pdf_triangle(sh.hit.prim, &ctx, sh.hit.p))
        }
    }
}

/// Radiance arriving along `ray` (segment number `depth`), estimated by a path.
pub fn radiance(
    world: &World,
    s: &PathSettings,
    mut ray: Ray,
    mut skip: u32,
    depth: u32,
    mut prev: Prev,
    sampler: &mut Sampler,
) -> Vec3 {
    let mut l = Vec3::ZERO;
    let mut walk = Walk::new(depth);
    loop {
        let beta = walk.beta;
        let Some(hit) = world.intersect_surface(&ray, skip) else {
            l += beta
                * match prev {
                    Prev::Camera | Prev::Delta => world.lights.escaped_radiance(ray.dir),
                    Prev::Vertex { ctx, pdf } => world
                        .lights
                        .escaped_radiance_mis(ray.dir, Some((&ctx, pdf))),
                };
            break;
        };
        let wo = -ray.dir;
        let sh = Shading::new(world, &hit, wo);
        if sh.le != Vec3::ZERO {
            l += beta * sh.le * emission_weight(world, &sh, prev);
        }
        // At the depth limit only a pane crossing (not a bounce) may continue the path.
        let at_limit = walk.depth >= s.max_depth;
        if sh.absorbing || (at_limit && !sh.can_cross()) {
            break;
        }
        // Light sampling: the first group's numbers, the BSDF sample's, the other groups'.
        let first = (!at_limit).then(|| (sampler.next_1d(), sampler.next_2d()));
        let u_lobe = sampler.next_1d();
        let u = sampler.next_2d();
        let u_rr = sampler.next_1d();
        if let Some(first) = first {
            direct(world, &sh, first, sampler, |k, c| {
                l += beta * sh.bsdf.combine(k) * c;
            });
        }
        // BSDF sampling.
        let Some((wi, bs)) = sh.sample(u_lobe, u) else {
            break;
        };
        if at_limit && !crosses_pane(&bs) {
            break;
        }
        prev.after_bounce(&bs, sh.light_ctx());
        if !walk.advance(&bs, u_rr, s.rr_depth) {
            break;
        }
        ray = Ray::new(sh.spawn(wi), wi, f32::INFINITY);
        skip = hit.prim;
    }
    l
}

/// The first-hit buffers of a camera ray that hit `hit` (before any light arrives): the
/// geometry, the material's parameters and its emission.
pub fn first_hit_x(sh: &Shading, hit: &SurfaceHit, ray: &Ray, to_camera: &glam::Mat3) -> XSample {
    let p = &sh.bsdf.params;
    XSample {
        n_cam: *to_camera * sh.frame.n,
        n_world: sh.frame.n,
        depth: hit.t * ray.dir.dot(to_camera.row(2) * -1.0),
        dist: hit.t,
        albedo: p.albedo,
        roughness: p.roughness,
        metallic: p.metallic,
        transparency: p.transparency,
        ior: p.ior,
        // The effective specular weight lerp(k_s, 1, m) that multiplies F0 S1 + S2 (what the
        // identity needs; equal to k_s for dielectrics, 1 for metals).
        ks: sh.bsdf.lobe_weights().specular,
        ksm: p.specular,
        le: sh.le,
        ..XSample::default()
    }
}

/// One camera sample: the beauty estimate and, when `want_x`, its first-hit buffers, from
/// the same paths. The beauty is the sum of the sample's layers `Le + Ld + Ls + Lt`, and the
/// layers are the lobe terms of the light buffers (`LobeWeights::split`), so both
/// `beauty = Lem + Ld + Ls + Lt` and the identity
/// `beauty = Le + (1-T)(1-M) A E + ks (F0 S1 + S2) + T (1-F0) Q` hold per sample.
/// `b_sampler` drives the extra paths of the buffers: B, then Lm.
pub fn camera_sample(
    world: &World,
    s: &PathSettings,
    ray: Ray,
    to_camera: &glam::Mat3,
    want_x: bool,
    sampler: &mut Sampler,
    b_sampler: &mut Sampler,
) -> SampleRecord {
    let Some(hit) = world.intersect_surface(&ray, u32::MAX) else {
        return SampleRecord::miss(world.lights.escaped_radiance(ray.dir));
    };
    let wo = -ray.dir;
    let floor = if want_x { s.lobe_floor } else { 0.0 };
    let sh = Shading::with_lobe_floor(world, &hit, wo, floor);
    let p = sh.bsdf.params;
    if s.camera_skips_transparent && p.transparency > 0.0 {
        let behind = Ray::new(hit.spawn(ray.dir), ray.dir, f32::INFINITY);
        let beauty = radiance(world, s, behind, hit.prim, 1, Prev::Camera, b_sampler);
        return SampleRecord::miss(beauty);
    }
    let mut x = first_hit_x(&sh, &hit, &ray, to_camera);
    // With max depth 1 the camera still sees through panes (a crossing is not a bounce).
    let at_limit = s.max_depth <= 1;
    if !sh.absorbing && !(at_limit && !sh.can_cross()) {
        let (mut e, mut s1, mut s2, mut q) = (Vec3::ZERO, Vec3::ZERO, Vec3::ZERO, Vec3::ZERO);
        let mut add = |k: &Kernels, c: Vec3| {
            e += k.diffuse * c;
            s1 += k.s1 * c;
            s2 += k.s2 * c;
            q += k.q * c;
        };
        let first = (!at_limit).then(|| (sampler.next_1d(), sampler.next_2d()));
        let u_lobe = sampler.next_1d();
        let u = sampler.next_2d();
        sampler.next_1d();
        if let Some(first) = first {
            direct(world, &sh, first, sampler, &mut add);
        }
        let sampled = sh
            .sample(u_lobe, u)
            .filter(|(_, bs)| !at_limit || crosses_pane(bs));
        if let Some((wi, bs)) = sampled {
            let (depth, prev) = Prev::after_first_hit(&bs, sh.light_ctx());
            let next = Ray::new(sh.spawn(wi), wi, f32::INFINITY);
            let li = radiance(world, s, next, hit.prim, depth, prev, sampler);
            add(&bs.kernel_weights, li);
        }
        (x.e, x.s1, x.s2, x.q) = (e, s1, s2, q);
        if want_x && p.transparency > 0.0 {
            let behind = Ray::new(hit.spawn(ray.dir), ray.dir, f32::INFINITY);
            x.b = radiance(world, s, behind, hit.prim, 1, Prev::Camera, b_sampler);
        }
        if want_x && s.mirror && !at_limit {
            x.lm = mirror_radiance(world, s, &sh, wo, b_sampler);
        }
    }
    [x.ld, x.ls, x.lt] = sh.bsdf.lobe_weights().split(x.e, x.s1, x.s2, x.q);
    let beauty = x.le + x.ld + x.ls + x.lt;
    SampleRecord {
        beauty,
        hit: true,
        miss_le: Vec3::ZERO,
        x,
    }
}

/// `Lm`: radiance arriving at the shading point along the mirror direction of `wo` about the
/// shading normal, traced like the path a smooth mirror there would continue (segment 2,
/// lights found with weight 1). Zero where that direction falls below the geometric surface
/// (a tilted shading normal), where the shading policy gives it no contribution.
fn mirror_radiance(
    world: &World,
    s: &PathSettings,
    sh: &Shading,
    wo: Vec3,
    sampler: &mut Sampler,
) -> Vec3 {
    let n = sh.frame.n;
    let wr = (2.0 * wo.dot(n) * n - wo).normalize();
    if !(wr.dot(sh.ng) > 0.0) {
        return Vec3::ZERO;
    }
    let ray = Ray::new(sh.spawn(wr), wr, f32::INFINITY);
    radiance(world, s, ray, sh.hit.prim, 2, Prev::Delta, sampler)
}
