//! Eight f32 lanes behind one small trait ([`F32x8`]), and integer lanes behind another
//! ([`U32s`], which plain `u32` implements too, so integer code such as the sampler's hashes
//! is written once for one stream and for eight), with an AVX2 implementation chosen at run
//! time and a portable one that runs everywhere. Code that wants SIMD is written once,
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
pub use avx2::{Avx2, Avx2U};
pub use portable::{Portable, PortableU};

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
    fn or(a: Self::Mask, b: Self::Mask) -> Self::Mask;
    /// `a and not b`.
    fn and_not(a: Self::Mask, b: Self::Mask) -> Self::Mask;
    /// Bit i is lane i's mask.
    fn bits(m: Self::Mask) -> u32;
    /// IEEE square root per lane.
    fn sqrt(self) -> Self;
    /// `m ? a : b` per lane.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
}

/// Unsigned 32-bit integers with wrapping arithmetic: one (`u32`) or several lanes.
///
/// # Safety
/// As for [`F32x8`]: an implementor for an extension may only be reached through
/// [`Isa::detect`].
pub unsafe trait U32s: Copy {
    /// Number of lanes.
    const LANES: usize;
    fn splat(v: u32) -> Self;
    /// Lanes from a slice of at least `LANES` values.
    fn load(a: &[u32]) -> Self;
    /// Store into a slice of at least `LANES` values.
    fn store(self, a: &mut [u32]);
    fn add(self, o: Self) -> Self;
    /// The low 32 bits of the product.
    fn mul(self, o: Self) -> Self;
    fn xor(self, o: Self) -> Self;
    fn and(self, o: Self) -> Self;
    fn shr<const N: i32>(self) -> Self;
    fn shl<const N: i32>(self) -> Self;
    fn reverse_bits(self) -> Self;
    /// Store each lane's top 24 bits as a float in [0, 1), `(v >> 8) as f32 * 2^-24`
    /// (exact: a 24-bit integer and a power of two), into a slice of at least `LANES`.
    fn store_unit(self, a: &mut [f32]);
}

// SAFETY: plain Rust.
unsafe impl U32s for u32 {
    const LANES: usize = 1;
    #[inline(always)]
    fn splat(v: u32) -> Self {
        v
    }
    #[inline(always)]
    fn load(a: &[u32]) -> Self {
        a[0]
    }
    #[inline(always)]
    fn store(self, a: &mut [u32]) {
        a[0] = self;
    }
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        self.wrapping_add(o)
    }
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        self.wrapping_mul(o)
    }
    #[inline(always)]
    fn xor(self, o: Self) -> Self {
        self ^ o
    }
    #[inline(always)]
    fn and(self, o: Self) -> Self {
        self & o
    }
    #[inline(always)]
    fn shr<const N: i32>(self) -> Self {
        self >> N
    }
    #[inline(always)]
    fn shl<const N: i32>(self) -> Self {
        self << N
    }
    #[inline(always)]
    fn reverse_bits(self) -> Self {
        u32::reverse_bits(self)
    }
    #[inline(always)]
    fn store_unit(self, a: &mut [f32]) {
        a[0] = (self >> 8) as f32 * UNIT_24;
    }
}

/// 2^-24: the step of the floats [`U32s::store_unit`] makes.
pub const UNIT_24: f32 = 1.0 / 16_777_216.0;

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
                x.sqrt(),
                S::select(x.lt(y), x, y),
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
        assert_eq!(p.len(), 9 * 8 + 6);
    }

    /// The integer lanes agree with `u32`, lane by lane.
    #[test]
    fn integer_lanes_agree_with_u32() {
        let a: [u32; 8] = [
            0,
            1,
            0x8000_0000,
            0xdead_beef,
            u32::MAX,
            12345,
            0x0f0f_1234,
            7,
        ];
        let b: [u32; 8] = [
            3,
            0x9e37_79b9,
            2,
            0xffff_0000,
            1,
            0x7feb_352d,
            99,
            0x8000_0001,
        ];
        fn run<U: U32s>(a: &[u32; 8], b: &[u32; 8]) -> Vec<u32> {
            let mut out = vec![0; 8 * 8];
            for (k, chunk) in out.chunks_mut(8).enumerate() {
                for l in (0..8).step_by(U::LANES) {
                    let (x, y) = (U::load(&a[l..]), U::load(&b[l..]));
                    let v = match k {
                        0 => x.add(y),
                        1 => x.mul(y),
                        2 => x.xor(y),
                        3 => x.and(y),
                        4 => x.shr::<5>(),
                        5 => x.shl::<7>(),
                        6 => x.reverse_bits(),
                        _ => y.reverse_bits().xor(x.shr::<16>()),
                    };
                    v.store(&mut chunk[l..]);
                }
            }
            out
        }
        let scalar = run::<u32>(&a, &b);
        assert_eq!(run::<PortableU>(&a, &b), scalar);
        // The unit floats: the top 24 bits over 2^24, exactly.
        fn units<U: U32s>(a: &[u32; 8]) -> [u32; 8] {
            let mut out = [0.0f32; 8];
            for l in (0..8).step_by(U::LANES) {
                U::load(&a[l..]).store_unit(&mut out[l..]);
            }
            out.map(f32::to_bits)
        }
        let unit = units::<u32>(&a);
        for (x, u) in a.iter().zip(unit) {
            assert_eq!(f32::from_bits(u) as f64, (x >> 8) as f64 / 16_777_216.0);
        }
        assert_eq!(units::<PortableU>(&a), unit);
        #[cfg(target_arch = "x86_64")]
        if Isa::detect() == Isa::Avx2 {
            #[target_feature(enable = "avx2,fma")]
            fn avx(a: &[u32; 8], b: &[u32; 8]) -> (Vec<u32>, [u32; 8]) {
                (run::<Avx2U>(a, b), units::<Avx2U>(a))
            }
            // SAFETY: AVX2 and FMA were detected.
            assert_eq!(unsafe { avx(&a, &b) }, (scalar, unit));
        }
    }
}
