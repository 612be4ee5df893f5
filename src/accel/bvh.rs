//! The default backend: obvhs's CWBVH (8-wide compressed BVH) over our triangles.

use super::{Hit, Ray, Triangle};
use glam::Vec3A;
use obvhs::{BvhBuildParams, cwbvh::CwBvh, cwbvh::builder::build_cwbvh_from_tris};
use std::time::Duration;

pub struct CwBvhBackend {
    bvh: Option<CwBvh>,
    /// Triangles in BVH leaf order, with their original index.
    tris: Vec<(Triangle, u32)>,
}

impl CwBvhBackend {
    pub fn build(triangles: &[Triangle]) -> Self {
        if triangles.is_empty() {
            return CwBvhBackend {
                bvh: None,
                tris: Vec::new(),
            };
        }
        let otris = to_obvhs(triangles);
        let bvh = build_cwbvh_from_tris(
            &otris,
            BvhBuildParams::medium_build(),
            &mut Duration::default(),
        );
        let tris = bvh
            .primitive_indices
            .iter()
            .map(|&i| (triangles[i as usize], i))
            .collect();
        CwBvhBackend {
            bvh: Some(bvh),
            tris,
        }
    }

    #[inline]
    pub fn occluded<F: FnMut(u32, f32, f32) -> bool>(&self, ray: &Ray, mut accept: F) -> bool {
        let Some(bvh) = self.bvh.as_ref() else {
            return false;
        };
        let oray = obvhs_ray(ray);
        !bvh.ray_traverse_miss(oray, |_, id| {
            let (tri, prim) = self.tris[id];
            match tri.intersect(ray.origin, ray.dir, ray.tmax) {
                Some((t, b1, b2)) if accept(prim, b1, b2) => t,
                _ => f32::INFINITY,
            }
        })
    }

    #[inline]
    pub fn intersect<F: FnMut(u32, f32, f32) -> bool>(
        &self,
        ray: &Ray,
        mut accept: F,
    ) -> Option<Hit> {
        let bvh = self.bvh.as_ref()?;
        let oray = obvhs_ray(ray);
        let mut best: Option<Hit> = None;
        let mut hit = obvhs::ray::RayHit::none();
        bvh.ray_traverse(oray, &mut hit, |r, id| {
            let (tri, prim) = self.tris[id];
            match tri.intersect(ray.origin, ray.dir, r.tmax) {
                Some((t, b1, b2)) if accept(prim, b1, b2) => {
                    best = Some(Hit { t, prim, b1, b2 });
                    t
                }
                _ => f32::INFINITY,
            }
        });
        best
    }
}

/// The traversal ray. Negative zeros in the direction are made positive: obvhs takes the
/// octant from the sign bits while its inverse direction of a zero component is
/// `signum / EPSILON`, and the two disagree for -0.0, so an axis-aligned ray such as
/// (-0, -0, -1) missed everything (found by `closest_hit_and_filter`).
#[inline]
pub(super) fn obvhs_ray(ray: &Ray) -> obvhs::ray::Ray {
    let dir = ray.dir + glam::Vec3::ZERO;
    obvhs::ray::Ray::new(Vec3A::from(ray.origin), Vec3A::from(dir), 0.0, ray.tmax)
}

/// Our triangles as obvhs's.
pub(super) fn to_obvhs(triangles: &[Triangle]) -> Vec<obvhs::triangle::Triangle> {
    triangles
        .iter()
        .map(|t| obvhs::triangle::Triangle {
            v0: Vec3A::from(t.v0),
            v1: Vec3A::from(t.v1),
            v2: Vec3A::from(t.v2),
        })
        .collect()
}
