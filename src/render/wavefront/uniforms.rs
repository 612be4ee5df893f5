//! The random numbers of a stage, drawn for every path at once in SIMD lanes
//! ([`crate::math::sampler::draw_1d`] / [`draw_2d`] over eight streams) and turned into floats
//! there, so that the stages read them instead of hashing path by path. The numbers are the
//! very ones each path's [`Sampler`] would return; the paths' samplers then skip the
//! dimensions they used. They stay where the lanes wrote them, one row per number
//! ([`Numbers`]), so nothing transposes them back into per-path records.

use crate::math::sampler::{Sampler, SamplerKind, draw_1d, draw_2d};
use crate::math::simd::{Isa, PortableU, U32s};

/// The numbers one bounce may draw, from dimension d on: 1-D at d, 2-D at d+1, 1-D at d+3,
/// 2-D at d+4, 1-D at d+6 (the layout of light sampling then BSDF sampling; without light
/// sampling, BSDF sampling uses the first four).
pub const BOUNCE: usize = 7;

/// The camera stage's numbers: the pixel jitter (2-D at dimension 0), then the first hit's
/// bounce numbers (from dimension 2 on).
pub const CAMERA: usize = 9;

/// The lanes of a draw, kept between stages: sampler states in (4 words per lane, word
/// major), numbers out (one row of lanes per number).
#[derive(Default)]
pub struct Lanes {
    st: Vec<u32>,
    out: Vec<f32>,
    lanes: usize,
}

/// The numbers of the last draw: number `c` of path `i` is `rows[c * lanes + i]`.
#[derive(Clone, Copy)]
pub struct Numbers<'a> {
    rows: &'a [f32],
    lanes: usize,
}

impl Numbers<'_> {
    /// Number `c` of path `i`.
    #[inline(always)]
    pub fn at(&self, i: usize, c: usize) -> f32 {
        self.rows[c * self.lanes + i]
    }
}

impl Lanes {
    /// What the last draw produced.
    pub fn numbers(&self) -> Numbers<'_> {
        Numbers {
            rows: &self.out,
            lanes: self.lanes,
        }
    }
}

/// Draw the [`BOUNCE`] numbers of every sampler in `samplers` (all of one kind) into `lanes`.
pub fn bounce_numbers<'a>(
    kind: SamplerKind,
    samplers: impl ExactSizeIterator<Item = &'a Sampler>,
    isa: Isa,
    lanes: &mut Lanes,
) {
    draw_into::<BOUNCE>(kind, samplers, isa, lanes)
}

/// Draw the [`CAMERA`] numbers of every sampler in `samplers` (fresh ones, at dimension 0).
pub fn camera_numbers<'a>(
    kind: SamplerKind,
    samplers: impl ExactSizeIterator<Item = &'a Sampler>,
    isa: Isa,
    lanes: &mut Lanes,
) {
    draw_into::<CAMERA>(kind, samplers, isa, lanes)
}

/// `N` = [`BOUNCE`]: the bounce layout from each sampler's dimension; `N` = [`CAMERA`]: a 2-D
/// draw first, then the bounce layout two dimensions further.
fn draw_into<'a, const N: usize>(
    kind: SamplerKind,
    samplers: impl ExactSizeIterator<Item = &'a Sampler>,
    isa: Isa,
    buf: &mut Lanes,
) {
    let n = samplers.len();
    let lanes = n.div_ceil(8) * 8;
    buf.lanes = lanes;
    // The buffers only grow; every word of a draw is written before it is read (the
    // states of the padding lanes are set to zero).
    let (st, out) = (&mut buf.st, &mut buf.out);
    if st.len() < 4 * lanes {
        st.resize(4 * lanes, 0);
    }
    if out.len() < N * lanes {
        out.resize(N * lanes, 0.0);
    }
    let (st, out) = (&mut st[..4 * lanes], &mut out[..N * lanes]);
    for (i, s) in samplers.enumerate() {
        let (_, v) = s.state();
        for c in 0..4 {
            st[c * lanes + i] = v[c];
        }
    }
    for c in 0..4 {
        st[c * lanes + n..(c + 1) * lanes].fill(0);
    }
    let jitter = N == CAMERA;
    match isa {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: Isa::Avx2 is only detected on CPUs with AVX2 and FMA.
        Isa::Avx2 => unsafe { draw_avx2(kind, st, out, lanes, jitter) },
        _ => draw::<PortableU>(kind, st, out, lanes, jitter),
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn draw_avx2(kind: SamplerKind, st: &[u32], out: &mut [f32], lanes: usize, jitter: bool) {
    draw::<crate::math::simd::Avx2U>(kind, st, out, lanes, jitter)
}

#[inline(always)]
fn draw<U: U32s>(kind: SamplerKind, st: &[u32], out: &mut [f32], lanes: usize, jitter: bool) {
    for l in (0..lanes).step_by(U::LANES) {
        let [base, mix, sample_rev, dim] = [0, 1, 2, 3].map(|c| U::load(&st[c * lanes + l..]));
        // (A closure here would not be inlined into the AVX2 instantiation.)
        macro_rules! put {
            ($c:expr, $v:expr) => {
                $v.store_unit(&mut out[$c * lanes + l..])
            };
        }
        let (c0, d0) = if jitter {
            let (x, y) = draw_2d(kind, base, mix, sample_rev, dim);
            put!(0, x);
            put!(1, y);
            (2, 2)
        } else {
            (0, 0)
        };
        let at = |k: u32| dim.add(U::splat(d0 + k));
        put!(c0, draw_1d(kind, base, mix, sample_rev, at(0)));
        let (x, y) = draw_2d(kind, base, mix, sample_rev, at(1));
        put!(c0 + 1, x);
        put!(c0 + 2, y);
        put!(c0 + 3, draw_1d(kind, base, mix, sample_rev, at(3)));
        let (x, y) = draw_2d(kind, base, mix, sample_rev, at(4));
        put!(c0 + 4, x);
        put!(c0 + 5, y);
        put!(c0 + 6, draw_1d(kind, base, mix, sample_rev, at(6)));
    }
}
