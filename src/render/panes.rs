//! The panes of a world on their own: an acceleration structure over just the triangles a
//! shadow ray may pass through (materials with transmission). A shadow ray in a scene with
//! panes first takes the any-hit walk over everything, which stops at the first opaque
//! triangle it meets; whether that ray is blocked for sure then depends only on whether a pane
//! lies at or before that triangle, which this small structure answers at little cost (most
//! rays miss its root). See `shadow::through_panes`.

use crate::accel::{Accel, Backend, Ray, Triangle};

pub struct Panes {
    accel: Accel,
    /// The world's primitive id of each of the structure's triangles.
    prims: Vec<u32>,
}

impl Panes {
    /// The panes among `triangles` (primitive `i` has material `prim_material[i]`, a pane when
    /// `may_transmit` says so); `None` when there are none.
    pub fn build(
        backend: Backend,
        triangles: &[Triangle],
        prim_material: &[u32],
        may_transmit: &[bool],
    ) -> Option<Self> {
        let prims: Vec<u32> = (0..triangles.len() as u32)
            .filter(|&p| may_transmit[prim_material[p as usize] as usize])
            .collect();
        if prims.is_empty() {
            return None;
        }
        let tris: Vec<Triangle> = prims.iter().map(|&p| triangles[p as usize]).collect();
        Some(Panes {
            accel: Accel::build(backend, &tris),
            prims,
        })
    }

    /// Is a pane that `accept` (given the world's primitive id and the barycentrics) accepts
    /// within `[0, ray.tmax)`?
    #[inline]
    pub fn any<F: FnMut(u32, f32, f32) -> bool>(&self, ray: &Ray, mut accept: F) -> bool {
        self.accel
            .occluded(ray, |i, b1, b2| accept(self.prims[i as usize], b1, b2))
    }
}
