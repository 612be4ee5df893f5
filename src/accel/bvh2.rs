//! A second backend: obvhs's binary BVH (PLOC build, reinsertion-optimised), traversed with
//! a stack. Selected with `--accel bvh2`; it exists to cross-check the default CWBVH and to
//! show that a backend is one more `Accel` arm.

use super::leaves::{Leaves, obvhs_ray, to_obvhs};
use super::{Hit, Ray, Triangle};
use obvhs::{BvhBuildParams, bvh2::Bvh2, bvh2::builder::build_bvh2_from_tris};
use std::time::Duration;

pub struct Bvh2Backend {
    bvh: Option<Bvh2>,
    leaves: Leaves,
}

impl Bvh2Backend {
    pub fn build(triangles: &[Triangle]) -> Self {
        if triangles.is_empty() {
            return Bvh2Backend {
                bvh: None,
                leaves: Leaves::new(&[], &[]),
            };
        }
        let bvh = build_bvh2_from_tris(
            &to_obvhs(triangles),
            BvhBuildParams::medium_build(),
            &mut Duration::default(),
        );
        let leaves = Leaves::new(triangles, &bvh.primitive_indices);
        Bvh2Backend {
            bvh: Some(bvh),
            leaves,
        }
    }

    #[inline]
    pub fn occluded<F: FnMut(u32, f32, f32) -> bool>(&self, ray: &Ray, mut accept: F) -> bool {
        let Some(bvh) = self.bvh.as_ref() else {
            return false;
        };
        !bvh.ray_traverse_miss(obvhs_ray(ray), |_, id| {
            self.leaves.any(id, ray, &mut accept)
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
        bvh.ray_traverse(obvhs_ray(ray), &mut hit, |r, id| {
            self.leaves.closest(id, ray, r.tmax, &mut accept, &mut best)
        });
        best
    }
}
