//! The camera stage: a camera ray for every pixel of the tile, extended together, and at
//! each first hit the scalar tracer's `camera_sample` up to the point where it would trace
//! further: the intrinsic buffers of the hit, its light request, and the paths that
//! estimate the rest (main, B, Lm, or the beauty behind a skipped transparent hit).

use super::batch::{Batch, Cam, PathState, Role, ShadowReq, Target, mirror_path};
use super::{extend, uniforms};
use crate::accel::Ray;
use crate::math::sampler::Sampler;
use crate::render::B_STREAM;
use crate::render::buffers::SampleRecord;
use crate::render::nee::light_requests;
use crate::render::path::{Prev, crosses_pane, first_hit_x};
use crate::render::surface::Shading;
use glam::Vec2;

/// Start samples `s0..s0 + m` of pixels `first..first + n`: camera sample `k` is sample
/// `s0 + k % m` of pixel `first + k / m` (each pixel's samples together, in order).
pub fn first_hits(b: &mut Batch, first: u32, n: usize, s0: u32, m: u32) {
    let set = b.settings;
    let w = b.rays.width;
    let n = n * m as usize;
    let at = |k: u32| (first + k / m, s0 + k % m);
    // Camera rays, with every sample's numbers for the camera stage drawn in SIMD lanes (in
    // the batch's buffers, handed back at the end).
    let mut samplers = std::mem::take(&mut b.cam_samplers);
    let mut rays = std::mem::take(&mut b.cam_rays);
    let mut hits = std::mem::take(&mut b.hits);
    samplers.clear();
    samplers.extend((0..n as u32).map(|k| {
        let (pixel, s) = at(k);
        Sampler::with_kind(set.sampler, set.seed, pixel, s)
    }));
    let later = uniforms::later_groups(b.world);
    uniforms::camera_numbers(set.sampler, samplers.iter(), b.isa, &mut b.lanes, later);
    let numbers = b.lanes.numbers();
    let env = b.world.lights.environment_group();
    rays.clear();
    rays.extend((0..n).map(|k| {
        let (pixel, _) = at(k as u32);
        let (ox, oy) = if set.pixel_center {
            (0.5, 0.5)
        } else {
            (numbers.at(k, 0), numbers.at(k, 1))
        };
        b.rays.ray((pixel % w) as f32 + ox, (pixel / w) as f32 + oy)
    }));
    extend::trace(b.world, &rays, &mut hits);
    // First hits.
    b.cams.clear();
    let (world, ps, to_camera) = (b.world, b.ps, &b.rays.camera_from_world);
    let lanes = rays.iter().zip(&hits).zip(&samplers);
    for (k, ((&ray, hit), sampler)) in lanes.enumerate() {
        super::pipeline::texels_ahead(world, &hits, k);
        super::pipeline::environment_ahead(env, n, k, |j, g| {
            uniforms::group_numbers(|c| numbers.at(j, 2 + c), g).1
        });
        let mut sampler = sampler.clone();
        sampler.skip(2);
        // The first hit's bounce numbers (after the two of the jitter).
        let u = |c: usize| numbers.at(k, 2 + c);
        let ci = k as u32;
        let b_sampler = || {
            let (pixel, s) = at(ci);
            Sampler::with_kind(set.sampler, set.seed ^ B_STREAM, pixel, s)
        };
        // By reference: a copy of the hit was read back across two of the stores that made
        // it (a store-forwarding stall at the first use of its normal, perf).
        let Some(hit) = hit else {
            b.cams.push(Cam {
                rec: SampleRecord::miss(world.lights.escaped_radiance(ray.dir)),
                ..Cam::default()
            });
            continue;
        };
        let wo = -ray.dir;
        let floor = if set.want_x { ps.lobe_floor } else { 0.0 };
        let sh = Shading::with_lobe_floor(world, hit, wo, floor);
        let p = sh.bsdf.params;
        let behind = || Ray::new(hit.spawn(ray.dir), ray.dir, f32::INFINITY);
        if ps.camera_skips_transparent && p.transparency > 0.0 {
            b.cams.push(Cam::default());
            let path = PathState::new(
                ci,
                Role::Beauty,
                b_sampler(),
                behind(),
                hit.prim,
                1,
                Prev::Camera,
            );
            b.paths.push(path);
            continue;
        }
        let mut cam = Cam {
            rec: SampleRecord {
                hit: true,
                x: first_hit_x(&sh, hit, &ray, to_camera),
                ..SampleRecord::default()
            },
            weights: Some(*sh.bsdf.lobe_weights()),
            ..Cam::default()
        };
        // With max depth 1 the camera still sees through panes (a crossing is not a bounce).
        let at_limit = ps.max_depth <= 1;
        if !sh.absorbing && !(at_limit && !sh.can_cross()) {
            if !at_limit {
                sampler.skip(3);
            }
            let first = (!at_limit).then(|| uniforms::group_numbers(u, 0));
            let c = if at_limit { 0 } else { 3 };
            sampler.skip(4);
            if let Some(first) = first {
                let shadows = &mut b.shadows;
                sampler.skip((uniforms::LATER_GROUP * later) as u32);
                let later = |g| uniforms::group_numbers(u, g);
                light_requests(world, &sh, first, later, |light, k| {
                    let target = Target::Cam { index: ci, k };
                    shadows.push(ShadowReq { target, light });
                });
            }
            let (u_lobe, u) = (u(c), Vec2::new(u(c + 1), u(c + 2)));
            let sampled = sh
                .sample(u_lobe, u)
                .filter(|(_, bs)| !at_limit || crosses_pane(bs));
            if let Some((wi, bs)) = sampled {
                let (depth, prev) = Prev::after_first_hit(&bs, sh.light_ctx());
                let next = Ray::new(sh.spawn(wi), wi, f32::INFINITY);
                cam.main_kw = bs.kernel_weights;
                b.paths.push(PathState::new(
                    ci,
                    Role::Main,
                    sampler,
                    next,
                    hit.prim,
                    depth,
                    prev,
                ));
            }
            let with_b = set.want_x && p.transparency > 0.0;
            if with_b {
                let path = PathState::new(
                    ci,
                    Role::Background,
                    b_sampler(),
                    behind(),
                    hit.prim,
                    1,
                    Prev::Camera,
                );
                b.paths.push(path);
            }
            if set.want_x && ps.mirror && !at_limit {
                let n = sh.frame.n;
                let wr = (2.0 * wo.dot(n) * n - wo).normalize();
                if wr.dot(sh.ng) > 0.0 {
                    let mirror = (Ray::new(sh.spawn(wr), wr, f32::INFINITY), hit.prim);
                    if with_b {
                        cam.mirror = Some(mirror);
                    } else {
                        b.paths
                            .push(mirror_path(ci, b_sampler(), mirror.0, mirror.1));
                    }
                }
            }
        }
        b.cams.push(cam);
    }
    b.cam_samplers = samplers;
    b.cam_rays = rays;
    b.hits = hits;
}
