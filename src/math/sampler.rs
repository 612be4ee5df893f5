//! Deterministic random numbers: every value is a pure function of
//! (seed, pixel, sample index, dimension), so an image is bit-identical for any thread count
//! and any single sample can be replayed.
//!
//! Two kinds of stream:
//! - `Independent`: a hash of (seed, pixel, sample, dimension); i.i.d. uniform numbers.
//! - `Sobol` (the default for rendering): the first two dimensions of the Sobol sequence,
//!   Owen-scrambled and index-shuffled per (pixel, dimension pair) with the hash-based
//!   nested uniform scrambling of Burley 2020 ("Practical Hash-based Owen Scrambling",
//!   JCGT 9(4)). Each 2-D pair of dimensions is a (0,2)-sequence over the pixel's samples, so
//!   it is stratified at every power of two; every point is still uniformly distributed, so
//!   estimates stay unbiased. Pairs are padded independently (no high-dimensional Sobol
//!   matrices needed).

use super::simd::U32s;

/// A 32-bit integer hash with good avalanche (the "lowbias32" constants of Chris Wellons'
/// hash prospector).
#[inline]
pub fn hash_u32(x: u32) -> u32 {
    hash_lanes(x)
}

/// [`hash_u32`] of every lane.
#[inline(always)]
pub fn hash_lanes<U: U32s>(x: U) -> U {
    let x = x.xor(x.shr::<16>()).mul(U::splat(0x7feb_352d));
    let x = x.xor(x.shr::<15>()).mul(U::splat(0x846c_a68b));
    x.xor(x.shr::<16>())
}

/// Hash of several words, order-sensitive.
#[inline]
pub fn hash_combine(seed: u32, v: u32) -> u32 {
    hash_combine_lanes(seed, v)
}

/// [`hash_combine`] of every lane.
#[inline(always)]
pub fn hash_combine_lanes<U: U32s>(seed: U, v: U) -> U {
    hash_combine_mixed(seed, combine_mix(seed), v)
}

/// The part of [`hash_combine`] that depends on the seed alone, `0x9e3779b9 + (seed << 6) +
/// (seed >> 2)` (wrapping), so that a stream hashing many words with one seed forms it once.
#[inline(always)]
pub fn combine_mix<U: U32s>(seed: U) -> U {
    U::splat(0x9e37_79b9)
        .add(seed.shl::<6>())
        .add(seed.shr::<2>())
}

/// [`hash_combine`] with `mix = combine_mix(seed)` at hand (wrapping addition is associative,
/// so the bits are the same).
#[inline(always)]
pub fn hash_combine_mixed<U: U32s>(seed: U, mix: U, v: U) -> U {
    hash_lanes(seed.xor(v.add(mix)))
}

/// A u32 mapped to [0, 1): the top 24 bits, so the result is never 1.0.
#[inline]
pub fn u32_to_unit(x: u32) -> f32 {
    (x >> 8) as f32 * crate::math::simd::UNIT_24
}

/// Which stream a [`Sampler`] draws.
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
pub enum SamplerKind {
    Independent,
    #[default]
    Sobol,
}

/// Second dimension of the Sobol sequence (direction numbers v_{k+1} = v_k ^ (v_k >> 1)),
/// bit by bit: the reference for the table-driven [`sobol_dim1`].
pub const fn sobol_dim1_bitwise(mut i: u32) -> u32 {
    let mut v = 1u32 << 31;
    let mut r = 0;
    while i != 0 {
        if i & 1 != 0 {
            r ^= v;
        }
        i >>= 1;
        v ^= v >> 1;
    }
    r
}

/// The generator matrix is linear over GF(2), so the value of an index is the XOR of the
/// values of its four bytes: one table of 256 entries per byte position.
const SOBOL1_TABLES: [[u32; 256]; 4] = {
    let mut t = [[0u32; 256]; 4];
    let mut b = 0;
    while b < 4 {
        let mut i = 0;
        while i < 256 {
            t[b][i] = sobol_dim1_bitwise((i as u32) << (8 * b));
            i += 1;
        }
        b += 1;
    }
    t
};

