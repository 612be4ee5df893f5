//! Software pipelining of the extend stage: a path's surface data is a chain of dependent
//! loads (the primitive's record, then its mesh's vertex indices, then the vertices' normals
//! and UVs), each a likely cache miss in a large scene. Tracing the next rays takes longer
//! than a miss, so the stage asks for one link of the chain per ray traced and builds a
//! path's [`SurfaceHit`] three rays after its closest hit was found; by then every link is in
//! the cache. Hints only: the hits are the ones `World::intersect_surface` gives.

use crate::accel::{Hit, Ray};
use crate::math::prefetch::prefetch;
use crate::render::surface::SurfaceHit;
use crate::render::world::World;

/// Rays traced between a closest hit and its surface data (one per link of the chain).
const LAG: usize = 3;

/// The closest hit and surface data of each ray `ray(i)`, `i < n`, leaving primitive `skip(i)`,
/// into `hits` (cleared first), in order.
pub fn closest_hits<'r>(
    world: &World,
    n: usize,
    ray: impl Fn(usize) -> (&'r Ray, u32),
    hits: &mut Vec<Option<SurfaceHit>>,
) {
    hits.clear();
    let mut ring: [Option<Hit>; LAG + 1] = [None; LAG + 1];
    for i in 0..n + LAG {
        if i < n {
            let (r, skip) = ray(i);
            let h = world.intersect(r, skip);
            if let Some(h) = &h {
                record(world, h.prim);
            }
            ring[i % (LAG + 1)] = h;
        }
        // The hits found one and two rays ago: their next link.
        for (lag, link) in [(1, indices as fn(&World, u32)), (2, attributes)] {
            if let Some(j) = i.checked_sub(lag)
                && j < n
                && let Some(h) = &ring[j % (LAG + 1)]
            {
                link(world, h.prim);
            }
        }
        if let Some(j) = i.checked_sub(LAG) {
            let h = ring[j % (LAG + 1)];
            hits.push(h.map(|h| SurfaceHit::new(world, ray(j).0, &h)));
        }
    }
}

/// The first link: the primitive's record and its triangle.
#[inline(always)]
fn record(world: &World, prim: u32) {
    if let (Some(pr), Some(t)) = (
        world.prims.get(prim as usize),
        world.triangles.get(prim as usize),
    ) {
        prefetch(pr);
        prefetch(t);
        prefetch(&t.v2);
    }
}

/// The second link: the triangle's vertex indices in its mesh.
#[inline(always)]
fn indices(world: &World, prim: u32) {
    let pr = world.prims[prim as usize];
    if let Some(idx) = world.scene.meshes[pr.mesh as usize]
        .indices
        .get(pr.tri as usize)
    {
        prefetch(idx);
    }
}

/// The third link: the vertices' attributes and the material.
#[inline(always)]
fn attributes(world: &World, prim: u32) {
    let pr = world.prims[prim as usize];
    let mesh = &world.scene.meshes[pr.mesh as usize];
    let Some(idx) = mesh.indices.get(pr.tri as usize) else {
        return;
    };
    for &v in idx {
        let v = v as usize;
        mesh.normals.get(v).map(prefetch);
        mesh.uvs.get(v).map(prefetch);
        mesh.uvs1.get(v).map(prefetch);
        mesh.tangents.get(v).map(prefetch);
    }
    world
        .scene
        .materials
        .get(mesh.material as usize)
        .map(prefetch);
}
