//! The extend and shadow stages: closest hits for every live path's ray, and the shadow
//! requests of a stage traced as one batch, with the light they let through accumulated.

use super::batch::{Batch, Target};
use crate::accel::Ray;
use crate::render::surface::SurfaceHit;
use crate::render::world::World;

/// The closest hit of each camera ray, into `hits`.
pub fn trace(world: &World, rays: &[Ray], hits: &mut Vec<Option<SurfaceHit>>) {
    super::pipeline::closest_hits(world, rays.len(), |i| (&rays[i], u32::MAX), hits);
}

/// Extend every live path.
pub fn closest(b: &mut Batch) {
    let paths = &b.paths;
    super::pipeline::closest_hits(
        b.world,
        paths.len(),
        |i| (&paths[i].ray, paths[i].skip),
        &mut b.hits,
    );
}

/// Trace the stage's shadow requests and accumulate what arrives.
pub fn shadows(b: &mut Batch) {
    let world = b.world;
    // Read in place, then cleared: drained, each request was first copied out whole (its
    // 80 bytes in 16-byte moves) and then read back field by field across those stores
    // (3.5 % of the Cornell box's render time, 2.3 % of the large interior's).
    for req in &b.shadows {
        let Some(c) = req.light.arrive(world) else {
            continue;
        };
        match req.target {
            Target::Path { index, bf } => b.paths[index as usize].l += bf * c,
            Target::Cam { index, k } => {
                let x = &mut b.cams[index as usize].rec.x;
                x.e += k.diffuse * c;
                x.s1 += k.s1 * c;
                x.s2 += k.s2 * c;
                x.q += k.q * c;
            }
        }
    }
    b.shadows.clear();
}