/// `sobol_dim1(i).reverse_bits()`, computed directly: bit j of the reversed direction number
/// v_k is C(k, j) mod 2 (v_k = (1 + x)^k over GF(2) in reversed bits), which is 1 exactly when
/// the bits of j are a subset of those of k (Lucas), so the reversed value is the subset
/// transform "XOR over all supersets" of the index's bits: five shift-mask-XOR steps, no
/// tables (so it vectorises).
#[inline(always)]
fn sobol_dim1_reversed<U: U32s>(i: U) -> U {
    let y = i.xor(i.shr::<1>().and(U::splat(0x5555_5555)));
    let y = y.xor(y.shr::<2>().and(U::splat(0x3333_3333)));
    let y = y.xor(y.shr::<4>().and(U::splat(0x0f0f_0f0f)));
    let y = y.xor(y.shr::<8>().and(U::splat(0x00ff_00ff)));
    y.xor(y.shr::<16>().and(U::splat(0x0000_ffff)))
}

/// Second dimension of the Sobol sequence.
#[inline]
pub fn sobol_dim1(i: u32) -> u32 {
    SOBOL1_TABLES[0][(i & 0xff) as usize]
        ^ SOBOL1_TABLES[1][((i >> 8) & 0xff) as usize]
        ^ SOBOL1_TABLES[2][((i >> 16) & 0xff) as usize]
        ^ SOBOL1_TABLES[3][(i >> 24) as usize]
}

/// The hash-based Laine-Karras permutation (Burley 2020, with Vegdahl's constants): an
/// approximately nested-uniform scramble of the bits above each bit.
#[inline(always)]
fn laine_karras<U: U32s>(x: U, seed: U) -> U {
    let x = x.add(seed);
    let x = x.xor(x.mul(U::splat(0x6c50_b47c)));
    let x = x.xor(x.mul(U::splat(0xb82f_1e52)));
    let x = x.xor(x.mul(U::splat(0xc7af_e638)));
    x.xor(x.mul(U::splat(0x8d22_f6e6)))
}

/// Owen scrambling of a 32-bit fixed-point value in [0, 1).
#[inline]
pub fn owen_scramble(x: u32, seed: u32) -> u32 {
    laine_karras(x.reverse_bits(), seed).reverse_bits()
}

/// The stream for one (pixel, sample), consumed dimension by dimension.
///
/// Every number is `hash_combine(base, dim)` and, for Sobol, the sample index; so the stream
/// keeps what depends on the pixel and the sample alone, formed once: `base` (the key of an
/// independent stream, the pixel key of a Sobol one: independent of the sample index),
/// `combine_mix(base)`, and the sample index bit-reversed.
#[derive(Clone, Debug)]
pub struct Sampler {
    kind: SamplerKind,
    base: u32,
    mix: u32,
    sample_rev: u32,
    dim: u32,
}

impl Sampler {
    /// An independent stream.
    pub fn new(seed: u32, pixel: u32, sample: u32) -> Self {
        Self::with_kind(SamplerKind::Independent, seed, pixel, sample)
    }

    pub fn with_kind(kind: SamplerKind, seed: u32, pixel: u32, sample: u32) -> Self {
        let pixel_key = hash_combine(hash_u32(seed), pixel);
        let base = match kind {
            SamplerKind::Independent => hash_combine(pixel_key, sample),
            SamplerKind::Sobol => pixel_key,
        };
        Sampler {
            kind,
            base,
            mix: combine_mix(base),
            sample_rev: sample.reverse_bits(),
            dim: 0,
        }
    }

    #[cfg(test)]
    fn sobol_index(&self, dim: u32) -> (u32, u32) {
        sobol_index(self.base, self.mix, self.sample_rev, dim)
    }

    #[cfg(test)]
    fn sobol_x(&self, dim: u32) -> u32 {
        sobol_x(self.base, self.mix, self.sample_rev, dim)
    }

    #[cfg(test)]
    fn sobol_pair(&self, dim: u32) -> (u32, u32) {
        sobol_pair(self.base, self.mix, self.sample_rev, dim)
    }

