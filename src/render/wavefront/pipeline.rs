//! Software pipelining of the extend stage: a path's surface data is a chain of dependent
//! loads (the primitive's vertex record, `World::prim_vertices`, then the vertices' normals and
//! UVs), each a likely cache miss in a large scene. Tracing the next ray takes longer than a
//! miss, so the stage asks for one link of the chain per ray traced and builds a path's
//! [`SurfaceHit`] two rays after its closest hit was found; by then both links are in the
//! cache. Hints only: the hits are the ones `World::intersect_surface` gives.

use crate::accel::{Hit, Ray};
use crate::math::prefetch::prefetch;
use crate::render::lights::EnvSampler;
use crate::render::surface::SurfaceHit;
use crate::render::world::World;
use glam::Vec2;

/// Rays traced between a closest hit and its surface data (one per link of the chain).
const LAG: usize = 2;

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
        let mut h = None;
        if i < n {
            let (r, skip) = ray(i);
            h = world.intersect(r, skip);
            if let Some(h) = &h {
                record(world, h.prim);
            }
        }
        // The hit found one ray ago: its vertices.
        if let Some(j) = i.checked_sub(1)
            && j < n
            && let Some(h) = &ring[j % (LAG + 1)]
        {
            attributes(world, h.prim);
        }
        if let Some(j) = i.checked_sub(LAG) {
            let h = ring[j % (LAG + 1)];
            hits.push(h.map(|h| SurfaceHit::new(world, ray(j).0, &h)));
        }
        // Into its slot (not one the two steps above read) only now: copied out right after
        // the traversal wrote it, it was read back across the traversal's stores (a
        // store-forwarding stall, perf); by now they are done.
        if i < n {
            ring[i % (LAG + 1)] = h;
        }
    }
}

/// How many lanes ahead the camera and shade stages ask for texels.
const TEXELS_AHEAD: usize = 4;

/// Ask for the texels the material of the hit [`TEXELS_AHEAD`] lanes after lane `k` will
/// read (if its material has textures), so that their misses overlap lane `k`'s work. Both the
/// camera and the shade stage call it at the top of their loops.
#[inline(always)]
pub fn texels_ahead(world: &World, hits: &[Option<SurfaceHit>], k: usize) {
    if let Some(Some(ahead)) = hits.get(k + TEXELS_AHEAD)
        && world.constant_material(ahead.material).is_none()
    {
        let scene = world.scene;
        scene.materials[ahead.material as usize].prefetch(&scene.textures, &ahead.uv);
    }
}

/// How many lanes ahead the camera and shade stages ask for an environment sample's lines.
const ENV_AHEAD: usize = 4;

/// Ask for the cache lines the environment sample of the path [`ENV_AHEAD`] lanes after lane
/// `k` will read (the sampling distribution's entries: a large map's are misses, perf on the
/// large interior), so that they overlap lane `k`'s work. `env`: the environment and the light
/// group that samples it (`LightSet::environment_group`, looked up once per stage). Its
/// numbers are those next-event estimation will use, light group `g`'s of lane `j` from
/// `u(j, g)` (the stage's lanes). Which distant light that sample chooses depends on the
/// point: the lines are asked for whichever it is. A hint only.
#[inline(always)]
pub fn environment_ahead(
    env: Option<(usize, &EnvSampler)>,
    n: usize,
    k: usize,
    u: impl Fn(usize, usize) -> Vec2,
) {
    let j = k + ENV_AHEAD;
    if let Some((g, env)) = env
        && j < n
    {
        env.prefetch_sample(u(j, g));
    }
}

/// The first link: the primitive's vertex record and its triangle.
#[inline(always)]
fn record(world: &World, prim: u32) {
    if let (Some(pv), Some(t)) = (
        world.prim_vertices.get(prim as usize),
        world.triangles.get(prim as usize),
    ) {
        prefetch(pv);
        prefetch(t);
        prefetch(&t.v2);
    }
}

/// The second link: the vertices' attributes and the material.
#[inline(always)]
fn attributes(world: &World, prim: u32) {
    let pv = world.prim_vertices[prim as usize];
    let mesh = &world.scene.meshes[pv.mesh as usize];
    for v in pv.idx {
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
