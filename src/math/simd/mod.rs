//! Eight f32 lanes behind one small trait ([`F32x8`]), with an AVX2 implementation chosen at
//! run time and a portable one that runs everywhere. Code that wants SIMD is written once,
//! generic over `F32x8` and `#[inline(always)]`, and instantiated twice: inside a
//! `#[target_feature(enable = "avx2,fma")]` function for [`Avx2`], and plainly for
//! [`Portable`] ([`Isa::detect`] says which one may run). Both implementations give the same
//! bits for every operation (IEEE arithmetic, and min/max defined as `a < b ? a : b`, which
//! is what the AVX2 instructions do with NaN too), so the choice changes speed, not results.
//!
//! This module depends on nothing but `std::arch`.

#[cfg(target_arch = "x86_64")]
mod avx2;
mod portable;

#[cfg(target_arch = "x86_64")]
pub use avx2::Avx2;
pub use portable::Portable;

/// The instruction sets the SIMD code has paths for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Isa {
    /// x86-64 with AVX2 and FMA.
    Avx2,
    /// Plain Rust (whatever the compiler makes of eight-element arrays).
    Portable,
}

impl Isa {
    /// The best instruction set this CPU supports (checked at run time).
    pub fn detect() -> Isa {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            return Isa::Avx2;
        }
        Isa::Portable
    }
}

/// Eight f32 lanes and their comparison masks.
///
/// # Safety
/// Implementations may only be used where their instruction set is available: an
/// implementor for an extension (AVX2) must only be reached through [`Isa::detect`].
pub unsafe trait F32x8: Copy {
    /// A lane mask (all ones = true).
    type Mask: Copy;
    fn splat(v: f32) -> Self;
    fn load(a: &[f32; 8]) -> Self;
    fn to_array(self) -> [f32; 8];
    fn add(self, o: Self) -> Self;
    fn sub(self, o: Self) -> Self;
    fn mul(self, o: Self) -> Self;
    fn div(self, o: Self) -> Self;
    /// `self < o ? self : o` per lane.
    fn min(self, o: Self) -> Self;
    /// `self > o ? self : o` per lane.
    fn max(self, o: Self) -> Self;
    fn abs(self) -> Self;
    fn lt(self, o: Self) -> Self::Mask;
    fn le(self, o: Self) -> Self::Mask;
    fn gt(self, o: Self) -> Self::Mask;
    fn ge(self, o: Self) -> Self::Mask;
    /// Not equal, ordered (false when either lane is NaN).
    fn ne(self, o: Self) -> Self::Mask;
    fn and(a: Self::Mask, b: Self::Mask) -> Self::Mask;
    /// Bit i is lane i's mask.
    fn bits(m: Self::Mask) -> u32;
}

/// `a x b`, componentwise over lanes, in glam's order of operations (so a lane gives the bits
/// `glam::Vec3::cross` gives).
#[inline(always)]
pub fn cross<S: F32x8>(a: [S; 3], b: [S; 3]) -> [S; 3] {
    [
        a[1].mul(b[2]).sub(b[1].mul(a[2])),
        a[2].mul(b[0]).sub(b[2].mul(a[0])),
        a[0].mul(b[1]).sub(b[0].mul(a[1])),
    ]
}

/// `a . b` in glam's order of operations.
#[inline(always)]
pub fn dot<S: F32x8>(a: [S; 3], b: [S; 3]) -> S {
    a[0].mul(b[0]).add(a[1].mul(b[1])).add(a[2].mul(b[2]))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Both implementations agree bit for bit, NaN and infinities included.
    #[test]
    fn implementations_agree() {
        let vals = [
            0.0f32,
            -0.0,
            1.5,
            -2.25,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            1e-38,
        ];
        let a: [f32; 8] = vals;
        let mut b = vals;
        b.rotate_left(3);
        fn run<S: F32x8>(a: &[f32; 8], b: &[f32; 8]) -> Vec<u32> {
            let (x, y) = (S::load(a), S::load(b));
            let mut out = Vec::new();
            for v in [
                x.add(y),
                x.sub(y),
                x.mul(y),
                x.div(y),
                x.min(y),
                x.max(y),
                x.abs(),
            ] {
                out.extend(v.to_array().map(f32::to_bits));
            }
            for m in [x.lt(y), x.le(y), x.gt(y), x.ge(y), x.ne(y)] {
                out.push(S::bits(m));
            }
            out.push(S::bits(S::and(x.lt(y), x.ne(y))));
            out
        }
        let p = run::<Portable>(&a, &b);
        #[cfg(target_arch = "x86_64")]
        if Isa::detect() == Isa::Avx2 {
            #[target_feature(enable = "avx2,fma")]
            fn avx(a: &[f32; 8], b: &[f32; 8]) -> Vec<u32> {
                run::<Avx2>(a, b)
            }
            // SAFETY: AVX2 and FMA were detected.
            assert_eq!(p, unsafe { avx(&a, &b) });
        }
        assert_eq!(p.len(), 7 * 8 + 6);
    }
}