    /// The stream's kind and state (base, mix, reversed sample index, next dimension), for
    /// drawing many streams' numbers at once ([`draw_1d`], [`draw_2d`]).
    #[inline]
    pub fn state(&self) -> (SamplerKind, [u32; 4]) {
        (self.kind, [self.base, self.mix, self.sample_rev, self.dim])
    }

    /// Move past `n` dimensions drawn elsewhere (by [`draw_1d`] / [`draw_2d`]).
    #[inline]
    pub fn skip(&mut self, n: u32) {
        self.dim += n;
    }

    /// Restart at a given dimension (for replaying a sample from a known point).
    pub fn set_dimension(&mut self, dim: u32) {
        self.dim = dim;
    }

    #[inline]
    pub fn next_1d(&mut self) -> f32 {
        let v = draw_1d(self.kind, self.base, self.mix, self.sample_rev, self.dim);
        self.dim += 1;
        u32_to_unit(v)
    }

    #[inline]
    pub fn next_2d(&mut self) -> glam::Vec2 {
        let (x, y) = draw_2d(self.kind, self.base, self.mix, self.sample_rev, self.dim);
        self.dim += 2;
        glam::Vec2::new(u32_to_unit(x), u32_to_unit(y))
    }
}

/// The shuffled sample index and the scramble key of the dimension pair at `dim`, from the
/// pixel key, its [`combine_mix`] and the bit-reversed sample index.
#[inline(always)]
fn sobol_index<U: U32s>(pixel_key: U, mix: U, sample_rev: U, dim: U) -> (U, U) {
    let k = hash_combine_mixed(pixel_key, mix, dim);
    let index = laine_karras(sample_rev, k).reverse_bits();
    (index, k)
}

/// First coordinate of the pair at `dim` (a scrambled van der Corput point):
/// `owen_scramble(index.reverse_bits(), ..)`, whose two reversals cancel.
#[inline(always)]
fn sobol_x<U: U32s>(pixel_key: U, mix: U, sample_rev: U, dim: U) -> U {
    let (index, k) = sobol_index(pixel_key, mix, sample_rev, dim);
    laine_karras(index, hash_lanes(k.xor(U::splat(0x5bd1_e995)))).reverse_bits()
}

/// The Sobol point of the dimension pair at `dim`, both coordinates as fixed point:
/// `owen_scramble` of `index.reverse_bits()` and of `sobol_dim1(index)`, with the reversals
/// folded into the operands.
#[inline(always)]
fn sobol_pair<U: U32s>(pixel_key: U, mix: U, sample_rev: U, dim: U) -> (U, U) {
    let (index, k) = sobol_index(pixel_key, mix, sample_rev, dim);
    let x = laine_karras(index, hash_lanes(k.xor(U::splat(0x5bd1_e995)))).reverse_bits();
    let ky = hash_lanes(k.xor(U::splat(0x27d4_eb2f)));
    let y = laine_karras(sobol_dim1_reversed(index), ky).reverse_bits();
    (x, y)
}

/// What [`Sampler::next_1d`] draws at dimension `dim`, as fixed point (see [`u32_to_unit`]),
/// for one stream or several lanes of streams (their [`Sampler::state`]s: base, mix,
/// reversed sample index, dimension) at once.
#[inline(always)]
pub fn draw_1d<U: U32s>(kind: SamplerKind, base: U, mix: U, sample_rev: U, dim: U) -> U {
    match kind {
        SamplerKind::Independent => hash_combine_mixed(base, mix, dim),
        SamplerKind::Sobol => sobol_x(base, mix, sample_rev, dim),
    }
}

