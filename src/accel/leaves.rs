//! What the obvhs backends share: the triangles their leaves point at, in leaf order, the
//! two leaf tests (closest hit, any hit) with the caller's filter applied, and the
//! conversions to obvhs's types.

use super::{Hit, Ray, Triangle};
use glam::Vec3A;

pub struct Leaves {
    /// Triangles in BVH leaf order, with their index in the build's slice.
    tris: Vec<(Triangle, u32)>,
}

impl Leaves {
    /// `order[i]` is the build-slice index of the triangle at leaf position i.
    pub fn new(triangles: &[Triangle], order: &[u32]) -> Self {
        Leaves {
            tris: order.iter().map(|&i| (triangles[i as usize], i)).collect(),
        }
    }

    /// Distance to the leaf triangle `id` if it is hit before `tmax` and accepted, recording
    /// the hit in `best`; infinity otherwise.
    #[inline(always)]
    pub fn closest<F: FnMut(u32, f32, f32) -> bool>(
        &self,
        id: usize,
        ray: &Ray,
        tmax: f32,
        accept: &mut F,
        best: &mut Option<Hit>,
    ) -> f32 {
        let (tri, prim) = self.tris[id];
        match tri.intersect(ray.origin, ray.dir, tmax) {
            Some((t, b1, b2)) if accept(prim, b1, b2) => {
                *best = Some(Hit { t, prim, b1, b2 });
                t
            }
            _ => f32::INFINITY,
        }
    }

    /// Distance to the leaf triangle `id` if it is hit within the ray and accepted.
    #[inline(always)]
    pub fn any<F: FnMut(u32, f32, f32) -> bool>(
        &self,
        id: usize,
        ray: &Ray,
        accept: &mut F,
    ) -> f32 {
        let (tri, prim) = self.tris[id];
        match tri.intersect(ray.origin, ray.dir, ray.tmax) {
            Some((t, b1, b2)) if accept(prim, b1, b2) => t,
            _ => f32::INFINITY,
        }
    }
}

/// The traversal ray. Negative zeros in the direction are made positive: obvhs takes the
/// octant from the sign bits while its inverse direction of a zero component is
/// `signum / EPSILON`, and the two disagree for -0.0, so an axis-aligned ray such as
/// (-0, -0, -1) missed everything (found by `closest_hit_and_filter`).
#[inline]
pub fn obvhs_ray(ray: &Ray) -> obvhs::ray::Ray {
    let dir = ray.dir + glam::Vec3::ZERO;
    obvhs::ray::Ray::new(Vec3A::from(ray.origin), Vec3A::from(dir), 0.0, ray.tmax)
}

/// Our triangles as obvhs's.
pub fn to_obvhs(triangles: &[Triangle]) -> Vec<obvhs::triangle::Triangle> {
    triangles
        .iter()
        .map(|t| obvhs::triangle::Triangle {
            v0: Vec3A::from(t.v0),
            v1: Vec3A::from(t.v1),
            v2: Vec3A::from(t.v2),
        })
        .collect()
}
