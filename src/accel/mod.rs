//! Ray-triangle acceleration behind one small interface.
//!
//! The integrator only sees [`Accel`]: build it from world-space triangles, then ask for the
//! closest hit along a ray segment, with a filter that may reject a candidate hit (alpha
//! cut-outs, skipping one primitive). Backends are a closed set, so they are an enum: our
//! 8-wide BVH traversed in SIMD (`wide/`) is the default; obvhs's compressed wide BVH
//! (CWBVH) and binary BVH, and Embree (a cargo feature), are the others. This module knows
//! nothing of materials or scenes.

mod bvh;
mod bvh2;
#[cfg(feature = "embree")]
mod embree;
mod leaves;
mod triangle;
mod wide;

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
    /// The fastest backend this build has: Embree when compiled in, else the wide BVH.
    pub fn preferred() -> Self {
        if cfg!(feature = "embree") {
            Backend::Embree
        } else {
            Backend::Wide
        }
    }

    /// Is this backend compiled in?
    pub fn available(self) -> bool {
        self != Backend::Embree || cfg!(feature = "embree")
    }

    /// Every backend this build has (tests run over all of them).
    pub fn all() -> Vec<Backend> {
        [Backend::Bvh, Backend::Bvh2, Backend::Wide, Backend::Embree]
            .into_iter()
            .filter(|b| b.available())
            .collect()
    }
}

/// The acceleration backends (a closed set).
pub enum Accel {
    Bvh(bvh::CwBvhBackend),
    Bvh2(bvh2::Bvh2Backend),
    Wide(wide::WideBvh),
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
    Bvh,
    /// obvhs's binary BVH.
    Bvh2,
    /// Our 8-wide BVH, traversed in SIMD (AVX2 when the CPU has it, else portable code).
    #[default]
    Wide,
    /// Embree 4 (only in builds with the `embree` cargo feature).
    Embree,
}

impl Accel {
    pub fn build(backend: Backend, triangles: &[Triangle]) -> Self {
        match backend {
            Backend::Bvh => Accel::Bvh(bvh::CwBvhBackend::build(triangles)),
            Backend::Bvh2 => Accel::Bvh2(bvh2::Bvh2Backend::build(triangles)),
            Backend::Wide => Accel::Wide(wide::WideBvh::build(triangles)),
            #[cfg(feature = "embree")]
            Backend::Embree => Accel::Embree(embree::EmbreeBackend::build(triangles)),
            #[cfg(not(feature = "embree"))]
            Backend::Embree => panic!("{}", EMBREE_MISSING),
        }
    }

    /// The backend this structure is.
    pub fn backend(&self) -> Backend {
        match self {
            Accel::Bvh(_) => Backend::Bvh,
            Accel::Bvh2(_) => Backend::Bvh2,
            Accel::Wide(_) => Backend::Wide,
            #[cfg(feature = "embree")]
            Accel::Embree(_) => Backend::Embree,
        }
    }