/// What [`Sampler::next_2d`] draws at dimension `dim`, like [`draw_1d`].
#[inline(always)]
pub fn draw_2d<U: U32s>(kind: SamplerKind, base: U, mix: U, sample_rev: U, dim: U) -> (U, U) {
    match kind {
        SamplerKind::Independent => (
            hash_combine_mixed(base, mix, dim),
            hash_combine_mixed(base, mix, dim.add(U::splat(1))),
        ),
        SamplerKind::Sobol => sobol_pair(base, mix, sample_rev, dim),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deterministic_and_uniform() {
        let mut a = Sampler::new(7, 123, 4);
        let mut b = Sampler::new(7, 123, 4);
        let mut sum = 0.0f64;
        let n = 100_000;
        for _ in 0..n {
            let x = a.next_1d();
            assert_eq!(x, b.next_1d());
            assert!((0.0..1.0).contains(&x));
            sum += x as f64;
        }
        assert!((sum / n as f64 - 0.5).abs() < 0.005);
        assert_ne!(
            Sampler::new(7, 123, 5).next_1d(),
            Sampler::new(7, 123, 4).next_1d()
        );
    }

    /// Both streams draw what their definitions say, spelled out with the one-word functions
    /// (and `hash_combine` written out), whatever the stream keeps precomputed.
    #[test]
    fn streams_follow_their_definitions() {
        let hc = |s: u32, v: u32| {
            hash_u32(
                s ^ v
                    .wrapping_add(0x9e37_79b9)
                    .wrapping_add(s << 6)
                    .wrapping_add(s >> 2),
            )
        };
        for (seed, pixel, sample) in [(0u32, 0u32, 0u32), (9, 4321, 77), (3, 90_001, 255)] {
            let pk = hc(hash_u32(seed), pixel);
            let mut ind = Sampler::new(seed, pixel, sample);
            let mut sob = Sampler::with_kind(SamplerKind::Sobol, seed, pixel, sample);
            for dim in (0..24).step_by(3) {
                let key = hc(pk, sample);
                assert_eq!(ind.next_1d(), u32_to_unit(hc(key, dim)));
                let v = ind.next_2d();
                let want = (hc(key, dim + 1), hc(key, dim + 2));
                assert_eq!((v.x, v.y), (u32_to_unit(want.0), u32_to_unit(want.1)));
                let index_at = |d: u32| (owen_scramble(sample, hc(pk, d)), hc(pk, d));
                let (index, k) = index_at(dim);
                let x = owen_scramble(index.reverse_bits(), hash_u32(k ^ 0x5bd1_e995));
                assert_eq!(sob.next_1d(), u32_to_unit(x));
                let (index, k) = index_at(dim + 1);
                let x = owen_scramble(index.reverse_bits(), hash_u32(k ^ 0x5bd1_e995));
                let y = owen_scramble(sobol_dim1(index), hash_u32(k ^ 0x27d4_eb2f));
                let v = sob.next_2d();
                assert_eq!((v.x, v.y), (u32_to_unit(x), u32_to_unit(y)));
            }
        }
    }

    #[test]
    fn sobol_table_matches_bitwise() {
        for i in [0u32, 1, 2, 3, 255, 256, 12345, 0xdead_beef, u32::MAX] {
            assert_eq!(sobol_dim1(i), sobol_dim1_bitwise(i));
            assert_eq!(sobol_dim1_reversed(i), sobol_dim1_bitwise(i).reverse_bits());
        }
        // The folded reversals give the definition's bits.
        let s = Sampler::with_kind(SamplerKind::Sobol, 9, 4321, 77);
        for dim in [0u32, 2, 7, 40] {
            let (index, k) = s.sobol_index(dim);
            let x = owen_scramble(index.reverse_bits(), hash_u32(k ^ 0x5bd1_e995));
            let y = owen_scramble(sobol_dim1(index), hash_u32(k ^ 0x27d4_eb2f));
            assert_eq!(s.sobol_pair(dim), (x, y));
            assert_eq!(s.sobol_x(dim), x);
        }
        // The first points of the sequence's second dimension: 0, 1/2, 3/4, 1/4.
        let f: Vec<f64> = (0..4)
            .map(|i| sobol_dim1(i) as f64 / 4294967296.0)
            .collect();
        assert_eq!(f, vec![0.0, 0.5, 0.75, 0.25]);
    }

    /// Lanes of streams draw what each stream draws alone, for both kinds, and the direct
    /// reversed second dimension equals the bitwise definition everywhere we look.
    #[test]
    fn lanes_draw_what_each_stream_draws() {
        for i in (0..200_000u32).map(|i| i.wrapping_mul(0x9e37_79b9)) {
            assert_eq!(
                sobol_dim1_reversed(i),
                sobol_dim1_bitwise(i).reverse_bits(),
                "{i}"
            );
        }
        for kind in [SamplerKind::Independent, SamplerKind::Sobol] {
            let st: Vec<[u32; 4]> = (0..64)
                .map(|k| {
                    let mut s = Sampler::with_kind(kind, 5, 1000 + 37 * k, k % 7);
                    s.skip(k % 11);
                    s.state().1
                })
                .collect();
            let col = |c: usize| st.iter().map(|s| s[c]).collect::<Vec<u32>>();
            let (base, mix, smp, dim) = (col(0), col(1), col(2), col(3));
            fn lanes<U: crate::math::simd::U32s>(kind: SamplerKind, c: [&[u32]; 4]) -> Vec<u32> {
                let mut out = vec![0; 3 * c[0].len()];
                for l in (0..c[0].len()).step_by(U::LANES) {
                    let [k, p, s, d] = c.map(|v| U::load(&v[l..]));
                    draw_1d(kind, k, p, s, d).store(&mut out[l..]);
                    let (x, y) = draw_2d(kind, k, p, s, d);
                    x.store(&mut out[c[0].len() + l..]);
                    y.store(&mut out[2 * c[0].len() + l..]);
                }
                out
            }
            let c = [&base[..], &mix, &smp, &dim];
            let want = lanes::<u32>(kind, c);
            for (i, s) in st.iter().enumerate() {
                let mut smp = Sampler::with_kind(kind, 0, 0, 0);
                (smp.base, smp.mix, smp.sample_rev, smp.dim) = (s[0], s[1], s[2], s[3]);
                assert_eq!(u32_to_unit(want[i]), smp.clone().next_1d());
                let v = smp.next_2d();
                assert_eq!(
                    (u32_to_unit(want[64 + i]), u32_to_unit(want[128 + i])),
                    (v.x, v.y)
                );
            }
            assert_eq!(lanes::<crate::math::simd::PortableU>(kind, c), want);
            #[cfg(target_arch = "x86_64")]
            if crate::math::simd::Isa::detect() == crate::math::simd::Isa::Avx2 {
                #[target_feature(enable = "avx2,fma")]
                fn avx(kind: SamplerKind, c: [&[u32]; 4]) -> Vec<u32> {
                    lanes::<crate::math::simd::Avx2U>(kind, c)
                }
                // SAFETY: AVX2 and FMA were detected.
                assert_eq!(unsafe { avx(kind, c) }, want);
            }
        }
    }

    #[test]
    fn sobol_pairs_are_stratified_and_uniform() {
        // 2-D stratification: 256 points of one pair hit each of the 16x16 cells exactly once
        // (a (0,2)-sequence stays one after Owen scrambling), for several pixels and pairs.
        for pixel in [0u32, 17, 90_001] {
            for skip in [0u32, 3, 10] {
                let mut cells = [0u32; 256];
                for s in 0..256 {
                    let mut smp = Sampler::with_kind(SamplerKind::Sobol, 3, pixel, s);
                    smp.set_dimension(skip);
                    let u = smp.next_2d();
                    assert!((0.0..1.0).contains(&u.x) && (0.0..1.0).contains(&u.y));
                    cells[(u.y * 16.0) as usize * 16 + (u.x * 16.0) as usize] += 1;
                }
                assert!(
                    cells.iter().all(|&c| c == 1),
                    "pixel {pixel} dim {skip}: {cells:?}"
                );
            }
        }
        // Across pixels the points are independent scrambles: the mean over many pixels of
        // one sample's value is 1/2.
        let n = 20_000;
        let mean: f64 = (0..n)
            .map(|p| Sampler::with_kind(SamplerKind::Sobol, 1, p, 0).next_1d() as f64)
            .sum::<f64>()
            / n as f64;
        assert!((mean - 0.5).abs() < 0.01, "{mean}");
    }
}
