//! Piecewise-constant distributions for importance sampling (lights by power, environment
//! texels by luminance). Pure: sampling takes the uniform number as an argument.

/// Entries per block of the two-level CDF search ([`count_at_or_below`]): 8 `[cdf, pmf]`
/// pairs are 64 bytes, one or two cache lines.
const BLOCK: usize = 8;

/// A discrete distribution over `n` items, sampled by inverting its CDF.
#[derive(Clone, Debug)]
pub struct Distribution1D {
    /// `[cdf[i], pmf[i]]` for the n items, then `[1, 0]`: cdf[i] = sum of pmf[..i] (the
    /// normalised probabilities), cdf[n] = 1. Side by side, so the search and the item's
    /// probability touch the same cache line.
    entries: Vec<[f32; 2]>,
    /// `coarse[j] = cdf[BLOCK j]`, the first level of the search: small enough to stay in
    /// cache (an eighth of the CDF), so that sampling costs one cache miss (the entries'
    /// block) where a guide table cost two dependent ones (perf, large interior).
    coarse: Vec<f32>,
    pub total: f64,
}

/// The `[cdf, pmf]` entries of a weight list (as a [`Distribution1D`] keeps them) and the total
/// weight (0 when every weight is zero and the distribution is uniform).
fn cdf_entries(weights: &[f32]) -> (Vec<[f32; 2]>, f64) {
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
    let mut entries = Vec::with_capacity(n + 1);
    let mut acc = 0.0f64;
    let mut cdf = 0.0f32;
    for &w in weights {
        let w = if uniform {
            1.0
        } else if w.is_finite() && w > 0.0 {
            w as f64
        } else {
            0.0
        };
        entries.push([cdf, (w / total) as f32]);
        acc += w;
        cdf = (acc / total) as f32;
    }
    entries.push([1.0, 0.0]);
    (entries, if uniform { 0.0 } else { total })
}

/// The first level of the search: every `BLOCK`-th CDF value.
fn coarse_of(entries: &[[f32; 2]]) -> impl Iterator<Item = f32> + '_ {
    entries.iter().step_by(BLOCK).map(|e| e[0])
}

/// Coarse arrays up to this length are counted rather than bisected (an environment map's
/// row of 512 texels has 65 coarse values).
const LINEAR_MAX: usize = 128;

/// The number of CDF entries `<= u` (`entries.partition_point(|e| e[0] <= u)`: the CDF is
/// non-decreasing), searched in two levels: the coarse values give the block, then the
/// block's (at most `BLOCK`) entries. If `j` coarse values are `<= u`, cdf[BLOCK (j - 1)] <= u
/// and (for a `j` short of the end) cdf[BLOCK j] > u, so the count lies in that block.
///
/// Both levels count the values `<= u` (a non-decreasing sequence's partition point) with
/// comparisons that do not depend on one another, where a bisection's loads each wait for
/// the one before: the coarse values of a row span five cache lines, and those misses (the
/// environment's rows, perf on the large interior) now overlap. Long coarse arrays (a power
/// distribution over many lights) are still bisected.
#[inline]
fn count_at_or_below(entries: &[[f32; 2]], coarse: &[f32], u: f32) -> usize {
    let j = coarse_count(coarse, u);
    if j == 0 {
        return 0;
    }
    let lo = (j - 1) * BLOCK;
    let hi = (lo + BLOCK).min(entries.len());
    lo + entries[lo..hi]
        .iter()
        .map(|e| (e[0] <= u) as u32)
        .sum::<u32>() as usize
}

/// The first level of [`count_at_or_below`]: how many coarse values are `<= u`.
#[inline]
fn coarse_count(coarse: &[f32], u: f32) -> usize {
    if coarse.len() <= LINEAR_MAX {
        coarse.iter().map(|&c| (c <= u) as u32).sum::<u32>() as usize
    } else {
        coarse.partition_point(|&c| c <= u)
    }
}

/// Sample an item of the distribution with these entries and coarse values: (index,
/// probability, u remapped to [0,1) within the item).
#[inline]
fn sample_entries(entries: &[[f32; 2]], coarse: &[f32], u: f32) -> (usize, f32, f32) {
    let n = entries.len() - 1;
    let pmf = |i: usize| entries[i][1];
    // First i with cdf[i+1] > u, skipping zero-probability items.
    let mut i = count_at_or_below(entries, coarse, u)
        .saturating_sub(1)
        .min(n - 1);
    while pmf(i) == 0.0 && i + 1 < n {
        i += 1;
    }
    while pmf(i) == 0.0 && i > 0 {
        i -= 1;
    }
    let p = pmf(i);
    let rem = if p > 0.0 {
        ((u - entries[i][0]) / p).clamp(0.0, super::ONE_MINUS_EPS)
    } else {
        0.0
    };
    (i, p, rem)
}

