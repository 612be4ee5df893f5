//! Shadow rays. A smooth thin transmissive surface does not bend light, so a shadow ray may
//! pass through it, picking up `t (1 - F(|cos|))` per crossing; it also accumulates the
//! pane's transmission-lobe probability, which the MIS rule through panes needs. Anything
//! else blocks. Alpha cut-outs are applied by the intersection itself.

use crate::accel::Ray;
use crate::render::panes::Panes;
use crate::render::surface::Shading;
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

/// A shadow segment: from `origin` (already offset) along unit `dir` for a distance `dist`
/// (infinite for distant lights), ignoring primitives `skip_from` (the one it leaves) and
/// `skip_to` (the light's own).
#[derive(Clone, Copy, Debug)]
pub struct Segment {
    pub origin: Vec3,
    pub dir: Vec3,
    pub dist: f32,
    pub skip_from: u32,
    pub skip_to: u32,
}

impl Segment {
    /// The segment as a ray up to `tmax`.
    #[inline(always)]
    fn ray(&self, tmax: f32) -> Ray {
        Ray::new(self.origin, self.dir, tmax)
    }

    /// Does candidate `prim` of a walk along `ray` count: neither end's primitive, and kept
    /// by the alpha test?
    #[inline(always)]
    fn counts(&self, world: &World, ray: &Ray, prim: u32, b1: f32, b2: f32) -> bool {
        prim != self.skip_from && prim != self.skip_to && world.accepts(ray, prim, b1, b2)
    }
}

/// What arrives along segment `s`; `None` when something opaque is in the way.
///
/// Inlined into the callers (`LightRay::arrive`): no call per shadow ray (a small scene's
/// any-hit test is only a few hundred instructions), and where no pane can be crossed the
/// caller sees the constant transmittance. The pane loop (`through_panes`) is left to the
/// compiler: kept out of line, it cost the scenes with panes more than it saved.
#[inline(always)]
pub fn transmittance(world: &World, s: &Segment) -> Option<Transmittance> {
    let Some(panes) = &world.panes else {
        let ray = s.ray(s.dist);
        let blocked = world
            .accel
            .occluded(&ray, |prim, b1, b2| s.counts(world, &ray, prim, b1, b2));
        return (!blocked).then_some(Transmittance {
            value: Vec3::ONE,
            lobe_prob: 1.0,
        });
    };
    through_panes(world, panes, s)
}

/// [`transmittance`] in a scene with panes, exactly what [`pane_by_pane`] gives, mostly at
/// the cost of one any-hit walk. That walk goes over the whole segment, stops at the first
/// opaque triangle it meets and notes, without stopping, whether it met a pane. Most shadow
/// rays in an interior are blocked (a wall, a lamp's shade); such a ray is blocked for sure
/// when no pane lies at or before that triangle, which the panes' own small structure answers
/// (the closest hit is then opaque). Most of the rest meet no pane: transmittance one. Only a
/// ray with a pane in front (6 to 9 % of the kitchen's and living room's) goes on to the
/// closest hits, one pane after another, which give the product in order: a pane and an opaque
/// triangle in one place (a window's glass in its frame) resolve as they do for the path that
/// crosses the pane.
#[inline]
fn through_panes(world: &World, panes: &Panes, s: &Segment) -> Option<Transmittance> {
    let ray = s.ray(s.dist);
    let mut met_pane = false;
    let mut occluder = u32::MAX;
    let blocked = world.accel.occluded(&ray, |prim, b1, b2| {
        if !s.counts(world, &ray, prim, b1, b2) {
            return false;
        }
        if world.may_transmit[world.prim_material[prim as usize] as usize] {
            met_pane = true;
            return false;
        }
        occluder = prim;
        true
    });
    if blocked {
        // The occluder's distance, the bits the traversal computed; a pane at that very
        // distance counts as in front (its id may be the smaller).
        let t = world.triangles[occluder as usize]
            .intersect(s.origin, s.dir, s.dist)
            .map_or(s.dist, |h| f32::from_bits(h.0.to_bits() + 1));
        let before = s.ray(t);
        let pane_in_front = panes.any(&before, |prim, b1, b2| {
            s.counts(world, &before, prim, b1, b2)
        });
        if !pane_in_front {
            return None;
        }
    } else if !met_pane {
        return Some(Transmittance {
            value: Vec3::ONE,
            lobe_prob: 1.0,
        });
    }
    pane_by_pane(world, s)
}

