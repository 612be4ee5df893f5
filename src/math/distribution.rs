//! Piecewise-constant distributions for importance sampling (lights by power, environment
//! texels by luminance). Pure: sampling takes the uniform number as an argument.

/// A discrete distribution over `n` items, sampled by inverting its CDF.
#[derive(Clone, Debug)]
pub struct Distribution1D {
    /// Normalised probability of each item.
    pub pmf: Vec<f32>,
    /// cdf[i] = sum of pmf[..i]; cdf[n] = 1.
    cdf: Vec<f32>,
    pub total: f64,
}

impl Distribution1D {
    /// Weights must be finite and non-negative; if they sum to zero, the distribution is
    /// uniform.
    pub fn new(weights: &[f32]) -> Self {
        let n = weights.len();
        let mut total: f64 = weights
            .iter()
            .map(|&w| {
                if w.is_finite() && w > 0.0 {
                    w as f64
                } else {
                    0.0
                }
            })
            .sum();
        let uniform = !(total > 0.0);
        if uniform {
            total = n as f64;
        }
        let mut cdf = Vec::with_capacity(n + 1);
        let mut pmf = Vec::with_capacity(n);
        let mut acc = 0.0f64;
        cdf.push(0.0);
        for &w in weights {
            let w = if uniform {
                1.0
            } else if w.is_finite() && w > 0.0 {
                w as f64
            } else {
                0.0
            };
            pmf.push((w / total) as f32);
            acc += w;
            cdf.push((acc / total) as f32);
        }
        if let Some(last) = cdf.last_mut() {
            *last = 1.0;
        }
        Distribution1D {
            pmf,
            cdf,
            total: if uniform { 0.0 } else { total },
        }
    }

    pub fn len(&self) -> usize {
        self.pmf.len()
    }

    pub fn is_empty(&self) -> bool {
        self.pmf.is_empty()
    }

    /// Sample an item: returns (index, probability, u remapped to [0,1) within the item).
    #[inline]
    pub fn sample(&self, u: f32) -> (usize, f32, f32) {
        let n = self.pmf.len();
        // First i with cdf[i+1] > u, skipping zero-probability items.
        let mut i = self
            .cdf
            .partition_point(|&c| c <= u)
            .saturating_sub(1)
            .min(n - 1);
        while self.pmf[i] == 0.0 && i + 1 < n {
            i += 1;
        }
        while self.pmf[i] == 0.0 && i > 0 {
            i -= 1;
        }
        let p = self.pmf[i];
        let rem = if p > 0.0 {
            ((u - self.cdf[i]) / p).clamp(0.0, 1.0 - f32::EPSILON / 2.0)
        } else {
            0.0
        };
        (i, p, rem)
    }
}

/// A 2-D piecewise-constant distribution on [0,1)^2 (rows = v, columns = u).
#[derive(Clone, Debug)]
pub struct Distribution2D {
    pub width: usize,
    pub height: usize,
    rows: Vec<Distribution1D>,
    marginal: Distribution1D,
}

impl Distribution2D {
    pub fn new(weights: &[f32], width: usize, height: usize) -> Self {
        assert_eq!(weights.len(), width * height);
        let rows: Vec<Distribution1D> = weights.chunks(width).map(Distribution1D::new).collect();
        let row_w: Vec<f32> = rows.iter().map(|r| r.total as f32).collect();
        Distribution2D {
            width,
            height,
            marginal: Distribution1D::new(&row_w),
            rows,
        }
    }

    /// Returns ((u, v) in [0,1)^2, density with respect to area on [0,1)^2).
    #[inline]
    pub fn sample(&self, u: glam::Vec2) -> (glam::Vec2, f32) {
        let (y, py, ry) = self.marginal.sample(u.y);
        let (x, px, rx) = self.rows[y].sample(u.x);
        let uv = glam::Vec2::new(
            (x as f32 + rx) / self.width as f32,
            (y as f32 + ry) / self.height as f32,
        );
        (uv, py * px * (self.width * self.height) as f32)
    }

    /// Density at (u, v) with respect to area on [0,1)^2.
    #[inline]
    pub fn pdf(&self, uv: glam::Vec2) -> f32 {
        let x = ((uv.x * self.width as f32) as usize).min(self.width - 1);
        let y = ((uv.y * self.height as f32) as usize).min(self.height - 1);
        self.marginal.pmf[y] * self.rows[y].pmf[x] * (self.width * self.height) as f32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sample_frequencies_match_pmf() {
        let d = Distribution1D::new(&[1.0, 0.0, 3.0, 4.0]);
        let mut counts = [0usize; 4];
        let n = 80_000;
        for i in 0..n {
            let (k, p, r) = d.sample((i as f32 + 0.5) / n as f32);
            assert!(p > 0.0 && (0.0..1.0).contains(&r));
            counts[k] += 1;
        }
        assert_eq!(counts[1], 0);
        for (k, &c) in counts.iter().enumerate() {
            assert!((c as f32 / n as f32 - d.pmf[k]).abs() < 1e-3);
        }
    }

    #[test]
    fn zero_weights_are_uniform() {
        let d = Distribution1D::new(&[0.0, 0.0]);
        assert_eq!(d.pmf, vec![0.5, 0.5]);
    }

    #[test]
    fn pdf_2d_matches_sample() {
        let w = [1.0, 2.0, 0.0, 5.0, 1.0, 1.0];
        let d = Distribution2D::new(&w, 3, 2);
        let mut integral = 0.0;
        for i in 0..30 {
            for j in 0..20 {
                integral += d.pdf(glam::Vec2::new(
                    (i as f32 + 0.5) / 30.0,
                    (j as f32 + 0.5) / 20.0,
                )) / 600.0;
            }
        }
        assert!((integral - 1.0).abs() < 1e-4);
        for i in 0..100 {
            let u = glam::Vec2::new(
                (i as f32 * 0.618_034).fract(),
                (i as f32 * 0.754_877).fract(),
            );
            let (uv, p) = d.sample(u);
            assert!((p - d.pdf(uv)).abs() < 1e-4 * p.max(1.0), "{uv} {p}");
        }
    }
}
