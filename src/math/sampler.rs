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

/// A 32-bit integer hash with good avalanche (the "lowbias32" constants of Chris Wellons'
/// hash prospector).
#[inline]
pub fn hash_u32(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb_352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846c_a68b);
    x ^= x >> 16;
    x
}

/// Hash of several words, order-sensitive.
#[inline]
pub fn hash_combine(seed: u32, v: u32) -> u32 {
    hash_u32(
        seed ^ v
            .wrapping_add(0x9e37_79b9)
            .wrapping_add(seed << 6)
            .wrapping_add(seed >> 2),
    )
}

/// A u32 mapped to [0, 1): the top 24 bits, so the result is never 1.0.
#[inline]
pub fn u32_to_unit(x: u32) -> f32 {
    (x >> 8) as f32 * (1.0 / 16_777_216.0)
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
#[inline]
fn laine_karras(mut x: u32, seed: u32) -> u32 {
    x = x.wrapping_add(seed);
    x ^= x.wrapping_mul(0x6c50_b47c);
    x ^= x.wrapping_mul(0xb82f_1e52);
    x ^= x.wrapping_mul(0xc7af_e638);
    x ^= x.wrapping_mul(0x8d22_f6e6);
    x
}

/// Owen scrambling of a 32-bit fixed-point value in [0, 1).
#[inline]
pub fn owen_scramble(x: u32, seed: u32) -> u32 {
    laine_karras(x.reverse_bits(), seed).reverse_bits()
}

/// The stream for one (pixel, sample), consumed dimension by dimension.
#[derive(Clone, Debug)]
pub struct Sampler {
    kind: SamplerKind,
    key: u32,
    /// Per-pixel key of the Sobol stream (independent of the sample index).
    pixel_key: u32,
    sample: u32,
    dim: u32,
}

impl Sampler {
    /// An independent stream.
    pub fn new(seed: u32, pixel: u32, sample: u32) -> Self {
        Self::with_kind(SamplerKind::Independent, seed, pixel, sample)
    }

    pub fn with_kind(kind: SamplerKind, seed: u32, pixel: u32, sample: u32) -> Self {
        let pixel_key = hash_combine(hash_u32(seed), pixel);
        let key = hash_combine(pixel_key, sample);
        Sampler {
            kind,
            key,
            pixel_key,
            sample,
            dim: 0,
        }
    }

    /// The shuffled sample index and the scramble key of the dimension pair at `dim`.
    #[inline]
    fn sobol_index(&self, dim: u32) -> (u32, u32) {
        let k = hash_combine(self.pixel_key, dim);
        (owen_scramble(self.sample, k), k)
    }

    /// First coordinate of the pair at `dim` (a scrambled van der Corput point).
    #[inline]
    fn sobol_x(&self, dim: u32) -> u32 {
        let (index, k) = self.sobol_index(dim);
        owen_scramble(index.reverse_bits(), hash_u32(k ^ 0x5bd1_e995))
    }

    /// The Sobol point of dimension pair starting at `dim`, both coordinates as fixed point.
    #[inline]
    fn sobol_pair(&self, dim: u32) -> (u32, u32) {
        let (index, k) = self.sobol_index(dim);
        let x = owen_scramble(index.reverse_bits(), hash_u32(k ^ 0x5bd1_e995));
        let y = owen_scramble(sobol_dim1(index), hash_u32(k ^ 0x27d4_eb2f));
        (x, y)
    }

    /// Restart at a given dimension (for replaying a sample from a known point).
    pub fn set_dimension(&mut self, dim: u32) {
        self.dim = dim;
    }

    #[inline]
    pub fn next_1d(&mut self) -> f32 {
        let v = match self.kind {
            SamplerKind::Independent => hash_combine(self.key, self.dim),
            SamplerKind::Sobol => self.sobol_x(self.dim),
        };
        self.dim += 1;
        u32_to_unit(v)
    }

    #[inline]
    pub fn next_2d(&mut self) -> glam::Vec2 {
        match self.kind {
            SamplerKind::Independent => {
                let x = self.next_1d();
                glam::Vec2::new(x, self.next_1d())
            }
            SamplerKind::Sobol => {
                let (x, y) = self.sobol_pair(self.dim);
                self.dim += 2;
                glam::Vec2::new(u32_to_unit(x), u32_to_unit(y))
            }
        }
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

    #[test]
    fn sobol_table_matches_bitwise() {
        for i in [0u32, 1, 2, 3, 255, 256, 12345, 0xdead_beef, u32::MAX] {
            assert_eq!(sobol_dim1(i), sobol_dim1_bitwise(i));
        }
        // The first points of the sequence's second dimension: 0, 1/2, 3/4, 1/4.
        let f: Vec<f64> = (0..4)
            .map(|i| sobol_dim1(i) as f64 / 4294967296.0)
            .collect();
        assert_eq!(f, vec![0.0, 0.5, 0.75, 0.25]);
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
