//! The random numbers of a stage, drawn for every path at once in SIMD lanes
//! ([`crate::math::sampler::draw_1d`] / [`draw_2d`] over eight streams), so that the shade
//! stage reads them instead of hashing path by path. The numbers are the very ones each
//! path's [`Sampler`] would return; the paths' samplers then skip the dimensions they used.

use crate::math::sampler::{Sampler, SamplerKind, draw_1d, draw_2d, u32_to_unit};
use crate::math::simd::{Isa, PortableU, U32s};

/// The numbers one bounce may draw, from dimension d on: 1-D at d, 2-D at d+1, 1-D at d+3,
/// 2-D at d+4, 1-D at d+6 (the layout of light sampling then BSDF sampling; without light
/// sampling, BSDF sampling uses the first three).
pub type Bounce = [f32; 7];

/// The camera stage's numbers: the pixel jitter (2-D at dimension 0), then the first hit's
/// [`Bounce`] (from dimension 2 on).
pub type Camera = [f32; 9];

/// The lanes of a draw, kept between stages: sampler states in (4 words per lane, word
/// major), raw numbers out (one row of lanes per number).
#[derive(Default)]
pub struct Lanes {
    st: Vec<u32>,
    raw: Vec<u32>,
}

/// The bounce numbers of every sampler in `samplers` (all of one kind).
pub fn bounce_numbers<'a>(
    kind: SamplerKind,
    samplers: impl ExactSizeIterator<Item = &'a Sampler>,
    isa: Isa,
    lanes: &mut Lanes,
    out: &mut Vec<Bounce>,
) {
    numbers::<7>(kind, samplers, isa, lanes, out)
}

/// The camera numbers of every sampler in `samplers` (fresh ones, at dimension 0).
pub fn camera_numbers<'a>(
    kind: SamplerKind,
    samplers: impl ExactSizeIterator<Item = &'a Sampler>,
    isa: Isa,
    lanes: &mut Lanes,
    out: &mut Vec<Camera>,
) {
    numbers::<9>(kind, samplers, isa, lanes, out)
}

/// `N` = 7: the bounce layout from each sampler's dimension; `N` = 9: a 2-D draw first, then
/// the bounce layout two dimensions further.
fn numbers<'a, const N: usize>(
    kind: SamplerKind,
    samplers: impl ExactSizeIterator<Item = &'a Sampler>,
    isa: Isa,
    buf: &mut Lanes,
    out: &mut Vec<[f32; N]>,
) {
    let n = samplers.len();
    let lanes = n.div_ceil(8) * 8;
    // The buffers only grow; every word of a draw is written before it is read (the
    // states of the padding lanes are set to zero).
    let (st, raw) = (&mut buf.st, &mut buf.raw);
    if st.len() < 4 * lanes {
        st.resize(4 * lanes, 0);
    }
    if raw.len() < N * lanes {
        raw.resize(N * lanes, 0);
    }
    let (st, raw) = (&mut st[..4 * lanes], &mut raw[..N * lanes]);
    for (i, s) in samplers.enumerate() {
        let (_, v) = s.state();
        for c in 0..4 {
            st[c * lanes + i] = v[c];
        }
    }
    for c in 0..4 {
        st[c * lanes + n..(c + 1) * lanes].fill(0);
    }
    let jitter = N == 9;
    match isa {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: Isa::Avx2 is only detected on CPUs with AVX2 and FMA.
        Isa::Avx2 => unsafe { draw_avx2(kind, st, raw, lanes, jitter) },
        _ => draw::<PortableU>(kind, st, raw, lanes, jitter),
    }
    out.clear();
    out.extend((0..n).map(|i| std::array::from_fn(|c| u32_to_unit(raw[c * lanes + i]))));
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn draw_avx2(kind: SamplerKind, st: &[u32], raw: &mut [u32], lanes: usize, jitter: bool) {
    draw::<crate::math::simd::Avx2U>(kind, st, raw, lanes, jitter)
}

#[inline(always)]
fn draw<U: U32s>(kind: SamplerKind, st: &[u32], raw: &mut [u32], lanes: usize, jitter: bool) {
    for l in (0..lanes).step_by(U::LANES) {
        let [base, mix, sample_rev, dim] = [0, 1, 2, 3].map(|c| U::load(&st[c * lanes + l..]));
        let mut put = |c: usize, v: U| v.store(&mut raw[c * lanes + l..]);
        let (c0, d0) = if jitter {
            let (x, y) = draw_2d(kind, base, mix, sample_rev, dim);
            put(0, x);
            put(1, y);
            (2, 2)
        } else {
            (0, 0)
        };
        let at = |k: u32| dim.add(U::splat(d0 + k));
        put(c0, draw_1d(kind, base, mix, sample_rev, at(0)));
        let (x, y) = draw_2d(kind, base, mix, sample_rev, at(1));
        put(c0 + 1, x);
        put(c0 + 2, y);
        put(c0 + 3, draw_1d(kind, base, mix, sample_rev, at(3)));
        let (x, y) = draw_2d(kind, base, mix, sample_rev, at(4));
        put(c0 + 4, x);
        put(c0 + 5, y);
        put(c0 + 6, draw_1d(kind, base, mix, sample_rev, at(6)));
    }
}
