//! Deterministic random numbers: every value is a pure function of
//! (seed, pixel, sample index, dimension), so an image is bit-identical for any thread count
//! and any single sample can be replayed.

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
    hash_u32(seed ^ v.wrapping_add(0x9e37_79b9).wrapping_add(seed << 6).wrapping_add(seed >> 2))
}

/// A u32 mapped to [0, 1): the top 24 bits, so the result is never 1.0.
#[inline]
pub fn u32_to_unit(x: u32) -> f32 {
    (x >> 8) as f32 * (1.0 / 16_777_216.0)
}

/// The independent sampler: the stream for one (pixel, sample), consumed dimension by
/// dimension.
#[derive(Clone, Debug)]
pub struct Sampler {
    key: u32,
    dim: u32,
}

impl Sampler {
    pub fn new(seed: u32, pixel: u32, sample: u32) -> Self {
        let key = hash_combine(hash_combine(hash_u32(seed), pixel), sample);
        Sampler { key, dim: 0 }
    }

    /// Restart at a given dimension (for replaying a sample from a known point).
    pub fn set_dimension(&mut self, dim: u32) {
        self.dim = dim;
    }

    #[inline]
    pub fn next_1d(&mut self) -> f32 {
        let v = u32_to_unit(hash_combine(self.key, self.dim));
        self.dim += 1;
        v
    }

    #[inline]
    pub fn next_2d(&mut self) -> glam::Vec2 {
        let x = self.next_1d();
        glam::Vec2::new(x, self.next_1d())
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
        assert_ne!(Sampler::new(7, 123, 5).next_1d(), Sampler::new(7, 123, 4).next_1d());
    }
}
