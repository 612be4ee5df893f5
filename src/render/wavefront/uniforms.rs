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

/// Numbers each light group after the first draws, after the bounce's [`BOUNCE`]: 1-D, then
/// 2-D (`nee::light_requests`).
pub const LATER_GROUP: usize = 3;

/// Light group `g`'s numbers (`u_sel`, `u`) from a lane's bounce numbers `u(c)`, `c` counted
/// from the bounce layout's start: the first group's at its start, before the BSDF sample's,
/// each later one's after them (`nee::light_requests`' `first` and `later`).
#[inline(always)]
pub fn group_numbers(u: impl Fn(usize) -> f32, g: usize) -> (f32, glam::Vec2) {
    let c = group_start(g);
    (u(c), glam::Vec2::new(u(c + 1), u(c + 2)))
}

/// Where light group `g`'s three numbers start in the bounce layout (the one rule both
/// [`group_numbers`] and the draw follow).
#[inline(always)]
const fn group_start(g: usize) -> usize {
    match g {
        0 => 0,
        _ => BOUNCE + LATER_GROUP * (g - 1),
    }
}

/// The light groups after the first, whose numbers the stages draw in lanes too.
pub fn later_groups(world: &crate::render::world::World) -> usize {
    world.lights.groups().len().saturating_sub(1)
}

/// Draw the [`BOUNCE`] numbers of every sampler in `samplers` (all of one kind) into `lanes`,
/// and [`LATER_GROUP`] more for each of `later` light groups after the first.
pub fn bounce_numbers<'a>(
    kind: SamplerKind,
    samplers: impl ExactSizeIterator<Item = &'a Sampler>,
    isa: Isa,
    lanes: &mut Lanes,
    later: usize,
) {
    draw_into(kind, samplers, isa, lanes, false, later)
}

/// Draw the [`CAMERA`] numbers of every sampler in `samplers` (fresh ones, at dimension 0),
/// and the later light groups' as [`bounce_numbers`].
pub fn camera_numbers<'a>(
    kind: SamplerKind,
    samplers: impl ExactSizeIterator<Item = &'a Sampler>,
    isa: Isa,
    lanes: &mut Lanes,
    later: usize,
) {
    draw_into(kind, samplers, isa, lanes, true, later)
}

/// The bounce layout from each sampler's dimension, after a 2-D draw with `jitter`, then
/// `later` groups of [`LATER_GROUP`] numbers.
fn draw_into<'a>(
    kind: SamplerKind,
    samplers: impl ExactSizeIterator<Item = &'a Sampler>,
    isa: Isa,
    buf: &mut Lanes,
    jitter: bool,
    later: usize,
) {
    let count = if jitter { CAMERA } else { BOUNCE } + LATER_GROUP * later;
    let n = samplers.len();
    let lanes = n.div_ceil(8) * 8;
    buf.lanes = lanes;
    // The buffers only grow; every word of a draw is written before it is read (the
    // states of the padding lanes are set to zero).
    let (st, out) = (&mut buf.st, &mut buf.out);
    if st.len() < 4 * lanes {
        st.resize(4 * lanes, 0);
    }
    if out.len() < count * lanes {
        out.resize(count * lanes, 0.0);
    }
    let (st, out) = (&mut st[..4 * lanes], &mut out[..count * lanes]);
    for (i, s) in samplers.enumerate() {
        let (_, v) = s.state();
        for c in 0..4 {
            st[c * lanes + i] = v[c];
        }
    }
    for c in 0..4 {
        st[c * lanes + n..(c + 1) * lanes].fill(0);
    }
    match isa {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: Isa::Avx2 is only detected on CPUs with AVX2 and FMA.
        Isa::Avx2 => unsafe { draw_avx2(kind, st, out, lanes, jitter, later) },
        _ => draw::<PortableU>(kind, st, out, lanes, jitter, later),
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn draw_avx2(
    kind: SamplerKind,
    st: &[u32],
    out: &mut [f32],
    lanes: usize,
    jitter: bool,
    later: usize,
) {
    draw::<crate::math::simd::Avx2U>(kind, st, out, lanes, jitter, later)
}

#[inline(always)]
fn draw<U: U32s>(
    kind: SamplerKind,
    st: &[u32],
    out: &mut [f32],
    lanes: usize,
    jitter: bool,
    later: usize,
) {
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
        for g in 1..=later {
            let k = group_start(g);
            let c = c0 + k;
            let k = k as u32;
            put!(c, draw_1d(kind, base, mix, sample_rev, at(k)));
            let (x, y) = draw_2d(kind, base, mix, sample_rev, at(k + 1));
            put!(c + 1, x);
            put!(c + 2, y);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The stages' lanes hold the very numbers each path's sampler would draw, in the layout
    /// `light_requests` and the BSDF sample read them: jitter (camera), first group, BSDF
    /// sample, then each later group's 1-D and 2-D numbers; for both kinds, both instruction
    /// sets, stream counts that fill and do not fill the last lanes, at dimension 0 and deeper.
    #[test]
    fn lanes_hold_what_the_samplers_draw() {
        let isas = [Isa::detect(), Isa::Portable];
        for kind in [SamplerKind::Sobol, SamplerKind::Independent] {
            for &isa in &isas {
                for (n, later) in [(1, 0), (13, 1), (16, 2), (29, 1)] {
                    for jitter in [false, true] {
                        let samplers: Vec<Sampler> = (0..n)
                            .map(|i| {
                                let mut s = Sampler::with_kind(kind, 9, 100 + i, i % 5);
                                if !jitter {
                                    s.skip(2 + 7 * (i % 3));
                                }
                                s
                            })
                            .collect();
                        let mut lanes = Lanes::default();
                        if jitter {
                            camera_numbers(kind, samplers.iter(), isa, &mut lanes, later);
                        } else {
                            bounce_numbers(kind, samplers.iter(), isa, &mut lanes, later);
                        }
                        let got = lanes.numbers();
                        for (i, s) in samplers.iter().enumerate() {
                            let mut s = s.clone();
                            let mut want = Vec::new();
                            if jitter {
                                want.extend(s.next_2d().to_array());
                            }
                            // Where each light group's numbers were drawn.
                            let mut starts = vec![want.len()];
                            want.push(s.next_1d());
                            want.extend(s.next_2d().to_array());
                            want.push(s.next_1d());
                            want.extend(s.next_2d().to_array());
                            want.push(s.next_1d());
                            for _ in 0..later {
                                starts.push(want.len());
                                want.push(s.next_1d());
                                want.extend(s.next_2d().to_array());
                            }
                            let have: Vec<f32> = (0..want.len()).map(|c| got.at(i, c)).collect();
                            assert_eq!(
                                have.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                                want.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                                "{kind:?} {isa:?} n {n} later {later} jitter {jitter} path {i}"
                            );
                            let off = if jitter { 2 } else { 0 };
                            for (g, &c) in starts.iter().enumerate() {
                                let (a, b) = group_numbers(|c| got.at(i, off + c), g);
                                assert_eq!([a, b.x, b.y], [want[c], want[c + 1], want[c + 2]]);
                            }
                        }
                    }
                }
            }
        }
    }
}
