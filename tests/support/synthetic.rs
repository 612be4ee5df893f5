//! Small synthetic HDR images and X buffers for the metric tests: a reference with smooth
//! gradients, edges, a bright highlight and deep shadows, degraded in known ways, and an
//! x.exr whose mask channels cut the frame into background, transparent, specular and diffuse
//! regions (with partial coverage at the background's edge).

use epbr::imageio::Channel;
use epbr::imageio::exr::write_exr;
use std::path::Path;

pub type Px = [f32; 3];

/// A deterministic generator (xorshift64*), uniform in [0, 1) and standard normal.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    pub fn uniform(&mut self) -> f32 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        ((self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 40) as f32) / (1u64 << 24) as f32
    }
    pub fn normal(&mut self) -> f32 {
        let u1 = self.uniform().max(1e-7);
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (std::f32::consts::TAU * u2).cos()
    }
}

/// The reference: a warm-to-cool gradient, a checker of edges, a highlight up to 40 and a
/// dark corner at 1e-3.
pub fn reference(w: usize, h: usize) -> Vec<Px> {
    (0..w * h)
        .map(|i| {
            let (x, y) = ((i % w) as f32 / w as f32, (i / w) as f32 / h as f32);
            let base = [0.9 * x + 0.05, 0.6 * (1.0 - y) + 0.1, 0.3 + 0.5 * x * y];
            let checker = if ((i % w) / 8 + (i / w) / 8) % 2 == 0 {
                1.0
            } else {
                0.45
            };
            let d2 = (x - 0.7).powi(2) + (y - 0.3).powi(2);
            let highlight = 40.0 * (-d2 / 0.004).exp();
            let shadow = if x < 0.2 && y > 0.75 { 1e-3 } else { 1.0 };
            base.map(|b| (b * checker + highlight) * shadow)
        })
        .collect()
}

/// Degradations of the reference, by name: `noise` (multiplicative Gaussian noise, as a low
/// sample count), `blur_bias` (box blur, 85 % exposure, an offset), `clip_tint` (highlights
/// clipped at 2, a colour cast).
pub fn degrade(r: &[Px], w: usize, h: usize, case: &str) -> Vec<Px> {
    let mut rng = Rng::new(case.len() as u64 * 7919);
    match case {
        "noise" => r
            .iter()
            .map(|p| p.map(|v| (v * (1.0 + 0.3 * rng.normal())).max(0.0)))
            .collect(),
        "blur_bias" => (0..w * h)
            .map(|i| {
                let (x, y) = ((i % w) as i64, (i / w) as i64);
                let mut s = [0.0f32; 3];
                let mut n = 0.0;
                for dy in -2..=2 {
                    for dx in -2..=2 {
                        let (xx, yy) = (
                            (x + dx).clamp(0, w as i64 - 1),
                            (y + dy).clamp(0, h as i64 - 1),
                        );
                        let q = r[yy as usize * w + xx as usize];
                        for c in 0..3 {
                            s[c] += q[c];
                        }
                        n += 1.0;
                    }
                }
                s.map(|v| 0.85 * v / n + 0.01)
            })
            .collect(),
        "clip_tint" => r
            .iter()
            .map(|p| [p[0].min(2.0) * 1.1, p[1].min(2.0), p[2].min(2.0) * 0.8])
            .collect(),
        other => panic!("unknown case {other}"),
    }
}

/// Write an RGB EXR.
pub fn write_rgb(path: &Path, w: usize, h: usize, px: &[Px]) {
    let ch = |c: usize, n: &str| Channel::f32(n, px.iter().map(|p| p[c]).collect());
    write_exr(
        path,
        w as u32,
        h as u32,
        &[ch(0, "R"), ch(1, "G"), ch(2, "B")],
    )
    .unwrap();
}

/// Write an x.exr with only the mask channels (alpha, T, M, R), cut into regions: the top
/// rows background (partial alpha on the last of them), a transparent block, a metallic
/// block, a glossy (R < 0.3) block, the rest diffuse.
pub fn write_x(path: &Path, w: usize, h: usize) {
    let (mut alpha, mut t, mut m, mut r) = (vec![], vec![], vec![], vec![]);
    for i in 0..w * h {
        let (x, y) = (i % w, i / w);
        let a = if y < h / 6 {
            0.0
        } else if y == h / 6 {
            0.5
        } else {
            1.0
        };
        let transparent = x < w / 3 && y > h / 2;
        let metal = x >= w / 3 && x < w / 2 && y > h / 3;
        let glossy = x >= 3 * w / 4 && y > h / 4;
        alpha.push(a);
        t.push(if transparent && a > 0.0 { 0.8 } else { 0.0 });
        m.push(if metal && a > 0.0 { 1.0 } else { 0.0 });
        r.push(if a == 0.0 {
            0.0
        } else if glossy {
            0.1
        } else {
            0.6
        });
    }
    write_exr(
        path,
        w as u32,
        h as u32,
        &[
            Channel::f32("alpha.A", alpha),
            Channel::f32("T.Y", t),
            Channel::f32("M.Y", m),
            Channel::f32("R.Y", r),
        ],
    )
    .unwrap();
}
