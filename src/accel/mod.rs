//! Ray-triangle acceleration behind one small interface.
//!
//! The integrator only sees [`Accel`]: build it from world-space triangles, then ask for the
//! closest hit along a ray segment, with a filter that may reject a candidate hit (alpha
//! cut-outs, skipping one primitive). Backends are a closed set, so they are an enum:
//! obvhs's compressed wide BVH (CWBVH) is the default. This module knows nothing of
//! materials or scenes.

mod bvh;
mod bvh2;
#[cfg(feature = "embree")]
mod embree;
mod leaves;
mod triangle;

pub use triangle::{Hit, Triangle};

use glam::Vec3;

/// A ray segment: points `origin + t dir` for `t` in `[0, tmax)`.
#[derive(Clone, Copy, Debug)]
pub struct Ray {
    pub origin: Vec3,
    pub dir: Vec3,
    pub tmax: f32,
}

impl Ray {
    #[inline]
    pub fn new(origin: Vec3, dir: Vec3, tmax: f32) -> Self {
        debug_assert!(origin.is_finite() && dir.is_finite());
        Ray { origin, dir, tmax }
    }
}

/// What to tell a user who asks for Embree in a build without it.
pub const EMBREE_MISSING: &str = "this epbr was built without Embree: run scripts/setup_embree.sh, then build with --features embree";

impl Backend {
    /// The fastest backend this build has: Embree when compiled in, else the CWBVH.
    pub fn preferred() -> Self {
        if cfg!(feature = "embree") {
            Backend::Embree
        } else {
            Backend::Bvh
        }
    }

    /// Is this backend compiled in?
    pub fn available(self) -> bool {
        self != Backend::Embree || cfg!(feature = "embree")
    }
}

/// The acceleration backends (a closed set).
pub enum Accel {
    Bvh(bvh::CwBvhBackend),
    Bvh2(bvh2::Bvh2Backend),
    #[cfg(feature = "embree")]
    Embree(embree::EmbreeBackend),
}

/// Which backend to build.
#[derive(
    Clone,
    Copy,
    Debug,
    Default,
    PartialEq,
    Eq,
    serde::Serialize,
    serde::Deserialize,
    clap::ValueEnum,
)]
#[serde(rename_all = "lowercase")]
pub enum Backend {
    /// obvhs's compressed wide BVH (CWBVH).
    #[default]
    Bvh,
    /// obvhs's binary BVH.
    Bvh2,
    /// Embree 4 (only in builds with the `embree` cargo feature).
    Embree,
}

impl Accel {
    pub fn build(backend: Backend, triangles: &[Triangle]) -> Self {
        match backend {
            Backend::Bvh => Accel::Bvh(bvh::CwBvhBackend::build(triangles)),
            Backend::Bvh2 => Accel::Bvh2(bvh2::Bvh2Backend::build(triangles)),
            #[cfg(feature = "embree")]
            Backend::Embree => Accel::Embree(embree::EmbreeBackend::build(triangles)),
            #[cfg(not(feature = "embree"))]
            Backend::Embree => panic!("{}", EMBREE_MISSING),
        }
    }

    /// Is anything that `accept` accepts in `[0, ray.tmax)`? (Any-hit: stops at the first.)
    #[inline]
    pub fn occluded<F: FnMut(u32, f32, f32) -> bool>(&self, ray: &Ray, accept: F) -> bool {
        match self {
            Accel::Bvh(b) => b.occluded(ray, accept),
            Accel::Bvh2(b) => b.occluded(ray, accept),
            #[cfg(feature = "embree")]
            Accel::Embree(b) => b.occluded(ray, accept),
        }
    }

    /// Closest hit in `[0, ray.tmax)` that `accept(prim, b1, b2)` accepts (barycentrics of
    /// vertices 1 and 2). Primitive ids are the indices of the build's triangle slice.
    #[inline]
    pub fn intersect<F: FnMut(u32, f32, f32) -> bool>(&self, ray: &Ray, accept: F) -> Option<Hit> {
        match self {
            Accel::Bvh(b) => b.intersect(ray, accept),
            Accel::Bvh2(b) => b.intersect(ray, accept),
            #[cfg(feature = "embree")]
            Accel::Embree(b) => b.intersect(ray, accept),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad(z: f32) -> [Triangle; 2] {
        let a = Vec3::new(-1.0, -1.0, z);
        let b = Vec3::new(1.0, -1.0, z);
        let c = Vec3::new(1.0, 1.0, z);
        let d = Vec3::new(-1.0, 1.0, z);
        [Triangle::new(a, b, c), Triangle::new(a, c, d)]
    }

    #[cfg(not(feature = "embree"))]
    const BACKENDS: [Backend; 2] = [Backend::Bvh, Backend::Bvh2];
    #[cfg(feature = "embree")]
    const BACKENDS: [Backend; 3] = [Backend::Bvh, Backend::Bvh2, Backend::Embree];

    #[test]
    fn closest_hit_and_filter() {
        let mut tris = quad(-1.0).to_vec();
        tris.extend(quad(-2.0));
        for backend in BACKENDS {
            closest_hit_and_filter_with(Accel::build(backend, &tris), &tris);
        }
    }

    fn closest_hit_and_filter_with(accel: Accel, tris: &[Triangle]) {
        let ray = Ray::new(Vec3::new(0.2, 0.1, 0.0), -Vec3::Z, f32::INFINITY);
        let h = accel.intersect(&ray, |_, _, _| true).unwrap();
        assert!((h.t - 1.0).abs() < 1e-6 && h.prim < 2);
        assert!(accel.occluded(&ray, |_, _, _| true));
        assert!(!accel.occluded(&ray, |_, _, _| false));
        let h2 = accel.intersect(&ray, |p, _, _| p >= 2).unwrap();
        assert!((h2.t - 2.0).abs() < 1e-6 && h2.prim >= 2);
        let short = Ray::new(ray.origin, ray.dir, 0.5);
        assert!(accel.intersect(&short, |_, _, _| true).is_none());
        assert!(!accel.occluded(&short, |_, _, _| true));
        let p = ray.origin + ray.dir * h.t;
        let t = tris[h.prim as usize];
        let q = t.v0 * (1.0 - h.b1 - h.b2) + t.v1 * h.b1 + t.v2 * h.b2;
        assert!((p - q).length() < 1e-5);
    }

    #[test]
    fn axis_aligned_rays_with_signed_zeros_hit() {
        for accel in BACKENDS.map(|b| Accel::build(b, &quad(-1.0))) {
            for d in [
                Vec3::new(0.0, 0.0, -1.0),
                Vec3::new(-0.0, -0.0, -1.0),
                Vec3::new(-0.0, 0.0, -1.0),
            ] {
                for o in [Vec3::new(0.2, 0.1, 0.0), Vec3::ZERO] {
                    let ray = Ray::new(o, d, f32::INFINITY);
                    assert!(
                        accel.intersect(&ray, |_, _, _| true).is_some(),
                        "{d} from {o}"
                    );
                    assert!(accel.occluded(&ray, |_, _, _| true), "{d} from {o}");
                }
            }
        }
    }

    #[test]
    fn empty_scene_misses() {
        for backend in BACKENDS {
            let accel = Accel::build(backend, &[]);
            let ray = Ray::new(Vec3::ZERO, Vec3::X, f32::INFINITY);
            assert!(accel.intersect(&ray, |_, _, _| true).is_none());
            assert!(!accel.occluded(&ray, |_, _, _| true));
        }
    }
}