impl Distribution1D {
    /// Weights must be finite and non-negative; if they sum to zero, the distribution is
    /// uniform.
    pub fn new(weights: &[f32]) -> Self {
        let (entries, total) = cdf_entries(weights);
        Distribution1D {
            coarse: coarse_of(&entries).collect(),
            entries,
            total,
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

    /// Sample an item: returns (index, probability, u remapped to [0,1) within the item).
    #[inline]
    pub fn sample(&self, u: f32) -> (usize, f32, f32) {
        sample_entries(&self.entries, &self.coarse, u)
    }
}

/// A 2-D piecewise-constant distribution on [0,1)^2 (rows = v, columns = u).
#[derive(Clone, Debug)]
pub struct Distribution2D {
    pub width: usize,
    pub height: usize,
    /// Every row's `[cdf, pmf]` entries ([`Distribution1D`]'s), row y at `y (width + 1)`:
    /// one allocation, so a row is found without loading a per-row header first.
    rows: Vec<[f32; 2]>,
    /// Every row's coarse values, row y at `y row_coarse`.
    rows_coarse: Vec<f32>,
    row_coarse: usize,
    marginal: Distribution1D,
}

impl Distribution2D {
    pub fn new(weights: &[f32], width: usize, height: usize) -> Self {
        assert_eq!(weights.len(), width * height);
        let mut rows = Vec::with_capacity((width + 1) * height);
        let mut rows_coarse = Vec::new();
        let mut row_w = Vec::with_capacity(height);
        for row in weights.chunks(width) {
            let (entries, total) = cdf_entries(row);
            rows_coarse.extend(coarse_of(&entries));
            rows.extend_from_slice(&entries);
            row_w.push(total as f32);
        }
        Distribution2D {
            width,
            height,
            row_coarse: (width + 1).div_ceil(BLOCK),
            rows,
            rows_coarse,
            marginal: Distribution1D::new(&row_w),
        }
    }

    /// Row y's entries and coarse values.
    #[inline]
    fn row(&self, y: usize) -> (&[[f32; 2]], &[f32]) {
        let (n, m) = (self.width + 1, self.row_coarse);
        (
            &self.rows[y * n..(y + 1) * n],
            &self.rows_coarse[y * m..(y + 1) * m],
        )
    }

    /// Returns ((u, v) in [0,1)^2, density with respect to area on [0,1)^2).
    #[inline]
    pub fn sample(&self, u: glam::Vec2) -> (glam::Vec2, f32) {
        let (y, py, ry) = self.marginal.sample(u.y);
        let (entries, coarse) = self.row(y);
        let (x, px, rx) = sample_entries(entries, coarse, u.x);
        let uv = glam::Vec2::new(
            (x as f32 + rx) / self.width as f32,
            (y as f32 + ry) / self.height as f32,
        );
        (uv, py * px * (self.width * self.height) as f32)
    }

    /// Ask for the cache lines of the entries [`Distribution2D::sample`] at `u` reads last: the
    /// block of its row that holds the sampled column (the row's search up to that block runs
    /// here). A hint for a sample some paths ahead: it changes no result.
    #[inline]
    pub fn prefetch_sample(&self, u: glam::Vec2) {
        let (y, _, _) = self.marginal.sample(u.y);
        let (entries, coarse) = self.row(y);
        let lo = coarse_count(coarse, u.x).saturating_sub(1) * BLOCK;
        let hi = (lo + BLOCK).min(entries.len()) - 1;
        if let (Some(a), Some(b)) = (entries.get(lo), entries.get(hi)) {
            crate::math::prefetch::prefetch(a);
            crate::math::prefetch::prefetch(b);
        }
    }

    /// Density at (u, v) with respect to area on [0,1)^2.
    #[inline]
    pub fn pdf(&self, uv: glam::Vec2) -> f32 {
        let x = ((uv.x * self.width as f32) as usize).min(self.width - 1);
        let y = ((uv.y * self.height as f32) as usize).min(self.height - 1);
        self.marginal.pmf(y) * self.row(y).0[x][1] * (self.width * self.height) as f32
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
    fn two_level_search_equals_binary_search() {
        // Peaked, flat, zero-run and tiny distributions; u on a fine grid, at every CDF
        // value and its float neighbours, and outside [0, 1).
        let mut rng = crate::math::sampler::Sampler::new(0x2545_f491, 0, 0);
        let mut next = || rng.next_1d();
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
            // Coarse arrays just within and just beyond the counted length.
            (0..BLOCK * LINEAR_MAX - 1).map(|_| next()).collect(),
            (0..BLOCK * LINEAR_MAX).map(|_| next()).collect(),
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
            us.extend([-0.5, 1.0, 1.5, f32::NAN, crate::math::ONE_MINUS_EPS]);
            for u in us {
                assert_eq!(
                    count_at_or_below(&d.entries, &d.coarse, u),
                    d.entries.partition_point(|e| e[0] <= u),
                    "n {} u {u:e}",
                    w.len()
                );
            }
        }
    }

    #[test]
    fn rows_of_2d_sample_as_their_1d_distributions() {
        // The 2-D distribution's flattened rows give what a Distribution1D per row gives.
        let (w, h) = (37, 5);
        let weights: Vec<f32> = (0..w * h)
            .map(|i| if i % 7 == 3 { 0.0 } else { (i * i % 13) as f32 })
            .collect();
        let d = Distribution2D::new(&weights, w, h);
        let rows: Vec<Distribution1D> = weights.chunks(w).map(Distribution1D::new).collect();
        let py_of = |v: f32| ((v * h as f32) as usize).min(h - 1);
        let marginal =
            Distribution1D::new(&rows.iter().map(|r| r.total as f32).collect::<Vec<_>>());
        for i in 0..2000 {
            let u = glam::Vec2::new(
                (i as f32 * 0.618_034).fract(),
                (i as f32 * 0.754_877).fract(),
            );
            let (y, py, ry) = marginal.sample(u.y);
            let (x, px, rx) = rows[y].sample(u.x);
            let (uv, p) = d.sample(u);
            assert_eq!(uv.x.to_bits(), ((x as f32 + rx) / w as f32).to_bits());
            assert_eq!(uv.y.to_bits(), ((y as f32 + ry) / h as f32).to_bits());
            assert_eq!(p.to_bits(), (py * px * (w * h) as f32).to_bits());
            assert_eq!(
                d.pdf(uv).to_bits(),
                (marginal.pmf(py_of(uv.y))
                    * rows[py_of(uv.y)].pmf(((uv.x * w as f32) as usize).min(w - 1))
                    * (w * h) as f32)
                    .to_bits()
            );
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
