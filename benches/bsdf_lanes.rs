//! Shading points per second of the scalar BSDF against its eight-lane form
//! (`epbr::bsdf::lanes`), single-threaded: `cargo bench --bench bsdf_lanes`.
//!
//! Per point: the lobe probabilities, one evaluation with its density (a light sample's) and
//! one sample (the next direction), on 65,536 points made once: their BSDFs, view and light
//! directions and numbers. The lanes take the BSDFs eight at a time from the same array, as a
//! stage would from its paths, and their inputs in structure-of-arrays form. Two mixes: the
//! Cornell box's (rough dielectrics only) and an interior's (a fifth metals, a tenth smooth
//! panes, a tenth rough transmission). Each timing is the median of 7 runs; the two forms give
//! the same numbers (`bsdf::lanes` tests), so the sums printed beside them agree.

use epbr::bsdf::lanes::{BsdfLanes, V3};
use epbr::bsdf::{Bsdf, BsdfParams};
use epbr::math::sampler::Sampler;
use epbr::math::simd::{F32x8, Isa, Portable};
use glam::{Vec2, Vec3};
use std::time::Instant;

const N: usize = 65_536;

struct Points {
    bsdf: Vec<Bsdf>,
    wo: Vec<Vec3>,
    wi: Vec<Vec3>,
    ul: Vec<f32>,
    u: Vec<Vec2>,
    /// The same, eight lanes per row.
    wo8: Vec<[[f32; 8]; 3]>,
    wi8: Vec<[[f32; 8]; 3]>,
    ul8: Vec<[f32; 8]>,
    u8: Vec<[[f32; 8]; 2]>,
}

fn points(interior: bool) -> Points {
    let mut rng = Sampler::new(3, 0, 0);
    let mut f = || rng.next_1d();
    let dir = |up: bool, f: &mut dyn FnMut() -> f32| {
        let z = if up { f() } else { 2.0 * f() - 1.0 };
        let r = (1.0 - z * z).max(0.0).sqrt();
        let phi = std::f32::consts::TAU * f();
        Vec3::new(r * phi.cos(), r * phi.sin(), z).normalize()
    };
    let mut p = Points {
        bsdf: Vec::new(),
        wo: Vec::new(),
        wi: Vec::new(),
        ul: Vec::new(),
        u: Vec::new(),
        wo8: Vec::new(),
        wi8: Vec::new(),
        ul8: Vec::new(),
        u8: Vec::new(),
    };
    for _ in 0..N {
        let kind = if interior { f() } else { 0.0 };
        let albedo = Vec3::new(f(), f(), f());
        let (r, m, t) = match kind {
            k if k < 0.6 => (0.3 + 0.7 * f(), 0.0, 0.0),
            k if k < 0.8 => (0.1 + 0.5 * f(), 1.0, 0.0),
            k if k < 0.9 => (0.0, 0.0, 1.0),
            _ => (0.2 + 0.3 * f(), 0.0, 1.0),
        };
        p.bsdf
            .push(Bsdf::new(&BsdfParams::new(albedo, r, m, t, 1.5, 1.0)));
        p.wo.push(dir(true, &mut f));
        p.wi.push(dir(false, &mut f));
        p.ul.push(f());
        p.u.push(Vec2::new(f(), f()));
    }
    for c in 0..N / 8 {
        let at = |i: usize| c * 8 + i;
        let soa = |v: &[Vec3]| [0, 1, 2].map(|k| std::array::from_fn(|i| v[at(i)][k]));
        p.wo8.push(soa(&p.wo));
        p.wi8.push(soa(&p.wi));
        p.ul8.push(std::array::from_fn(|i| p.ul[at(i)]));
        p.u8.push([0, 1].map(|k| std::array::from_fn(|i| p.u[at(i)][k])));
    }
    p
}

/// The scalar BSDF, point by point: a checksum of what it gave.
fn scalar(p: &Points) -> f32 {
    let mut sum = 0.0;
    for i in 0..N {
        let b = &p.bsdf[i];
        let probs = b.lobe_probabilities(p.wo[i]);
        let (k, pdf) = b.eval_with_pdf(&probs, p.wo[i], p.wi[i]);
        sum += k.diffuse + k.s1 + k.q + pdf;
        if let Some(s) = b.sample_with(&probs, p.wo[i], p.ul[i], p.u[i]) {
            sum += s.pdf + s.weight.x + s.wi.z;
        }
    }
    sum
}

/// The lanes, eight points at a time: the same checksum.
#[inline(always)]
fn lanes<S: F32x8>(p: &Points) -> f32 {
    let mut sum = 0.0;
    for c in 0..N / 8 {
        let b = BsdfLanes::<S>::new(std::array::from_fn(|i| &p.bsdf[c * 8 + i]));
        let v3 = |v: &[[f32; 8]; 3]| -> V3<S> { [S::load(&v[0]), S::load(&v[1]), S::load(&v[2])] };
        let (wo, wi) = (v3(&p.wo8[c]), v3(&p.wi8[c]));
        let probs = b.probabilities(wo);
        let (k, pdf) = b.eval_with_pdf(&probs, wo, wi);
        let u = [S::load(&p.u8[c][0]), S::load(&p.u8[c][1])];
        let s = b.sample_with(&probs, wo, S::load(&p.ul8[c]), u);
        let e = k.diffuse.add(k.s1).add(k.q).add(pdf).to_array();
        let d = s.pdf.add(s.weight[0]).add(s.wi[2]).to_array();
        for i in 0..8 {
            sum += e[i];
            if s.ok >> i & 1 != 0 {
                sum += d[i];
            }
        }
    }
    sum
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn lanes_avx2(p: &Points) -> f32 {
    lanes::<epbr::math::simd::Avx2>(p)
}

fn time(mut f: impl FnMut() -> f32) -> (f64, f32) {
    let mut sum = 0.0;
    let mut secs: Vec<f64> = (0..7)
        .map(|_| {
            let t = Instant::now();
            sum = std::hint::black_box(f());
            t.elapsed().as_secs_f64()
        })
        .collect();
    secs.sort_by(f64::total_cmp);
    (secs[3], sum)
}

fn main() {
    let isa = Isa::detect();
    println!("| mix | form | ns per point | points per second | checksum |");
    println!("|---|---|---|---|---|");
    for (name, interior) in [("Cornell box", false), ("interior", true)] {
        let p = points(interior);
        let mut rows = vec![("scalar", time(|| scalar(&p)))];
        rows.push(("8 lanes, portable", time(|| lanes::<Portable>(&p))));
        #[cfg(target_arch = "x86_64")]
        if isa == Isa::Avx2 {
            // SAFETY: AVX2 and FMA were detected.
            rows.push(("8 lanes, AVX2", time(|| unsafe { lanes_avx2(&p) })));
        }
        for (form, (secs, sum)) in rows {
            let ns = secs * 1e9 / N as f64;
            println!("| {name} | {form} | {ns:.1} | {:.1} M | {sum} |", 1e3 / ns);
        }
    }
}
