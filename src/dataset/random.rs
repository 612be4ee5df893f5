//! The random numbers of a view: a pure function of (job seed, view index, stream, k), so a
//! view can be re-rendered alone and every shard draws the same numbers for it.

use crate::math::sampler::{hash_combine, u32_to_unit};

/// Streams of a view, one per purpose, so that adding a variation of one kind does not shift
/// the numbers of another.
#[derive(Clone, Copy, Debug)]
pub enum Stream {
    Camera = 1,
    Lighting = 2,
    Materials = 3,
    Split = 4,
    RenderSeed = 5,
    Size = 6,
}

/// The numbers of one (view, stream).
#[derive(Clone, Debug)]
pub struct ViewRng {
    key: u32,
    k: u32,
}

impl ViewRng {
    pub fn new(seed: u32, view: u32, stream: Stream) -> Self {
        ViewRng {
            key: hash_combine(
                hash_combine(hash_combine(0x5eed_da7a, seed), view),
                stream as u32,
            ),
            k: 0,
        }
    }

    /// The next raw 32-bit number.
    pub fn next_u32(&mut self) -> u32 {
        self.k += 1;
        hash_combine(self.key, self.k)
    }

    /// The next number in [0, 1).
    pub fn next(&mut self) -> f32 {
        u32_to_unit(self.next_u32())
    }
}

/// A number in [0, 1) for a (seed, key) pair without a view (e.g. a scene's split).
pub fn unit(seed: u32, key: &str) -> f32 {
    let h = key.bytes().fold(hash_combine(0x5c3e_5eed, seed), |h, b| {
        hash_combine(h, b as u32)
    });
    u32_to_unit(h)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_are_pure_and_distinct() {
        let a: Vec<u32> = {
            let mut r = ViewRng::new(7, 3, Stream::Camera);
            (0..4).map(|_| r.next_u32()).collect()
        };
        let b: Vec<u32> = {
            let mut r = ViewRng::new(7, 3, Stream::Camera);
            (0..4).map(|_| r.next_u32()).collect()
        };
        assert_eq!(a, b);
        let mut c = ViewRng::new(7, 3, Stream::Lighting);
        assert_ne!(a[0], c.next_u32());
        let mut d = ViewRng::new(7, 4, Stream::Camera);
        assert_ne!(a[0], d.next_u32());
    }
}
