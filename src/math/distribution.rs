//! Piecewise-constant distributions for importance sampling (lights by power, environment
//! texels by luminance). Pure: sampling takes the uniform number as an argument.

/// A discrete distribution over `n` items, sampled by inverting its CDF.
#[derive(Clone, Debug)]
pub struct Distribution1D {
    /// `[cdf[i], pmf[i]]` for the n items, then `[1, 0]`: cdf[i] = sum of pmf[..i] (the
    /// normalised probabilities), cdf[n] = 1. Side by side, so the search and the item's
    /// probability touch the same cache line.
    entries: Vec<[f32; 2]>,
    /// Guide table (Chen & Asau 1974): `guide[j]` counts the CDF entries at or below
    /// (j - 1) / n, so the search for u in [k/n, (k+1)/n) only looks at
    /// `entries[guide[k]..guide[k + 3]]` (a bucket and its neighbours): one or two cache
    /// lines instead of a binary search over the whole CDF, with the same result.
    guide: Vec<u32>,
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
        let guide = guide_table(&cdf, n);
        pmf.push(0.0);
        let entries = cdf.iter().zip(&pmf).map(|(&c, &p)| [c, p]).collect();
        Distribution1D {
            entries,
            guide,
            total: if uniform { 0.0 } else { total },
        }
    }

    pub fn len(&self) -> usize {
        self.entries.len() - 1
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The normalised probability of item `i`.
    #[inline]
    pub fn pmf(&self, i: usize) -> f32 {
        self.entries[i][1]
    }

    #[inline]
    fn cdf(&self, i: usize) -> f32 {
        self.entries[i][0]
    }

    /// Sample an item: returns (index, probability, u remapped to [0,1) within the item).
    #[inline]
    pub fn sample(&self, u: f32) -> (usize, f32, f32) {
        let n = self.len();
        // First i with cdf[i+1] > u, skipping zero-probability items.
        let mut i = self.count_at_or_below(u).saturating_sub(1).min(n - 1);
        while self.pmf(i) == 0.0 && i + 1 < n {
            i += 1;
        }
        while self.pmf(i) == 0.0 && i > 0 {
            i -= 1;
        }
        let p = self.pmf(i);
        let rem = if p > 0.0 {
            ((u - self.cdf(i)) / p).clamp(0.0, 1.0 - f32::EPSILON / 2.0)
        } else {
            0.0
        };
        (i, p, rem)
    }

    /// The number of CDF entries `<= u` (`partition_point`), searched within the guide
    /// table's bucket of `u`. In f64, `u * n` is exact (a 24-bit by at most 32-bit product),
    /// so `k = floor(u n)` puts u in [k/n, (k+1)/n] and the bucket's range
    /// [(k-1)/n, (k+2)/n] holds it whatever the rounding of the table's thresholds.
    #[inline]
    fn count_at_or_below(&self, u: f32) -> usize {
        let n = self.len();
        if !(0.0..1.0).contains(&u) {
            return self.entries.partition_point(|e| e[0] <= u);
        }
        let k = ((u as f64 * n as f64) as usize).min(n - 1);
        let (lo, hi) = (self.guide[k] as usize, self.guide[k + 3] as usize);
        lo + self.entries[lo..hi].partition_point(|e| e[0] <= u)
    }
}

/// `guide[j]` = the number of `cdf` entries at or below (j - 1) / n, for j in 0..n + 3.
fn guide_table(cdf: &[f32], n: usize) -> Vec<u32> {
    let mut guide = Vec::with_capacity(n + 3);
    let mut count = 0usize;
    for j in 0..n + 3 {
        let t = (j as f64 - 1.0) / n.max(1) as f64;
        while count < cdf.len() && cdf[count] as f64 <= t {
            count += 1;
        }
        guide.push(count as u32);
    }
    guide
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
        self.marginal.pmf(y) * self.rows[y].pmf(x) * (self.width * self.height) as f32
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
            assert!((c as f32 / n as f32 - d.pmf(k)).abs() < 1e-3);
        }
    }

    #[test]
    fn guided_search_equals_binary_search() {
        // Peaked, flat, zero-run and tiny distributions; u on a fine grid, at every CDF
        // value and its float neighbours, and outside [0, 1).
        let mut rng = 0x2545_f491_u32;
        let mut next = || {
            rng ^= rng << 13;
            rng ^= rng >> 17;
            rng ^= rng << 5;
            rng as f32 / u32::MAX as f32
        };
        let shapes: Vec<Vec<f32>> = vec![
            vec![1.0],
            vec![0.0, 0.0, 3.0],
            (0..1000)
                .map(|i| if i == 500 { 1e6 } else { 1e-3 })
                .collect(),
            (0..777)
                .map(|i| if (100..600).contains(&i) { 0.0 } else { 1.0 })
                .collect(),
            (0..4096).map(|_| next().powi(8)).collect(),
        ];
        for w in &shapes {
            let d = Distribution1D::new(w);
            let mut us: Vec<f32> = (0..20_000).map(|i| i as f32 / 20_000.0).collect();
            for &[c, _] in &d.entries {
                us.extend([
                    c,
                    f32::from_bits(c.to_bits().saturating_sub(1)),
                    f32::from_bits(c.to_bits() + 1),
                ]);
            }
            us.extend([-0.5, 1.0, 1.5, f32::NAN, 1.0 - f32::EPSILON / 2.0]);
            for u in us {
                assert_eq!(
                    d.count_at_or_below(u),
                    d.entries.partition_point(|e| e[0] <= u),
                    "n {} u {u:e}",
                    w.len()
                );
            }
        }
    }

    #[test]
    fn zero_weights_are_uniform() {
        let d = Distribution1D::new(&[0.0, 0.0]);
        assert_eq!((d.len(), d.pmf(0), d.pmf(1)), (2, 0.5, 0.5));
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
