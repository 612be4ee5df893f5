//! The intrinsic buffers X of one camera sample, in the record order of `crate::channels`,
//! and the per-lobe layers whose sum is the sample's beauty.

use glam::Vec3;

use crate::channels::{NX, off};

/// The first-hit record of one camera sample. Its fields are the record's channels in
/// record order, all f32, and `repr(C)` lays them out as that array ([`XSample::as_array`]).
#[derive(Clone, Copy, Debug, Default)]
#[repr(C)]
pub struct XSample {
    pub n_cam: Vec3,
    pub n_world: Vec3,
    pub depth: f32,
    pub dist: f32,
    pub albedo: Vec3,
    pub roughness: f32,
    pub metallic: f32,
    pub transparency: f32,
    pub ior: f32,
    pub ks: f32,
    pub le: Vec3,
    pub e: Vec3,
    pub s1: Vec3,
    pub s2: Vec3,
    pub q: Vec3,
    pub b: Vec3,
    /// The material's own specular weight k_s (before `lerp(k_s, 1, m)`).
    pub ksm: f32,
    /// Radiance arriving along the mirror direction (only with `--x-extra mirror`).
    pub lm: Vec3,
    /// This sample's diffuse, specular and transmitted radiance toward the camera (its
    /// emission is `le`): the beauty is `le + ld + ls + lt`.
    pub ld: Vec3,
    pub ls: Vec3,
    pub lt: Vec3,
}

// The layout `as_array` relies on: NX floats, no padding (glam's Vec3 is `repr(C)`, 3 f32).
const _: () =
    assert!(std::mem::size_of::<XSample>() == NX * 4 && std::mem::align_of::<XSample>() == 4);

impl XSample {
    /// The record as its channel array, without a copy (the accumulation reads it so).
    #[inline]
    pub fn as_array(&self) -> &[f32; NX] {
        // SAFETY: repr(C) with only f32 fields (Vec3 = 3 f32), NX * 4 bytes and align 4 as
        // asserted above, so the struct is exactly an [f32; NX]; the field order is the
        // record order (checked against `to_array` by the test below).
        unsafe { &*(self as *const XSample as *const [f32; NX]) }
    }

    /// The record as its channel array, field by field through `channels::off`.
    pub fn to_array(&self) -> [f32; NX] {
        let mut a = [0.0; NX];
        let mut put3 = |o: usize, v: Vec3| a[o..o + 3].copy_from_slice(&v.to_array());
        put3(off::N, self.n_cam);
        put3(off::NW, self.n_world);
        put3(off::A, self.albedo);
        put3(off::LE, self.le);
        put3(off::E, self.e);
        put3(off::S1, self.s1);
        put3(off::S2, self.s2);
        put3(off::Q, self.q);
        put3(off::B, self.b);
        put3(off::LM, self.lm);
        put3(off::LD, self.ld);
        put3(off::LS, self.ls);
        put3(off::LT, self.lt);
        a[off::KSM] = self.ksm;
        a[off::D] = self.depth;
        a[off::DIST] = self.dist;
        a[off::R] = self.roughness;
        a[off::M] = self.metallic;
        a[off::T] = self.transparency;
        a[off::IOR] = self.ior;
        a[off::KS] = self.ks;
        a
    }
}

/// What one camera sample produces.
#[derive(Clone, Copy, Debug, Default)]
pub struct SampleRecord {
    pub beauty: Vec3,
    /// Did the camera ray hit geometry?
    pub hit: bool,
    /// For a miss: the environment radiance (the miss value of Le).
    pub miss_le: Vec3,
    pub x: XSample,
}

impl SampleRecord {
    /// A camera sample that saw no geometry (or saw through it): `le` is its beauty and the
    /// miss value of Le.
    pub fn miss(le: Vec3) -> Self {
        SampleRecord {
            beauty: le,
            hit: false,
            miss_le: le,
            x: XSample::default(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `as_array` (the layout) puts every field where `to_array` (the channel offsets) does.
    #[test]
    fn layout_is_the_record_order() {
        let mut x = XSample::default();
        let mut k = 0.0;
        let mut next = || {
            k += 1.0;
            k
        };
        let mut v3 = || Vec3::new(next(), next(), next());
        (x.n_cam, x.n_world) = (v3(), v3());
        (x.albedo, x.le, x.e, x.s1, x.s2, x.q, x.b) = (v3(), v3(), v3(), v3(), v3(), v3(), v3());
        (x.lm, x.ld, x.ls, x.lt) = (v3(), v3(), v3(), v3());
        for f in [
            &mut x.depth,
            &mut x.dist,
            &mut x.roughness,
            &mut x.metallic,
            &mut x.transparency,
            &mut x.ior,
            &mut x.ks,
            &mut x.ksm,
        ] {
            *f = next();
        }
        let a = x.to_array();
        let mut seen = a.to_vec();
        seen.sort_by(f32::total_cmp);
        assert_eq!(
            seen,
            (1..=NX).map(|i| i as f32).collect::<Vec<_>>(),
            "every field set once"
        );
        assert_eq!(x.as_array(), &a);
    }
}
