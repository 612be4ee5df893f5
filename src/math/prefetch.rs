//! Cache prefetch hints: ask for the cache line that holds a value some time before it is
//! read, so that the misses of independent lookups (the texels of the next paths in a
//! wavefront batch, say) overlap instead of coming one after another. A hint never faults and
//! never changes a result; on targets without one it does nothing.

/// Ask for the cache line holding `*r`.
#[inline(always)]
pub fn prefetch<T>(r: &T) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: `_mm_prefetch` is SSE (always present on x86_64) and never faults; the address
    // comes from a reference.
    unsafe {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        _mm_prefetch::<_MM_HINT_T0>(r as *const T as *const i8)
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = r;
}
