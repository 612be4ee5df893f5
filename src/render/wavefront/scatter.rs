//! The shade stage's BSDF samples, eight paths at a time: the stage puts each path's
//! shading point into a lane ([`Scatter8::put`]) as it shades the path, and [`Scatter8::sample`]
//! then draws the eight next directions in one instruction stream ([`crate::bsdf::lanes`]),
//! turns them into world directions and applies the shading-normal policy, lane by lane what
//! [`Shading::sample`] gives, bit for bit.

use crate::bsdf::lanes::{BsdfLanes, BsdfSlots, Probs, V3, normalize};
use crate::bsdf::{BsdfSample, Kernels, Lobe};
use crate::math::simd::{F32x8, Isa, Portable, dot};
use crate::render::surface::Shading;
use glam::{Vec2, Vec3};

/// Eight shading points and the numbers of their BSDF samples.
#[derive(Clone, Copy, Debug, Default)]
pub struct Scatter8 {
    bsdf: BsdfSlots,
    wo: [[f32; 8]; 3],
    /// The shading frames' s, t and n.
    frame: [[[f32; 8]; 3]; 3],
    /// The geometric normal on the viewer's side.
    ng: [[f32; 8]; 3],
    /// The lobe-selection probabilities: diffuse, specular, transmission.
    probs: [[f32; 8]; 3],
    u_lobe: [f32; 8],
    u: [[f32; 8]; 2],
}

/// Eight BSDF samples: lane `l` is what `Shading::sample` gave for the point put there.
pub struct Scattered {
    ok: u32,
    delta: u32,
    lobe: [Lobe; 8],
    wi_world: [[f32; 8]; 3],
    wi: [[f32; 8]; 3],
    pdf: [f32; 8],
    kernel_weights: [[f32; 8]; 4],
    weight: [[f32; 8]; 3],
}

impl Scattered {
    /// Lane `l`'s sample: the world direction and the BSDF sample, `None` where
    /// [`Shading::sample`] gives none.
    #[inline(always)]
    pub fn get(&self, l: usize) -> Option<(Vec3, BsdfSample)> {
        if self.ok >> l & 1 == 0 {
            return None;
        }
        let v = |a: &[[f32; 8]; 3]| Vec3::new(a[0][l], a[1][l], a[2][l]);
        let k = &self.kernel_weights;
        Some((
            v(&self.wi_world),
            BsdfSample {
                wi: v(&self.wi),
                pdf: self.pdf[l],
                delta: self.delta >> l & 1 != 0,
                lobe: self.lobe[l],
                kernel_weights: Kernels {
                    diffuse: k[0][l],
                    s1: k[1][l],
                    s2: k[2][l],
                    q: k[3][l],
                },
                weight: v(&self.weight),
            },
        ))
    }
}

impl Scatter8 {
    /// Lane `l` becomes the point `sh`, to be sampled with `u_lobe` and `u`.
    #[inline(always)]
    pub fn put(&mut self, l: usize, sh: &Shading, u_lobe: f32, u: Vec2) {
        self.bsdf.put(l, &sh.bsdf);
        let f = &sh.frame;
        for c in 0..3 {
            self.wo[c][l] = sh.wo_local[c];
            self.frame[0][c][l] = f.s[c];
            self.frame[1][c][l] = f.t[c];
            self.frame[2][c][l] = f.n[c];
            self.ng[c][l] = sh.ng[c];
        }
        let p = sh.probabilities();
        self.probs[0][l] = p.diffuse;
        self.probs[1][l] = p.specular;
        self.probs[2][l] = p.transmission;
        self.u_lobe[l] = u_lobe;
        self.u[0][l] = u.x;
        self.u[1][l] = u.y;
    }

    /// The samples of all eight lanes (those of lanes not put since the last call mean
    /// nothing).
    pub fn sample(&self, isa: Isa) -> Scattered {
        match isa {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `Isa::Avx2` is only detected where AVX2 and FMA run.
            Isa::Avx2 => unsafe { sample_avx2(self) },
            _ => sample_lanes::<Portable>(self),
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn sample_avx2(s: &Scatter8) -> Scattered {
    sample_lanes::<crate::math::simd::Avx2>(s)
}

#[inline(always)]
fn sample_lanes<S: F32x8>(s: &Scatter8) -> Scattered {
    let v3 = |a: &[[f32; 8]; 3]| -> V3<S> { a.each_ref().map(S::load) };
    let b = BsdfLanes::<S>::load(&s.bsdf);
    let wo = v3(&s.wo);
    let [diffuse, specular, transmission] = s.probs.each_ref().map(S::load);
    let p = Probs {
        diffuse,
        specular,
        transmission,
    };
    let u = [S::load(&s.u[0]), S::load(&s.u[1])];
    let bs = b.sample_with(&p, wo, S::load(&s.u_lobe), u);
    // Frame::to_world, then glam's normalize.
    let [fs, ft, fn_] = s.frame.each_ref().map(v3);
    let w = [0, 1, 2].map(|c| {
        fs[c]
            .mul(bs.wi[0])
            .add(ft[c].mul(bs.wi[1]))
            .add(fn_[c].mul(bs.wi[2]))
    });
    let w = normalize(w);
    // The policy: the geometric side of wi agrees with its shading side.
    let zero = S::splat(0.0);
    let geo = dot(w, v3(&s.ng));
    let consistent = S::or(
        S::and(geo.gt(zero), bs.wi[2].gt(zero)),
        S::and(geo.lt(zero), bs.wi[2].lt(zero)),
    );
    let arr = |x: S| x.to_array();
    let k = &bs.kernel_weights;
    Scattered {
        ok: bs.ok & S::bits(consistent),
        delta: bs.delta,
        lobe: bs.lobe,
        wi_world: w.map(arr),
        wi: bs.wi.map(arr),
        pdf: arr(bs.pdf),
        kernel_weights: [k.diffuse, k.s1, k.s2, k.q].map(arr),
        weight: bs.weight.map(arr),
    }
}
