//! The naive integrator: BSDF sampling only, no light sampling, no MIS. Slow and simple,
//! kept forever as a cross-check of the path tracer (it must agree in expectation wherever
//! it can find the light at all: it cannot find point, spot or directional lights).

use crate::accel::Ray;
use crate::math::sampler::Sampler;
use crate::render::path::{PathSettings, Walk};
use crate::render::surface::Shading;
use crate::render::world::World;
use glam::Vec3;

/// Radiance along a camera ray.
pub fn radiance(world: &World, s: &PathSettings, mut ray: Ray, sampler: &mut Sampler) -> Vec3 {
    let mut l = Vec3::ZERO;
    let mut walk = Walk::new(1);
    let mut skip = u32::MAX;
    loop {
        let beta = walk.beta;
        let Some(hit) = world.intersect_surface(&ray, skip) else {
            l += beta * world.lights.escaped_radiance(ray.dir);
            break;
        };
        let wo = -ray.dir;
        let sh = Shading::new(world, &hit, wo);
        l += beta * sh.le;
        // At the depth limit only a pane crossing (not a bounce) may continue the path.
        let at_limit = walk.depth >= s.max_depth;
        if sh.absorbing || (at_limit && !sh.can_cross()) {
            break;
        }
        let u_lobe = sampler.next_1d();
        let u = sampler.next_2d();
        let u_rr = sampler.next_1d();
        let Some((wi, bs)) = sh.sample(u_lobe, u) else {
            break;
        };
        if at_limit && !crate::render::path::crosses_pane(&bs) {
            break;
        }
        if !walk.advance(&bs, u_rr, s.rr_depth) {
            break;
        }
        ray = Ray::new(sh.spawn(wi), wi, f32::INFINITY);
        skip = hit.prim;
    }
    l
}
