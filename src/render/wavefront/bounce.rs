//! The shade stage: for every live path, what the scalar tracer's `radiance` loop does
//! between two closest-hit queries (emission found, with its MIS weight; the light sample,
//! queued as a shadow request; the BSDF sample, the MIS state, Russian roulette and the next
//! ray), and the first half of next-event estimation that it shares with the camera stage.

use super::batch::{Batch, PathState, ShadowReq, Target};
use super::scatter::Scatter8;
use super::uniforms;
use crate::accel::Ray;
use crate::bsdf::BsdfSample;
use crate::math::simd::Isa;
use crate::render::lights::LightCtx;
use crate::render::nee::light_requests;
use crate::render::path::{Prev, crosses_pane, emission_weight};
use crate::render::surface::{Shading, SurfaceHit};
use glam::{Vec2, Vec3};

/// One bounce of every live path whose ray has been extended, eight paths at a time: each
/// path is shaded on its own up to its BSDF sample, the eight samples are drawn together
/// ([`Scatter8`], where AVX2 runs; elsewhere each path draws its own at once), and each path
/// then takes its sample ([`take_sample`]).
pub fn shade(b: &mut Batch) {
    let (world, s) = (b.world, b.ps);
    let samplers = b.paths.iter().map(|p| &p.sampler);
    let later = uniforms::later_groups(world);
    uniforms::bounce_numbers(b.settings.sampler, samplers, b.isa, &mut b.lanes, later);
    let numbers = b.lanes.numbers();
    let env = b.world.lights.environment_group();
    let (hits, dead) = (&b.hits, &mut b.dead);
    let n = b.paths.len().min(hits.len());
    let mut lanes = Scatter8::default();
    // The lanes where AVX2 runs them; elsewhere each path takes its own sample at once (the
    // portable lanes are slower than one path at a time: benches/bsdf_lanes.rs, and +6.8 %
    // render time on the Cornell box). The same bits either way.
    let simd = b.isa == Isa::Avx2;
    // Per lane of a group: the light-selection context and the number of Russian roulette.
    let mut ctx = [LightCtx::default(); 8];
    let mut u_rr = [0.0f32; 8];
    for c0 in (0..n).step_by(8) {
        let c1 = (c0 + 8).min(n);
        // Lanes whose path ends in this stage, lanes with a BSDF sample to draw, and those
        // of them at the depth limit.
        let (mut ended, mut scatter, mut at_limit) = (0u32, 0u32, 0u32);
        for (i, hit) in hits.iter().enumerate().take(c1).skip(c0) {
            let l = i - c0;
            let u = |c: usize| numbers.at(i, c);
            super::pipeline::texels_ahead(world, hits, i);
            super::pipeline::environment_ahead(env, n, i, |j, g| {
                uniforms::group_numbers(|c| numbers.at(j, c), g).1
            });
            let path = &mut b.paths[i];
            let beta = path.walk.beta;
            let Some(hit) = hit else {
                let ray = &path.ray;
                path.l += beta
                    * match path.prev {
                        Prev::Camera | Prev::Delta => world.lights.escaped_radiance(ray.dir),
                        Prev::Vertex { ctx, pdf } => world
                            .lights
                            .escaped_radiance_mis(ray.dir, Some((&ctx, pdf))),
                    };
                ended |= 1 << l;
                continue;
            };
            let wo = -path.ray.dir;
            let sh = Shading::new(world, hit, wo);
            if sh.le != Vec3::ZERO {
                path.l += beta * sh.le * emission_weight(world, &sh, path.prev);
            }
            // At the depth limit only a pane crossing (not a bounce) may continue the path.
            let limit = path.walk.depth >= s.max_depth;
            if sh.absorbing || (limit && !sh.can_cross()) {
                ended |= 1 << l;
                continue;
            }
            // Light sampling: the first group's numbers at dimensions d..d+3, the BSDF
            // sample's at the next four, any other group's after them (all in the stage's
            // lanes); the shadow rays go into the stage's batch.
            let (first, u_bsdf) = if !limit {
                path.sampler.skip(3);
                let first = uniforms::group_numbers(u, 0);
                (Some(first), [u(3), u(4), u(5), u(6)])
            } else {
                (None, [u(0), u(1), u(2), u(3)])
            };
            path.sampler.skip(4);
            if let Some(first) = first {
                let shadows = &mut b.shadows;
                path.sampler.skip((uniforms::LATER_GROUP * later) as u32);
                let later = |g| uniforms::group_numbers(u, g);
                light_requests(world, &sh, first, later, |light, k| {
                    let bf = beta * sh.bsdf.combine(&k);
                    let target = Target::Path {
                        index: i as u32,
                        bf,
                    };
                    shadows.push(ShadowReq { target, light });
                });
            }
            // The BSDF sample: drawn below with the group's others in the lanes, or here.
            let (u_lobe, u2) = (u_bsdf[0], Vec2::new(u_bsdf[1], u_bsdf[2]));
            if !simd {
                let taken = take_sample(
                    path,
                    hit,
                    sh.sample(u_lobe, u2),
                    limit,
                    sh.light_ctx(),
                    u_bsdf[3],
                    s.rr_depth,
                );
                ended |= (!taken as u32) << l;
                continue;
            }
            lanes.put(l, &sh, u_lobe, u2);
            ctx[l] = *sh.light_ctx();
            u_rr[l] = u_bsdf[3];
            at_limit |= (limit as u32) << l;
            scatter |= 1 << l;
        }
        if scatter != 0 {
            let drawn = lanes.sample(b.isa);
            let mut m = scatter;
            while m != 0 {
                let l = m.trailing_zeros() as usize;
                m &= m - 1;
                let i = c0 + l;
                let Some(hit) = &hits[i] else { unreachable!() };
                let limit = at_limit >> l & 1 != 0;
                let taken = take_sample(
                    &mut b.paths[i],
                    hit,
                    drawn.get(l),
                    limit,
                    &ctx[l],
                    u_rr[l],
                    s.rr_depth,
                );
                ended |= (!taken as u32) << l;
            }
        }
        while ended != 0 {
            dead.push((c0 + ended.trailing_zeros() as usize) as u32);
            ended &= ended - 1;
        }
    }
}

/// A path takes its BSDF sample `sample` (world direction and sample) at `hit`, whose
/// light-selection context is `ctx`: the MIS state, Russian roulette with `u_rr` and the next
/// ray. False when the path ends here (no sample, a bounce at the depth limit `at_limit`
/// where only a pane crossing may continue, or the roulette).
#[inline(always)]
fn take_sample(
    path: &mut PathState,
    hit: &SurfaceHit,
    sample: Option<(Vec3, BsdfSample)>,
    at_limit: bool,
    ctx: &LightCtx,
    u_rr: f32,
    rr_depth: u32,
) -> bool {
    let Some((wi, bs)) = sample else {
        return false;
    };
    if at_limit && !crosses_pane(&bs) {
        return false;
    }
    path.prev.after_bounce(&bs, ctx);
    if !path.walk.advance(&bs, u_rr, rr_depth) {
        return false;
    }
    path.ray = Ray::new(hit.spawn(wi), wi, f32::INFINITY);
    path.skip = hit.prim;
    true
}
