//! Shadow rays. A smooth thin transmissive surface does not bend light, so a shadow ray may
//! pass through it, picking up `t (1 - F(|cos|))` per crossing; it also accumulates the
//! pane's transmission-lobe probability, which the MIS rule through panes needs. Anything
//! else blocks. Alpha cut-outs are applied by the intersection itself.

use crate::accel::Ray;
use crate::render::surface::{Shading, offset_origin};
use crate::render::world::World;
use glam::Vec3;

/// At most this many consecutive pane crossings (parallel panes), then the path ends.
pub const MAX_PANE_CROSSINGS: u32 = 16;

/// What arrives through the panes along a shadow segment.
#[derive(Clone, Copy, Debug)]
pub struct Transmittance {
    pub value: Vec3,
    /// Product of the crossed panes' transmission-lobe selection probabilities.
    pub lobe_prob: f32,
}

/// Transmittance from `origin` (already offset) along unit `dir` for a distance `dist`
/// (infinite for distant lights), ignoring primitives `skip_from` and `skip_to`.
/// `None` when something opaque is in the way.
///
/// Inlined into the callers (`LightRay::arrive`): no call per shadow ray (a small scene's
/// any-hit test is only a few hundred instructions), and where no pane can be crossed the
/// caller sees the constant transmittance. The pane loop (`through_panes`) is left to the
/// compiler: kept out of line, it cost the scenes with panes more than it saved.
#[inline(always)]
pub fn transmittance(
    world: &World,
    origin: Vec3,
    dir: Vec3,
    dist: f32,
    skip_from: u32,
    skip_to: u32,
) -> Option<Transmittance> {
    if !world.any_transmit {
        let ray = Ray::new(origin, dir, dist);
        let blocked = world.accel.occluded(&ray, |prim, b1, b2| {
            prim != skip_from && prim != skip_to && world.accepts(&ray, prim, b1, b2)
        });
        return (!blocked).then_some(Transmittance {
            value: Vec3::ONE,
            lobe_prob: 1.0,
        });
    }
    through_panes(world, origin, dir, dist, skip_from, skip_to)
}

/// [`transmittance`] in a scene with panes: closest hits, one pane after another.
#[inline]
fn through_panes(
    world: &World,
    origin: Vec3,
    dir: Vec3,
    dist: f32,
    skip_from: u32,
    skip_to: u32,
) -> Option<Transmittance> {
    let mut value = Vec3::ONE;
    let mut lobe_prob = 1.0;
    let mut o = origin;
    let target = origin + dir * dist;
    let mut remaining = dist;
    let mut skip = skip_from;
    for _ in 0..=MAX_PANE_CROSSINGS {
        let ray = Ray::new(o, dir, remaining);
        let Some(h) = world.accel.intersect(&ray, |prim, b1, b2| {
            prim != skip && prim != skip_to && world.accepts(&ray, prim, b1, b2)
        }) else {
            return Some(Transmittance { value, lobe_prob });
        };
        if !world.may_transmit[world.prim_material[h.prim as usize] as usize] {
            return None;
        }
        let hit = crate::render::surface::SurfaceHit::new(world, &ray, &h);
        let sh = Shading::new(world, &hit, -dir);
        if sh.absorbing {
            return None;
        }
        let cos = sh.abs_cos(dir);
        let t = sh.bsdf.smooth_transmittance(cos)?;
        value *= t;
        lobe_prob *= sh.bsdf.transmission_probability(sh.frame.to_local(-dir));
        if value.max_element() <= 0.0 {
            return None;
        }
        o = offset_origin(hit.p, hit.ng, dir);
        if dist.is_finite() {
            remaining = (target - o).dot(dir);
            if remaining <= 0.0 {
                return Some(Transmittance { value, lobe_prob });
            }
        }
        skip = h.prim;
    }
    None
}