    /// Is anything that `accept` accepts in `[0, ray.tmax)`? (Any-hit: stops at the first.)
    #[inline]
    pub fn occluded<F: FnMut(u32, f32, f32) -> bool>(&self, ray: &Ray, accept: F) -> bool {
        match self {
            Accel::Bvh(b) => b.occluded(ray, accept),
            Accel::Bvh2(b) => b.occluded(ray, accept),
            Accel::Wide(b) => b.occluded(ray, accept),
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
            Accel::Wide(b) => b.intersect(ray, accept),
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

    /// Every backend, and the wide BVH once more with its portable SIMD code.
    fn all_accels(tris: &[Triangle]) -> Vec<(String, Accel)> {
        let mut v: Vec<(String, Accel)> = Backend::all()
            .into_iter()
            .map(|b| (format!("{b:?}"), Accel::build(b, tris)))
            .collect();
        v.push((
            "Wide portable".into(),
            Accel::Wide(wide::WideBvh::build_with(
                tris,
                crate::math::simd::Isa::Portable,
            )),
        ));
        v
    }

    #[test]
    fn closest_hit_and_filter() {
        let mut tris = quad(-1.0).to_vec();
        tris.extend(quad(-2.0));
        for (_, accel) in all_accels(&tris) {
            closest_hit_and_filter_with(accel, &tris);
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
        for (_, accel) in all_accels(&quad(-1.0)) {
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
        for (_, accel) in all_accels(&[]) {
            let ray = Ray::new(Vec3::ZERO, Vec3::X, f32::INFINITY);
            assert!(accel.intersect(&ray, |_, _, _| true).is_none());
            assert!(!accel.occluded(&ray, |_, _, _| true));
        }
    }

    /// A triangle soup (some tiny, some huge, some degenerate) against random rays: every
    /// backend finds the closest hit brute force finds (same triangle test, so the same bits
    /// of t), with and without a filter that rejects a third of the primitives, and agrees on
    /// occlusion.
    #[test]
    fn every_backend_agrees_with_brute_force() {
        let mut rng = crate::math::sampler::Sampler::new(11, 0, 0);
        let mut u = || rng.next_1d();
        let mut tris = Vec::new();
        for i in 0..3000 {
            let c = Vec3::new(u(), u(), u()) * 20.0 - 10.0;
            let size = if i % 100 == 0 { 15.0 } else { 0.05 + u() };
            let mut v = || c + (Vec3::new(u(), u(), u()) - 0.5) * size;
            let (a, b, d) = (v(), v(), v());
            tris.push(Triangle::new(a, b, if i % 97 == 0 { a } else { d }));
        }
        let accels = all_accels(&tris);
        let reject = |p: u32| crate::math::sampler::hash_u32(p) % 3 == 0;
        for k in 0..4000 {
            let o = Vec3::new(u(), u(), u()) * 24.0 - 12.0;
            let d = (Vec3::new(u(), u(), u()) - 0.5).normalize();
            // Some axis-aligned rays, and some short segments.
            let d = if k % 50 == 0 {
                Vec3::new(0.0, -0.0, d.z.signum())
            } else {
                d
            };
            let tmax = if k % 3 == 0 { 4.0 } else { f32::INFINITY };
            let ray = Ray::new(o, d, tmax);
            let brute = |filter: bool| {
                let mut best: Option<(f32, u32)> = None;
                for (i, t) in tris.iter().enumerate() {
                    let lim = best.map_or(tmax, |b| b.0);
                    if let Some((t, _, _)) = t.intersect(o, d, lim) {
                        if !(filter && reject(i as u32)) {
                            best = Some((t, i as u32));
                        }
                    }
                }
                best
            };
            for filter in [false, true] {
                let want = brute(filter);
                for (name, accel) in &accels {
                    let got = accel.intersect(&ray, |p, _, _| !(filter && reject(p)));
                    let occ = accel.occluded(&ray, |p, _, _| !(filter && reject(p)));
                    assert_eq!(occ, want.is_some(), "{name}: occlusion of ray {k}");
                    match (got, want) {
                        (None, None) => {}
                        (Some(h), Some((t, p))) => {
                            // Embree has its own triangle test: equal to rounding.
                            let tol = if name == "Embree" {
                                1e-4 * t.max(1.0)
                            } else {
                                0.0
                            };
                            assert!((h.t - t).abs() <= tol, "{name}: ray {k} t {} vs {t}", h.t);
                            if tol == 0.0 && h.prim != p {
                                // A tie: two triangles at the very same distance.
                                let tp = tris[h.prim as usize].intersect(o, d, f32::INFINITY);
                                assert_eq!(tp.map(|x| x.0), Some(t), "{name}: ray {k}");
                            }
                        }
                        _ => panic!("{name}: ray {k}: {got:?} vs brute force {want:?}"),
                    }
                }
            }
        }
    }
}
