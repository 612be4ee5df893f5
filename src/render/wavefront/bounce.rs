//! The shade stage: for every live path, what the scalar tracer's `radiance` loop does
//! between two closest-hit queries (emission found, with its MIS weight; the light sample,
//! queued as a shadow request; the BSDF sample, the MIS state, Russian roulette and the next
//! ray), and the first half of next-event estimation that it shares with the camera stage.

use super::batch::{Batch, ShadowReq, Target};
use super::uniforms;
use crate::accel::Ray;
use crate::render::nee::light_requests;
use crate::render::path::{Prev, crosses_pane, emission_weight};
use crate::render::surface::Shading;
use glam::{Vec2, Vec3};

/// One bounce of every live path whose ray has been extended.
pub fn shade(b: &mut Batch) {
    let (world, s) = (b.world, b.ps);
    let samplers = b.paths.iter().map(|p| &p.sampler);
    let later = uniforms::later_groups(world);
    uniforms::bounce_numbers(b.settings.sampler, samplers, b.isa, &mut b.lanes, later);
    let numbers = b.lanes.numbers();
    let env = b.world.lights.environment_group();
    let (hits, dead) = (&b.hits, &mut b.dead);
    let n = b.paths.len().min(hits.len());
    for (i, hit) in hits.iter().enumerate().take(n) {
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
            dead.push(i as u32);
            continue;
        };
        let wo = -path.ray.dir;
        let sh = Shading::new(world, hit, wo);
        if sh.le != Vec3::ZERO {
            path.l += beta * sh.le * emission_weight(world, &sh, path.prev);
        }
        // At the depth limit only a pane crossing (not a bounce) may continue the path.
        let at_limit = path.walk.depth >= s.max_depth;
        if sh.absorbing || (at_limit && !sh.can_cross()) {
            dead.push(i as u32);
            continue;
        }
        // Light sampling: the first group's numbers at dimensions d..d+3, the BSDF sample's
        // at the next four, any other group's after them (all in the stage's lanes); the
        // shadow rays go into the stage's batch.
        let (first, u_bsdf) = if !at_limit {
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
        // BSDF sampling.
        let (u_lobe, u, u_rr) = (u_bsdf[0], Vec2::new(u_bsdf[1], u_bsdf[2]), u_bsdf[3]);
        let Some((wi, bs)) = sh.sample(u_lobe, u) else {
            dead.push(i as u32);
            continue;
        };
        if at_limit && !crosses_pane(&bs) {
            dead.push(i as u32);
            continue;
        }
        path.prev.after_bounce(&bs, sh.light_ctx());
        if !path.walk.advance(&bs, u_rr, s.rr_depth) {
            dead.push(i as u32);
            continue;
        }
        path.ray = Ray::new(sh.spawn(wi), wi, f32::INFINITY);
        path.skip = hit.prim;
    }
}
