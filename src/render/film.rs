//! Per-pixel accumulation in f64 of the beauty, its second moment and the intrinsic
//! buffers, and their normalisation into images.
//!
//! Surface buffers are averaged over the samples that hit geometry; `alpha` is the fraction
//! that did; a pixel no sample hit takes the miss values (D = +inf, Le = the environment,
//! everything else 0). The per-lobe layers are averaged over all samples like the beauty (a
//! miss adds the environment to `Lem` and nothing to the others). Non-finite samples are
//! dropped from every buffer at once.

use crate::channels::{N_SURFACE, NX, off};
use crate::math::simd::Isa;
use crate::render::buffers::SampleRecord;

#[derive(Clone, Copy, Debug)]
#[repr(C)]
pub struct PixelAccum {
    pub n: u32,
    pub hits: u32,
    pub dropped: u32,
    pub sum: [f64; 3],
    pub sq: [f64; 3],
    pub miss_le: [f64; 3],
    pub x: [f64; NX],
}

impl Default for PixelAccum {
    fn default() -> Self {
        PixelAccum {
            n: 0,
            hits: 0,
            dropped: 0,
            sum: [0.0; 3],
            sq: [0.0; 3],
            miss_le: [0.0; 3],
            x: [0.0; NX],
        }
    }
}

impl PixelAccum {
    /// Add one sample; returns false (and counts it) if it was dropped as non-finite.
    /// `with_x = false` accumulates the beauty only (the buffers are not being estimated).
    #[inline]
    pub fn add(&mut self, r: &SampleRecord, with_x: bool) -> bool {
        self.add_with(r, with_x, Isa::detect())
    }

    /// [`add`](Self::add) with the instruction set for the conversions and sums (AVX2 does
    /// four channels per instruction where SSE2 does two; the same IEEE operations, in the
    /// same order, so the same bits).
    #[inline]
    pub fn add_with(&mut self, r: &SampleRecord, with_x: bool, isa: Isa) -> bool {
        match isa {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: Isa::Avx2 is only detected on CPUs with AVX2.
            Isa::Avx2 => unsafe { add_avx2(self, r, with_x) },
            _ => add_plain(self, r, with_x),
        }
    }

    pub fn mean(&self) -> [f32; 3] {
        let n = self.n.max(1) as f64;
        self.sum.map(|s| (s / n) as f32)
    }

    /// Variance of the pixel's mean estimate.
    pub fn var_of_mean(&self) -> [f32; 3] {
        if self.n < 2 {
            return [0.0; 3];
        }
        let n = self.n as f64;
        let mut v = [0.0; 3];
        for c in 0..3 {
            let m = self.sum[c] / n;
            let s2 = ((self.sq[c] / n - m * m) * n / (n - 1.0)).max(0.0);
            v[c] = (s2 / n) as f32;
        }
        v
    }

    /// The normalised record: surface buffers over the hits (see the module docs for
    /// misses), the layers `Ld`, `Ls`, `Lt` over all samples.
    pub fn x_mean(&self) -> [f32; NX] {
        let mut out = [0.0f32; NX];
        let n = self.n.max(1) as f64;
        for (o, s) in out[N_SURFACE..].iter_mut().zip(&self.x[N_SURFACE..]) {
            *o = (s / n) as f32;
        }
        if self.hits == 0 {
            out[off::D] = f32::INFINITY;
            out[off::DIST] = f32::INFINITY;
            for c in 0..3 {
                out[off::LE + c] = (self.miss_le[c] / n) as f32;
            }
            return out;
        }
        let h = self.hits as f64;
        for (o, s) in out[..N_SURFACE].iter_mut().zip(self.x.iter()) {
            *o = (s / h) as f32;
        }
        for o in [off::N, off::NW] {
            let v = glam::Vec3::from_slice(&out[o..o + 3]).normalize_or_zero();
            out[o..o + 3].copy_from_slice(&v.to_array());
        }
        out
    }

    /// The directly seen emission layer `Lem`: emission of the hits plus the environment of
    /// the misses, over all samples (so `mean = Lem + Ld + Ls + Lt`).
    pub fn lem(&self) -> [f32; 3] {
        let n = self.n.max(1) as f64;
        std::array::from_fn(|c| ((self.x[off::LE + c] + self.miss_le[c]) / n) as f32)
    }

    pub fn alpha(&self) -> f32 {
        if self.n == 0 {
            0.0
        } else {
            self.hits as f32 / self.n as f32
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn add_avx2(acc: &mut PixelAccum, r: &SampleRecord, with_x: bool) -> bool {
    add_plain(acc, r, with_x)
}

#[inline(always)]
fn add_plain(acc: &mut PixelAccum, r: &SampleRecord, with_x: bool) -> bool {
    let x = r.x.as_array();
    // Every value tested, without an early exit, so that the test vectorises.
    let x_finite = !with_x || x.iter().fold(true, |ok, v| ok & v.is_finite());
    if !(r.beauty.is_finite() && r.miss_le.is_finite() && x_finite) {
        acc.dropped += 1;
        return false;
    }
    acc.n += 1;
    for c in 0..3 {
        let v = r.beauty[c] as f64;
        acc.sum[c] += v;
        acc.sq[c] += v * v;
    }
    if r.hit {
        acc.hits += 1;
        if with_x {
            for (a, &v) in acc.x.iter_mut().zip(x) {
                *a += v as f64;
            }
        }
    } else {
        for c in 0..3 {
            acc.miss_le[c] += r.miss_le[c] as f64;
        }
    }
    true
}

/// The accumulators of one view.
#[derive(Clone, Debug)]
pub struct Film {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<PixelAccum>,
    /// Object and material ids (+1; 0 = nothing) of the pixel centre's first hit.
    pub object_id: Vec<u32>,
    pub material_id: Vec<u32>,
    /// Samples per pixel accumulated so far (every pixel has the same count).
    pub spp_done: u32,
}

impl Film {
    pub fn new(width: u32, height: u32) -> Self {
        let n = width as usize * height as usize;
        Film {
            width,
            height,
            pixels: vec![PixelAccum::default(); n],
            object_id: vec![0; n],
            material_id: vec![0; n],
            spp_done: 0,
        }
    }

    pub fn dropped(&self) -> u64 {
        self.pixels.iter().map(|p| p.dropped as u64).sum()
    }
}
