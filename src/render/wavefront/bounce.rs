//! The shade stage: for every live path, what the scalar tracer's `radiance` loop does
//! between two closest-hit queries (emission found, with its MIS weight; the light sample,
//! queued as a shadow request; the BSDF sample, the MIS state, Russian roulette and the next
//! ray), and the first half of next-event estimation that it shares with the camera stage.

use super::batch::{Batch, LightRay, ShadowReq, Target};
use crate::accel::Ray;
use crate::bsdf::Kernels;
use crate::math::sampler::Sampler;
use crate::render::path::{Prev, crosses_pane, emission_weight};
use crate::render::surface::{Shading, offset_origin};
use crate::render::world::World;
use glam::Vec3;

/// The light sample of next-event estimation at `sh` and the kernels at its direction, up
/// to the shadow ray (`None` where the scalar tracer's `direct` ends before it). Consumes the
/// same three dimensions.
pub fn light_request(
    world: &World,
    sh: &Shading,
    wo: Vec3,
    sampler: &mut Sampler,
) -> Option<(LightRay, Kernels)> {
    let u_sel = sampler.next_1d();
    let u = sampler.next_2d();
    let ls = world.lights.sample(sh.hit.p, u_sel, u)?;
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

/// One bounce of every live path whose ray has been extended.
pub fn shade(b: &mut Batch) {
    let (world, s) = (b.world, b.ps);
    for (i, (path, hit)) in b.paths.iter_mut().zip(&b.hits).enumerate() {
        let beta = path.walk.beta;
        let Some(hit) = hit else {
            let ray = &path.ray;
            path.l += beta
                * match path.prev {
                    Prev::Camera | Prev::Delta => world.lights.escaped_radiance(ray.dir),
                    Prev::Vertex { pdf, .. } => {
                        world.lights.escaped_radiance_mis(ray.dir, Some(pdf))
                    }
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
        // Light sampling: the shadow ray goes into the stage's batch.
        if !at_limit {
            if let Some((light, k)) = light_request(world, &sh, wo, &mut path.sampler) {
                let bf = beta * sh.bsdf.combine(&k);
                let target = Target::Path {
                    index: i as u32,
                    bf,
                };
                b.shadows.push(ShadowReq { target, light });
            }
        }
        // BSDF sampling.
        let sampler = &mut path.sampler;
        let u_lobe = sampler.next_1d();
        let u = sampler.next_2d();
        let u_rr = sampler.next_1d();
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
            (true, Prev::Vertex { p, pdf }) => Prev::Vertex {
                p,
                pdf: pdf * bs.pdf,
            },
            (true, other) => other,
            (false, _) if bs.delta => Prev::Delta,
            (false, _) => Prev::Vertex {
                p: hit.p,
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