/// The panes along an unblocked shadow segment, nearest first (closest hits).
fn pane_by_pane(world: &World, s: &Segment) -> Option<Transmittance> {
    let Segment {
        origin,
        dir,
        dist,
        skip_from,
        skip_to,
    } = *s;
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
        o = hit.spawn(dir);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::Backend;
    use crate::math::sampler::Sampler;
    use crate::render::surface::offset_origin;
    use std::path::Path;

    /// Bits of a transmittance, to compare results exactly.
    fn bits(t: Option<Transmittance>) -> Option<([u32; 3], u32)> {
        t.map(|t| (t.value.to_array().map(f32::to_bits), t.lobe_prob.to_bits()))
    }

    /// `through_panes` (one any-hit walk, then the panes' structure) gives exactly what the
    /// closest hits one pane after another give, on the bundled scenes with glass: shadow rays
    /// from points on random triangles to points on others and toward random directions
    /// (infinite, as to the sun), every case of the shortcut met. The living room has rays
    /// through a window's glass where it meets the frame, which a shortcut that called every ray
    /// that meets something opaque blocked got wrong.
    #[test]
    fn the_shortcut_gives_the_pane_by_pane_bits() {
        for name in ["living-room", "kitchen"] {
            let root = Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("scenes")
                .join(name);
            let scene = crate::loader::load_scene(&root).expect("bundled scene loads");
            let world = World::new(&scene, Backend::Wide);
            let panes = world.panes.as_ref().expect("the scene has panes");
            let n = world.triangles.len() as u32;
            let mut rng = Sampler::new(7, 0, 0);
            let point = |rng: &mut Sampler, prim: u32| {
                let t = &world.triangles[prim as usize];
                let (mut a, mut b) = (rng.next_1d(), rng.next_1d());
                if a + b > 1.0 {
                    (a, b) = (1.0 - a, 1.0 - b);
                }
                t.v0 + (t.v1 - t.v0) * a + (t.v2 - t.v0) * b
            };
            // Blocked, blocked with a pane in front, open, open through panes.
            let mut cases = [0u32; 4];
            for i in 0..60_000 {
                let from = (rng.next_1d() * n as f32) as u32 % n;
                let p = point(&mut rng, from);
                let tri = &world.triangles[from as usize];
                let ng = (tri.v1 - tri.v0).cross(tri.v2 - tri.v0).normalize();
                let (dir, dist, to) = if i % 3 == 0 {
                    let d = crate::math::warp::square_to_uniform_sphere(rng.next_2d());
                    (d, f32::INFINITY, u32::MAX)
                } else {
                    let to = (rng.next_1d() * n as f32) as u32 % n;
                    let q = point(&mut rng, to);
                    let d = q - p;
                    if d.length() < 1e-3 {
                        continue;
                    }
                    (d.normalize(), d.length() * crate::math::ONE_MINUS_EPS, to)
                };
                let o = offset_origin(p, ng, dir);
                let seg = Segment {
                    origin: o,
                    dir,
                    dist,
                    skip_from: from,
                    skip_to: to,
                };
                let fast = through_panes(&world, panes, &seg);
                let slow = pane_by_pane(&world, &seg);
                assert_eq!(
                    bits(fast),
                    bits(slow),
                    "{name}: ray {i} from {o} along {dir}"
                );
                let r = Ray::new(o, dir, dist);
                let blocked = world.accel.occluded(&r, |prim, b1, b2| {
                    prim != from
                        && prim != to
                        && world.accepts(&r, prim, b1, b2)
                        && !world.may_transmit[world.prim_material[prim as usize] as usize]
                });
                let any = world.accel.occluded(&r, |prim, b1, b2| {
                    prim != from && prim != to && world.accepts(&r, prim, b1, b2)
                });
                let case = match (blocked, any, slow.is_some()) {
                    (true, _, false) => 0,
                    (true, _, true) => 1,
                    (false, false, _) => 2,
                    (false, true, _) => 3,
                };
                cases[case] += 1;
            }
            assert!(
                cases.iter().all(|&c| c > 0),
                "{name}: every case met (blocked, blocked with a pane in front that lets light through, open, open through panes): {cases:?}"
            );
        }
    }
}
