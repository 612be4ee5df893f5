//! A second backend: obvhs's binary BVH (PLOC build, reinsertion-optimised), traversed with
//! a stack. Selected with `--accel bvh2`; it exists to cross-check the default CWBVH and to
//! show that a backend is one more `Accel` arm.

use super::{Hit, Ray, Triangle};
use obvhs::{BvhBuildParams, bvh2::Bvh2, bvh2::builder::build_bvh2_from_tris};
use std::time::Duration;

pub struct Bvh2Backend {
    bvh: Option<Bvh2>,
    /// Triangles in BVH leaf order, with their original index.
    tris: Vec<(Triangle, u32)>,
}

impl Bvh2Backend {
    pub fn build(triangles: &[Triangle]) -> Self {
        if triangles.is_empty() {
            return Bvh2Backend {
                bvh: None,
                tris: Vec::new(),
            };
        }
        let bvh = build_bvh2_from_tris(
            &super::bvh::to_obvhs(triangles),
            BvhBuildParams::medium_build(),
            &mut Duration::default(),
        );
        let tris = bvh
            .primitive_indices
            .iter()
            .map(|&i| (triangles[i as usize], i))
            .collect();
        Bvh2Backend {
            bvh: Some(bvh),
            tris,
        }
    }

    #[inline]
    pub fn occluded<F: FnMut(u32, f32, f32) -> bool>(&self, ray: &Ray, mut accept: F) -> bool {
        let Some(bvh) = self.bvh.as_ref() else {
            return false;
        };
        !bvh.ray_traverse_miss(super::bvh::obvhs_ray(ray), |_, id| {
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
        let mut best: Option<Hit> = None;
        let mut hit = obvhs::ray::RayHit::none();
        bvh.ray_traverse(super::bvh::obvhs_ray(ray), &mut hit, |r, id| {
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
