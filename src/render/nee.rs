//! Next-event estimation, shared by the scalar tracer (`path`) and the wavefront
//! (`wavefront`): a light sample per light group becomes a [`LightRay`] (the shadow segment
//! and everything its contribution needs), and [`LightRay::arrive`] traces it and weights
//! what arrives. The scalar tracer arrives at once; the wavefront queues the rays and
//! arrives them as a batch, with the same floating-point operations, so the two give the
//! same bits.

use crate::bsdf::Kernels;
use crate::render::lights::{LightGroup, power_heuristic};
use crate::render::shadow::{Segment, transmittance};
use crate::render::surface::{Shading, offset_origin};
use crate::render::world::World;
use glam::{Vec2, Vec3};

/// A light sample with its shadow segment: next-event estimation up to the transmittance.
#[derive(Clone, Copy, Debug)]
pub struct LightRay {
    pub segment: Segment,
    /// Unoccluded radiance arriving (or intensity / d² and irradiance for delta lights).
    pub value: Vec3,
    pub light_pdf: f32,
    /// The BSDF's density for the light direction (MIS), unused for delta lights.
    pub bsdf_pdf: f32,
    pub delta: bool,
    pub abs_cos: f32,
}

impl LightRay {
    /// Trace the shadow segment: the factor that multiplies the kernels at the light
    /// direction (radiance x transmittance x MIS weight x cos / pdf), `None` when nothing
    /// arrives or the value is not finite.
    #[inline]
    pub fn arrive(&self, world: &World) -> Option<Vec3> {
        let tr = transmittance(world, &self.segment)?;
        let w = if self.delta {
            1.0
        } else {
            power_heuristic(self.light_pdf, self.bsdf_pdf * tr.lobe_prob)
        };
        let c = self.value * tr.value * (w * self.abs_cos / self.light_pdf);
        c.is_finite().then_some(c)
    }
}

/// A light sample of `group` for next-event estimation at `sh` and the kernels at its
/// direction, up to the shadow ray (`None` where nothing can arrive), from the three numbers
/// it draws: `u_sel`, then `u`. Inlined into each tracer's loop (through
/// [`light_requests`]): its result, returned through memory, was read back with other widths
/// than it was written, a store-forwarding stall per light sample (perf).
#[inline(always)]
pub fn light_request(
    world: &World,
    sh: &Shading,
    group: LightGroup,
    u_sel: f32,
    u: Vec2,
) -> Option<(LightRay, Kernels)> {
    let ctx = sh.light_ctx();
    let (i, prob) = world.lights.select(ctx, group, u_sel)?;
    // An emissive triangle, the most common light, in registers (see `TriangleLight::sample`):
    // its point, its emission toward the receiver and the segment to the point. Every other
    // light below.
    if let Some(t) = world.lights.triangle(i) {
        let s = t.sample(ctx.p, u)?;
        let light_pdf = s.pdf * prob;
        if !(light_pdf > 0.0) {
            return None;
        }
        let (k, bsdf_pdf) = sh.eval_with_pdf(s.wi);
        if k == Kernels::default() {
            return None;
        }
        let origin = sh.spawn(s.wi);
        let value = world.light_emission_toward(t, s.b, -s.wi);
        if value == Vec3::ZERO {
            return None;
        }
        let target = offset_origin(s.p, t.n, -s.wi);
        let light = LightRay {
            segment: Segment {
                origin,
                dir: s.wi,
                dist: (target - origin).length(),
                skip_from: sh.hit.prim,
                skip_to: t.prim,
            },
            value,
            light_pdf,
            bsdf_pdf,
            delta: false,
            abs_cos: sh.abs_cos(s.wi),
        };
        return Some((light, k));
    }
    let ls = world.lights.sample_chosen(i, prob, ctx, u)?;
    let (k, bsdf_pdf) = if ls.delta {
        (sh.eval_kernels(ls.wi), 0.0)
    } else {
        sh.eval_with_pdf(ls.wi)
    };
    if k == Kernels::default() {
        return None;
    }
    let origin = sh.spawn(ls.wi);
    // Lights without a sampled point (the triangles, the only ones with one, took the path
    // above).
    debug_assert!(ls.point.is_none());
    let light = LightRay {
        segment: Segment {
            origin,
            dir: ls.wi,
            dist: ls.dist,
            skip_from: sh.hit.prim,
            skip_to: u32::MAX,
        },
        value: ls.value,
        light_pdf: ls.pdf,
        bsdf_pdf,
        delta: ls.delta,
        abs_cos: sh.abs_cos(ls.wi),
    };
    Some((light, k))
}

/// The light requests of next-event estimation at `sh`, one per light group of the scene
/// (`lights::LightGroup`): the first group from `first` (numbers drawn before the BSDF
/// sample's), each other from `later(g)` (group `g`'s three numbers, 1-D then 2-D, drawn after
/// the BSDF sample's, used or not, so the stream stays aligned; a scene with one group draws
/// what it always did). `push` receives each request that gets as far as a shadow ray.
pub fn light_requests(
    world: &World,
    sh: &Shading,
    first: (f32, Vec2),
    mut later: impl FnMut(usize) -> (f32, Vec2),
    mut push: impl FnMut(LightRay, Kernels),
) {
    for (gi, &group) in world.lights.groups().iter().enumerate() {
        let (u_sel, u) = if gi == 0 { first } else { later(gi) };
        if let Some((light, k)) = light_request(world, sh, group, u_sel, u) {
            push(light, k);
        }
    }
}
