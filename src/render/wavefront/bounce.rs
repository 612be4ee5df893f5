//! The shade stage: for every live path, what the scalar tracer's `radiance` loop does
//! between two closest-hit queries (emission found, with its MIS weight; the light sample,
//! queued as a shadow request; the BSDF sample, the MIS state, Russian roulette and the next
//! ray), and the first half of next-event estimation that it shares with the camera stage.

use super::batch::{Batch, LightRay, ShadowReq, Target};
use super::uniforms;
use crate::accel::Ray;
use crate::bsdf::Kernels;
use crate::math::sampler::Sampler;
use crate::render::lights::LightGroup;
use crate::render::path::{Prev, crosses_pane, emission_weight};
use crate::render::surface::{Shading, offset_origin};
use crate::render::world::World;
use glam::{Vec2, Vec3};

/// A light sample of `group` for next-event estimation at `sh` and the kernels at its
/// direction, up to the shadow ray (`None` where the scalar tracer's `light_sample` ends
/// before it), from the three numbers it draws: `u_sel`, then `u`.
pub fn light_request(
    world: &World,
    sh: &Shading,
    wo: Vec3,
    group: LightGroup,
    u_sel: f32,
    u: Vec2,
) -> Option<(LightRay, Kernels)> {
    let ls = world.lights.sample(&sh.light_ctx(), group, u_sel, u)?;
    let k = sh.eval_kernels(wo, ls.wi);
    if k == Kernels::default() {
        return None;
    }
    let origin = sh.spawn(ls.wi);
    let (value, dist, light_prim) = match ls.point {
        Some(lp) => {
            let le = world.emission_toward(lp.prim, lp.b, -ls.wi);
            if le == Vec3::ZERO {
                return None;
            }
            let target = offset_origin(lp.p, lp.n, -ls.wi);
            (le, (target - origin).length(), lp.prim)
        }
        None => (ls.value, ls.dist, u32::MAX),
    };
    let light = LightRay {
        origin,
        dir: ls.wi,
        dist,
        skip_from: sh.hit.prim,
        skip_to: light_prim,
        value,
        light_pdf: ls.pdf,
        bsdf_pdf: if ls.delta { 0.0 } else { sh.pdf(wo, ls.wi) },
        delta: ls.delta,
        abs_cos: sh.abs_cos(ls.wi),
    };
    Some((light, k))
}

/// The light requests of next-event estimation at `sh`, one per light group of the scene,
/// as the scalar tracer's `direct` makes them: the first group from `first` (numbers drawn
/// before the BSDF sample's), the others from `sampler` (after them). `push` receives each
/// request that gets as far as a shadow ray.
pub fn light_requests(
    world: &World,
    sh: &Shading,
    wo: Vec3,
    first: (f32, Vec2),
    sampler: &mut Sampler,
    mut push: impl FnMut(LightRay, Kernels),
) {
    for (gi, &group) in world.lights.groups().iter().enumerate() {
        let (u_sel, u) = if gi == 0 {
            first
        } else {
            (sampler.next_1d(), sampler.next_2d())
        };
        if let Some((light, k)) = light_request(world, sh, wo, group, u_sel, u) {
            push(light, k);
        }
    }
}

/// One bounce of every live path whose ray has been extended.
pub fn shade(b: &mut Batch) {
    let (world, s) = (b.world, b.ps);
    let samplers = b.paths.iter().map(|p| &p.sampler);
    uniforms::bounce_numbers(
        b.settings.sampler,
        samplers,
        b.isa,
        &mut b.lanes,
        &mut b.numbers,
    );
    let lanes = b.paths.iter_mut().zip(&b.hits).zip(&b.numbers);
    for (i, ((path, hit), u)) in lanes.enumerate() {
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
            path.alive = false;
            continue;
        };
        let wo = -path.ray.dir;
        let sh = Shading::new(world, hit, wo);
        if sh.le != Vec3::ZERO {
            path.l += beta * sh.le * emission_weight(world, &sh, path.prev);
        }
        // At the depth limit only a pane crossing (not a bounce) may continue the path.
        let at_limit = path.walk.depth >= s.max_depth;
        if sh.absorbing || (at_limit && !sh.can_cross(wo)) {
            path.alive = false;
            continue;
        }
        // Light sampling: the first group's numbers at dimensions d..d+3, the BSDF sample's
        // at the next four, any other group's after them; the shadow rays go into the
        // stage's batch.
        let (first, u_bsdf) = if !at_limit {
            path.sampler.skip(3);
            let first = (u[0], Vec2::new(u[1], u[2]));
            (Some(first), [u[3], u[4], u[5], u[6]])
        } else {
            (None, [u[0], u[1], u[2], u[3]])
        };
        path.sampler.skip(4);
        if let Some(first) = first {
            let shadows = &mut b.shadows;
            light_requests(world, &sh, wo, first, &mut path.sampler, |light, k| {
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
        let Some((wi, bs)) = sh.sample(wo, u_lobe, u) else {
            path.alive = false;
            continue;
        };
        if at_limit && !crosses_pane(&bs) {
            path.alive = false;
            continue;
        }
        // MIS state: panes multiply the density of the last non-delta vertex.
        path.prev = match (crosses_pane(&bs), path.prev) {
            (true, Prev::Vertex { ctx, pdf }) => Prev::Vertex {
                ctx,
                pdf: pdf * bs.pdf,
            },
            (true, other) => other,
            (false, _) if bs.delta => Prev::Delta,
            (false, _) => Prev::Vertex {
                ctx: sh.light_ctx(),
                pdf: bs.pdf,
            },
        };
        if !path.walk.advance(&bs, u_rr, s.rr_depth) {
            path.alive = false;
            continue;
        }
        path.ray = Ray::new(sh.spawn(wi), wi, f32::INFINITY);
        path.skip = hit.prim;
    }
}
