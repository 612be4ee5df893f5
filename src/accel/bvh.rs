//! The default backend: obvhs's CWBVH (8-wide compressed BVH) over our triangles.

use super::leaves::{Leaves, obvhs_ray, to_obvhs};
use super::{Hit, Ray, Triangle};
use obvhs::{BvhBuildParams, cwbvh::CwBvh, cwbvh::builder::build_cwbvh_from_tris};
use std::time::Duration;

pub struct CwBvhBackend {
    bvh: Option<CwBvh>,
    leaves: Leaves,
}

impl CwBvhBackend {
    pub fn build(triangles: &[Triangle]) -> Self {
        if triangles.is_empty() {
            return CwBvhBackend {
                bvh: None,
                leaves: Leaves::new(&[], &[]),
            };
        }
        let otris = to_obvhs(triangles);
        let bvh = build_cwbvh_from_tris(
            &otris,
            BvhBuildParams::medium_build(),
            &mut Duration::default(),
        );
        let leaves = Leaves::new(triangles, &bvh.primitive_indices);
        CwBvhBackend {
            bvh: Some(bvh),
            leaves,
        }
    }

    #[inline]
    pub fn occluded<F: FnMut(u32, f32, f32) -> bool>(&self, ray: &Ray, mut accept: F) -> bool {
        let Some(bvh) = self.bvh.as_ref() else {
            return false;
        };
        let oray = obvhs_ray(ray);
        !bvh.ray_traverse_miss(oray, |_, id| self.leaves.any(id, ray, &mut accept))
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
            self.leaves.closest(id, ray, r.tmax, &mut accept, &mut best)
        });
        best
    }
}
