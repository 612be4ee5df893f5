//! The AVX2 implementation of [`F32x8`]: one `__m256` register.

use super::{F32x8, U32s};
use std::arch::x86_64::*;

#[derive(Clone, Copy, Debug)]
pub struct Avx2(__m256);

// SAFETY: every method is an AVX instruction; the trait's contract restricts its use to
// functions compiled with AVX2 enabled, reached after `Isa::detect` found it. The intrinsics
// are inlined into those callers, hence `#[inline(always)]` everywhere.
unsafe impl F32x8 for Avx2 {
    type Mask = __m256;
    #[inline(always)]
    fn splat(v: f32) -> Self {
        Avx2(unsafe { _mm256_set1_ps(v) })
    }
    #[inline(always)]
    fn load(a: &[f32; 8]) -> Self {
        Avx2(unsafe { _mm256_loadu_ps(a.as_ptr()) })
    }
    #[inline(always)]
    fn to_array(self) -> [f32; 8] {
        let mut a = [0.0; 8];
        unsafe { _mm256_storeu_ps(a.as_mut_ptr(), self.0) };
        a
    }
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Avx2(unsafe { _mm256_add_ps(self.0, o.0) })
    }
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Avx2(unsafe { _mm256_sub_ps(self.0, o.0) })
    }
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        Avx2(unsafe { _mm256_mul_ps(self.0, o.0) })
    }
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        Avx2(unsafe { _mm256_div_ps(self.0, o.0) })
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        // vminps returns the second operand unless the first is smaller: a < b ? a : b.
        Avx2(unsafe { _mm256_min_ps(self.0, o.0) })
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        Avx2(unsafe { _mm256_max_ps(self.0, o.0) })
    }
    #[inline(always)]
    fn abs(self) -> Self {
        Avx2(unsafe { _mm256_andnot_ps(_mm256_set1_ps(-0.0), self.0) })
    }
    #[inline(always)]
    fn lt(self, o: Self) -> __m256 {
        unsafe { _mm256_cmp_ps::<_CMP_LT_OQ>(self.0, o.0) }
    }
    #[inline(always)]
    fn le(self, o: Self) -> __m256 {
        unsafe { _mm256_cmp_ps::<_CMP_LE_OQ>(self.0, o.0) }
    }
    #[inline(always)]
    fn gt(self, o: Self) -> __m256 {
        unsafe { _mm256_cmp_ps::<_CMP_GT_OQ>(self.0, o.0) }
    }
    #[inline(always)]
    fn ge(self, o: Self) -> __m256 {
        unsafe { _mm256_cmp_ps::<_CMP_GE_OQ>(self.0, o.0) }
    }
    #[inline(always)]
    fn ne(self, o: Self) -> __m256 {
        unsafe { _mm256_cmp_ps::<_CMP_NEQ_OQ>(self.0, o.0) }
    }
    #[inline(always)]
    fn and(a: __m256, b: __m256) -> __m256 {
        unsafe { _mm256_and_ps(a, b) }
    }
    #[inline(always)]
    fn or(a: __m256, b: __m256) -> __m256 {
        unsafe { _mm256_or_ps(a, b) }
    }
    #[inline(always)]
    fn and_not(a: __m256, b: __m256) -> __m256 {
        // vandnps computes (not first) and second.
        unsafe { _mm256_andnot_ps(b, a) }
    }
    #[inline(always)]
    fn bits(m: __m256) -> u32 {
        unsafe { _mm256_movemask_ps(m) as u32 }
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Avx2(unsafe { _mm256_sqrt_ps(self.0) })
    }
    #[inline(always)]
    fn select(m: __m256, a: Self, b: Self) -> Self {
        // vblendvps takes the second source where the mask's sign bit is set.
        Avx2(unsafe { _mm256_blendv_ps(b.0, a.0, m) })
    }
}

/// Eight u32 lanes in one `__m256i`.
#[derive(Clone, Copy, Debug)]
pub struct Avx2U(__m256i);

// SAFETY: as for `Avx2`.
unsafe impl U32s for Avx2U {
    const LANES: usize = 8;
    #[inline(always)]
    fn splat(v: u32) -> Self {
        Avx2U(unsafe { _mm256_set1_epi32(v as i32) })
    }
    #[inline(always)]
    fn load(a: &[u32]) -> Self {
        assert!(a.len() >= 8);
        Avx2U(unsafe { _mm256_loadu_si256(a.as_ptr() as *const __m256i) })
    }
    #[inline(always)]
    fn store(self, a: &mut [u32]) {
        assert!(a.len() >= 8);
        unsafe { _mm256_storeu_si256(a.as_mut_ptr() as *mut __m256i, self.0) }
    }
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Avx2U(unsafe { _mm256_add_epi32(self.0, o.0) })
    }
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        Avx2U(unsafe { _mm256_mullo_epi32(self.0, o.0) })
    }
    #[inline(always)]
    fn xor(self, o: Self) -> Self {
        Avx2U(unsafe { _mm256_xor_si256(self.0, o.0) })
    }
    #[inline(always)]
    fn and(self, o: Self) -> Self {
        Avx2U(unsafe { _mm256_and_si256(self.0, o.0) })
    }
    #[inline(always)]
    fn shr<const N: i32>(self) -> Self {
        Avx2U(unsafe { _mm256_srli_epi32::<N>(self.0) })
    }
    #[inline(always)]
    fn shl<const N: i32>(self) -> Self {
        Avx2U(unsafe { _mm256_slli_epi32::<N>(self.0) })
    }
    #[inline(always)]
    fn reverse_bits(self) -> Self {
        // Reverse the bits of each byte with two nibble lookups, then the bytes of each lane.
        unsafe {
            let rev_nibble = _mm256_setr_epi8(
                0x0, 0x8, 0x4, 0xc, 0x2, 0xa, 0x6, 0xe, 0x1, 0x9, 0x5, 0xd, 0x3, 0xb, 0x7,
                0xf, //
                0x0, 0x8, 0x4, 0xc, 0x2, 0xa, 0x6, 0xe, 0x1, 0x9, 0x5, 0xd, 0x3, 0xb, 0x7, 0xf,
            );
            let low = _mm256_set1_epi8(0x0f);
            let lo = _mm256_and_si256(self.0, low);
            let hi = _mm256_and_si256(_mm256_srli_epi16::<4>(self.0), low);
            let bytes = _mm256_or_si256(
                _mm256_slli_epi16::<4>(_mm256_shuffle_epi8(rev_nibble, lo)),
                _mm256_shuffle_epi8(rev_nibble, hi),
            );
            let swap = _mm256_setr_epi8(
                3, 2, 1, 0, 7, 6, 5, 4, 11, 10, 9, 8, 15, 14, 13, 12, //
                3, 2, 1, 0, 7, 6, 5, 4, 11, 10, 9, 8, 15, 14, 13, 12,
            );
            Avx2U(_mm256_shuffle_epi8(bytes, swap))
        }
    }
    #[inline(always)]
    fn store_unit(self, a: &mut [f32]) {
        assert!(a.len() >= 8);
        unsafe {
            // The shifted lanes are below 2^24: their signed conversion is exact.
            let f = _mm256_cvtepi32_ps(_mm256_srli_epi32::<8>(self.0));
            let v = _mm256_mul_ps(f, _mm256_set1_ps(super::UNIT_24));
            _mm256_storeu_ps(a.as_mut_ptr(), v)
        }
    }
}
