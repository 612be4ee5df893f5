//! Chi-square goodness-of-fit machinery shared by the BSDF tests (include it with
//! `#[path = "common/chi2.rs"] mod chi2;`).
//!
//! A test draws N samples of a direction distribution, bins them over one or more *charts*
//! (maps of the unit square onto a set of directions, disjoint from each other), integrates the
//! claimed density over every bin by Gauss-Legendre quadrature, adds one cell for samples that
//! were lost (None, delta, or outside every chart), pools cells with fewer than 5 expected
//! samples, and compares with the chi-square distribution (whose survival function is
//! implemented here as the regularised upper incomplete gamma function).
//!
//! Charts: `Sphere` has equal-solid-angle bins (z = 1 - 2u, phi = 2 pi v). `HalfVector` bins the
//! half vector h of a reflection (or of a mirrored transmission) so that a narrow GGX lobe
//! spreads over many bins: its polar coordinate is
//! `u = F(theta_h) = 0.5 x / (1 + x) + 0.5 (1 - cos theta_h)`, x = tan(theta_h) / alpha,
//! half of which resolves GGX slopes of the scale alpha and half the uniform hemisphere, so
//! narrow lobes and broad (diffuse) content are both resolved, and the density per unit
//! (u, v) stays bounded even for the visible-normal tail at grazing views (~ x D(h)).
#![allow(
    dead_code,
    clippy::excessive_precision,
    clippy::neg_cmp_op_on_partial_ord
)]

use glam::DVec3;
use std::f64::consts::PI;

// ---------------------------------------------------------------------------------------------
// Chi-square distribution

/// ln Gamma(x) for x > 0 (Lanczos, g = 7, n = 9).
pub fn ln_gamma(x: f64) -> f64 {
    const C: [f64; 9] = [
        0.999_999_999_999_809_93,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_13,
        -176.615_029_162_140_59,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_571_6e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection formula.
        return (PI / (PI * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + 7.5;
    for (i, c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    0.5 * (2.0 * PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// Regularised upper incomplete gamma Q(a, x) = Gamma(a, x) / Gamma(a).
pub fn gamma_q(a: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 1.0;
    }
    let log_prefactor = -x + a * x.ln() - ln_gamma(a);
    if x < a + 1.0 {
        // Series for P(a, x).
        let mut term = 1.0 / a;
        let mut sum = term;
        let mut n = 1.0;
        while n < 10_000.0 {
            term *= x / (a + n);
            sum += term;
            if term.abs() < sum.abs() * 1e-15 {
                break;
            }
            n += 1.0;
        }
        (1.0 - sum * log_prefactor.exp()).max(0.0)
    } else {
        // Continued fraction for Q(a, x) (modified Lentz).
        let tiny = 1e-300;
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..10_000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < tiny {
                d = tiny;
            }
            c = b + an / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            let del = d * c;
            h *= del;
            if (del - 1.0).abs() < 1e-15 {
                break;
            }
        }
        (log_prefactor.exp() * h).clamp(0.0, 1.0)
    }
}

/// P(X >= chi2) for X chi-square distributed with `dof` degrees of freedom.
pub fn chi2_sf(chi2: f64, dof: usize) -> f64 {
    gamma_q(0.5 * dof as f64, 0.5 * chi2)
}

/// Per-test significance for an overall level `alpha` over `n` independent tests (Sidak).
pub fn sidak(alpha: f64, n: usize) -> f64 {
    1.0 - (1.0 - alpha).powf(1.0 / n.max(1) as f64)
}

/// Result of [`chi2_cells`].
#[derive(Clone, Debug)]
pub struct Chi2 {
    pub statistic: f64,
    pub dof: usize,
    pub p_value: f64,
    /// Set when a cell with zero expected count received samples (p = 0).
    pub impossible: Option<String>,
}

/// Pearson's chi-square over cells (observed, expected), pooling every cell with fewer than
/// `min_expected` expected samples into one cell (merged into the smallest regular cell if
/// the pool itself stays below the threshold). More than max(10, 1e-4 N) samples in cells of
/// zero expectation fail outright.
pub fn chi2_cells(cells: &[(f64, f64)], min_expected: f64) -> Chi2 {
    // Samples in cells whose quadrature gave zero: a few are the quadrature missing a sliver
    // at the edge of the support (they are pooled); more mean samples where the density is 0.
    let total: f64 = cells.iter().map(|c| c.0).sum();
    let stray: f64 = cells.iter().filter(|c| c.1 <= 0.0).map(|c| c.0).sum();
    if stray > (1e-4 * total).max(10.0) {
        let msg = format!("{stray} samples in cells where the density integrates to 0");
        return Chi2 {
            statistic: f64::INFINITY,
            dof: 0,
            p_value: 0.0,
            impossible: Some(msg),
        };
    }
    let mut regular: Vec<(f64, f64)> = Vec::new();
    let (mut po, mut pe) = (0.0, 0.0);
    for &(o, e) in cells {
        if e < min_expected {
            po += o;
            pe += e;
        } else {
            regular.push((o, e));
        }
    }
    if pe > 0.0 || po > 0.0 {
        if pe >= min_expected || regular.is_empty() {
            regular.push((po, pe));
        } else {
            let k = (0..regular.len())
                .min_by(|&a, &b| regular[a].1.partial_cmp(&regular[b].1).unwrap())
                .unwrap();
            regular[k].0 += po;
            regular[k].1 += pe;
        }
    }
    if regular.len() < 2 {
        return Chi2 {
            statistic: 0.0,
            dof: 0,
            p_value: 1.0,
            impossible: None,
        };
    }
    let statistic: f64 = regular
        .iter()
        .map(|&(o, e)| if e > 0.0 { (o - e) * (o - e) / e } else { 0.0 })
        .sum();
    let dof = regular.len() - 1;
    Chi2 {
        statistic,
        dof,
        p_value: chi2_sf(statistic, dof),
        impossible: None,
    }
}

// ---------------------------------------------------------------------------------------------
// Charts

/// What a half-vector chart maps h to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum HalfMode {
    /// The direction is h itself (to test a microfacet normal sampler).
    Identity,
    /// The direction is reflect(wo, h), accepted above the horizon.
    Reflect,
    /// The direction is the mirror image (z -> -z) of reflect(wo, h), accepted below.
    Transmit,
}

#[derive(Clone, Copy, Debug)]
pub enum Chart {
    /// The whole sphere, equal-solid-angle bins.
    Sphere,
    /// Half-vector coordinates around +z, scaled for a GGX width `alpha`.
    HalfVector {
        wo: DVec3,
        alpha: f64,
        mode: HalfMode,
    },
}

fn polar_map(alpha: f64, theta: f64) -> f64 {
    let (s, c) = theta.sin_cos();
    0.5 * s / (alpha * c + s) + 0.5 * (1.0 - c)
}

/// d(solid angle of h) / du dv = 2 pi sin(theta) / F'(theta).
fn polar_jacobian(alpha: f64, theta: f64) -> f64 {
    let (s, c) = theta.sin_cos();
    let den = alpha * c + s;
    2.0 * PI * s / (0.5 * alpha / (den * den) + 0.5 * s)
}

fn polar_inverse(alpha: f64, u: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, 0.5 * PI);
    for _ in 0..64 {
        let mid = 0.5 * (lo + hi);
        if polar_map(alpha, mid) < u {
            lo = mid
        } else {
            hi = mid
        }
    }
    0.5 * (lo + hi)
}

fn reflect(w: DVec3, h: DVec3) -> DVec3 {
    2.0 * w.dot(h) * h - w
}

fn mirror(w: DVec3) -> DVec3 {
    DVec3::new(w.x, w.y, -w.z)
}

fn azimuth01(w: DVec3) -> f64 {
    let phi = w.y.atan2(w.x);
    let v = phi / (2.0 * PI);
    if v < 0.0 { v + 1.0 } else { v }
}

impl Chart {
    /// Chart coordinates of a direction, None when the chart does not cover it.
    pub fn coords(&self, w: DVec3) -> Option<(f64, f64)> {
        match *self {
            Chart::Sphere => Some(((1.0 - w.z) * 0.5, azimuth01(w))),
            Chart::HalfVector { wo, alpha, mode } => {
                let h = match mode {
                    HalfMode::Identity if w.z > 0.0 => w,
                    HalfMode::Reflect if w.z > 0.0 => (wo + w).normalize(),
                    HalfMode::Transmit if w.z < 0.0 => (wo + mirror(w)).normalize(),
                    _ => return None,
                };
                if !(h.z > 0.0) {
                    return None;
                }
                // atan2, not acos: theta ~ alpha = 1e-4 must survive the f32 input.
                let theta = (h.x * h.x + h.y * h.y).sqrt().atan2(h.z);
                Some((polar_map(alpha, theta), azimuth01(h)))
            }
        }
    }

    /// Polar parameter of a u coordinate (theta_h for half-vector charts, z for the sphere).
    pub fn polar(&self, u: f64) -> f64 {
        match *self {
            Chart::Sphere => 1.0 - 2.0 * u,
            Chart::HalfVector { alpha, .. } => polar_inverse(alpha, u),
        }
    }

    /// Direction and Jacobian d(solid angle)/du dv at (polar(u), v), None outside the
    /// chart's accepted set.
    pub fn direction(&self, polar: f64, v: f64) -> Option<(DVec3, f64)> {
        let (sp, cp) = (2.0 * PI * v).sin_cos();
        match *self {
            Chart::Sphere => {
                let z = polar;
                let r = (1.0 - z * z).max(0.0).sqrt();
                Some((DVec3::new(r * cp, r * sp, z), 4.0 * PI))
            }
            Chart::HalfVector { wo, alpha, mode } => {
                let (st, ct) = polar.sin_cos();
                let h = DVec3::new(st * cp, st * sp, ct);
                let jac = polar_jacobian(alpha, polar);
                match mode {
                    HalfMode::Identity => Some((h, jac)),
                    HalfMode::Reflect | HalfMode::Transmit => {
                        let c = wo.dot(h);
                        let wr = reflect(wo, h);
                        if !(c > 0.0) || !(wr.z > 0.0) {
                            return None;
                        }
                        let w = if mode == HalfMode::Reflect {
                            wr
                        } else {
                            mirror(wr)
                        };
                        Some((w, jac * 4.0 * c))
                    }
                }
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Histogram test

/// Bin resolution and quadrature of a test.
#[derive(Clone, Copy, Debug)]
pub struct Resolution {
    pub u_bins: usize,
    pub v_bins: usize,
    /// Gauss-Legendre points per sub-interval (1..=4) and sub-intervals per bin and axis.
    pub gauss: usize,
    pub subdiv: usize,
}

impl Default for Resolution {
    fn default() -> Self {
        Resolution {
            u_bins: 16,
            v_bins: 32,
            gauss: 3,
            subdiv: 3,
        }
    }
}

fn gauss_legendre(n: usize) -> (&'static [f64], &'static [f64]) {
    // Nodes on [-1, 1] and weights.
    match n {
        1 => (&[0.0], &[2.0]),
        2 => (
            &[-0.577_350_269_189_625_8, 0.577_350_269_189_625_8],
            &[1.0, 1.0],
        ),
        3 => (
            &[-0.774_596_669_241_483_4, 0.0, 0.774_596_669_241_483_4],
            &[
                0.555_555_555_555_555_6,
                0.888_888_888_888_888_9,
                0.555_555_555_555_555_6,
            ],
        ),
        _ => (
            &[
                -0.861_136_311_594_052_6,
                -0.339_981_043_584_856_3,
                0.339_981_043_584_856_3,
                0.861_136_311_594_052_6,
            ],
            &[
                0.347_854_845_137_453_9,
                0.652_145_154_862_546_1,
                0.652_145_154_862_546_1,
                0.347_854_845_137_453_9,
            ],
        ),
    }
}

/// Quadrature nodes of one axis over [a, b] split into `parts`: (position, weight).
fn interval_nodes(a: f64, b: f64, parts: usize, gauss: usize) -> Vec<(f64, f64)> {
    let (x, w) = gauss_legendre(gauss);
    let h = (b - a) / parts as f64;
    let mut nodes = Vec::with_capacity(parts * x.len());
    for s in 0..parts {
        let lo = a + s as f64 * h;
        for (xi, wi) in x.iter().zip(w) {
            nodes.push((lo + 0.5 * h * (xi + 1.0), 0.5 * h * wi));
        }
    }
    nodes
}

/// Refinement factor for bins that straddle the edge of the chart's support (a reflection
/// leaving the hemisphere), where a fixed rule would miss a sliver of density.
const EDGE_REFINE: usize = 4;

/// Expected probability of every bin of `chart` under `pdf` (row-major u, v).
pub fn integrate_chart(chart: &Chart, res: &Resolution, pdf: &dyn Fn(DVec3) -> f64) -> Vec<f64> {
    let (du, dv) = (1.0 / res.u_bins as f64, 1.0 / res.v_bins as f64);
    let mut mass = vec![0.0; res.u_bins * res.v_bins];
    let integrate = |u_nodes: &[(f64, f64)], v_nodes: &[(f64, f64)]| -> f64 {
        let mut sum = 0.0;
        for &(polar, wu) in u_nodes {
            for &(v, wv) in v_nodes {
                if let Some((dir, jac)) = chart.direction(polar, v) {
                    let p = pdf(dir);
                    if p > 0.0 {
                        sum += p * jac * wu * wv;
                    }
                }
            }
        }
        sum
    };
    let to_polar = |nodes: Vec<(f64, f64)>| -> Vec<(f64, f64)> {
        nodes
            .into_iter()
            .map(|(u, w)| (chart.polar(u), w))
            .collect()
    };
    for i in 0..res.u_bins {
        let (u0, u1) = (i as f64 * du, (i + 1) as f64 * du);
        let coarse_u = to_polar(interval_nodes(u0, u1, res.subdiv, res.gauss));
        let mut fine_u: Option<Vec<(f64, f64)>> = None;
        let edge_u = [chart.polar(u0), chart.polar(u1)];
        for j in 0..res.v_bins {
            let (v0, v1) = (j as f64 * dv, (j + 1) as f64 * dv);
            let coarse_v = interval_nodes(v0, v1, res.subdiv, res.gauss);
            // Support test at the corners and the coarse nodes.
            let mut inside = 0;
            let mut total = 0;
            for &p in edge_u.iter().chain(coarse_u.iter().map(|(p, _)| p)) {
                for v in [v0, v1].into_iter().chain(coarse_v.iter().map(|n| n.0)) {
                    total += 1;
                    inside += chart.direction(p, v).is_some() as usize;
                }
            }
            mass[i * res.v_bins + j] = if inside == 0 {
                0.0
            } else if inside == total {
                integrate(&coarse_u, &coarse_v)
            } else {
                let parts = res.subdiv * EDGE_REFINE;
                let fu = fine_u
                    .get_or_insert_with(|| to_polar(interval_nodes(u0, u1, parts, res.gauss)));
                integrate(fu, &interval_nodes(v0, v1, parts, res.gauss))
            };
        }
    }
    mass
}

/// Observed counts of every bin of every chart, plus the count of lost samples.
pub fn histogram(
    charts: &[Chart],
    res: &Resolution,
    samples: impl Iterator<Item = Option<DVec3>>,
) -> (Vec<Vec<f64>>, f64) {
    let mut counts = vec![vec![0.0; res.u_bins * res.v_bins]; charts.len()];
    let mut lost = 0.0;
    'samples: for s in samples {
        if let Some(w) = s {
            for (c, chart) in charts.iter().enumerate() {
                if let Some((u, v)) = chart.coords(w) {
                    let bu = ((u * res.u_bins as f64) as usize).min(res.u_bins - 1);
                    let bv = ((v * res.v_bins as f64) as usize).min(res.v_bins - 1);
                    counts[c][bu * res.v_bins + bv] += 1.0;
                    continue 'samples;
                }
            }
        }
        lost += 1.0;
    }
    (counts, lost)
}

/// Outcome of one goodness-of-fit test, with everything needed to print it.
#[derive(Clone, Debug)]
pub struct FitReport {
    pub name: String,
    pub chi2: Chi2,
    pub observed: Vec<Vec<f64>>,
    pub expected: Vec<Vec<f64>>,
    pub lost: (f64, f64),
    pub res: Resolution,
}

impl FitReport {
    /// The observed and expected tables, bin by bin (what to look at when a test fails).
    pub fn dump(&self) -> String {
        let mut s = format!(
            "== {}: chi2 = {:.2}, dof = {}, p = {:.3e} {}\n   lost: observed {} expected {:.1}\n",
            self.name,
            self.chi2.statistic,
            self.chi2.dof,
            self.chi2.p_value,
            self.chi2.impossible.clone().unwrap_or_default(),
            self.lost.0,
            self.lost.1
        );
        for (c, (obs, exp)) in self.observed.iter().zip(&self.expected).enumerate() {
            s += &format!("   chart {c} (rows u, columns v; observed/expected)\n");
            for i in 0..self.res.u_bins {
                s += "   ";
                for j in 0..self.res.v_bins {
                    let k = i * self.res.v_bins + j;
                    s += &format!("{:.0}/{:.0} ", obs[k], exp[k]);
                }
                s += "\n";
            }
        }
        s
    }
}

/// Run one test: `samples` yields N draws (None = lost or delta), `pdf` is the claimed
/// density per unit solid angle.
pub fn fit(
    name: &str,
    charts: &[Chart],
    res: &Resolution,
    n: usize,
    samples: impl Iterator<Item = Option<DVec3>>,
    pdf: &dyn Fn(DVec3) -> f64,
) -> FitReport {
    let (observed, lost) = histogram(charts, res, samples);
    let expected: Vec<Vec<f64>> = charts
        .iter()
        .map(|c| {
            integrate_chart(c, res, pdf)
                .into_iter()
                .map(|m| m * n as f64)
                .collect()
        })
        .collect();
    let total: f64 = expected.iter().flatten().sum();
    let expected_lost = (n as f64 - total).max(0.0);
    let mut cells: Vec<(f64, f64)> = observed
        .iter()
        .flatten()
        .zip(expected.iter().flatten())
        .map(|(&o, &e)| (o, e))
        .collect();
    // A lost-sample cell with a tiny negative expectation (quadrature error) counts as zero,
    // but it must not make a handful of lost samples "impossible".
    cells.push((lost, expected_lost.max(if lost > 0.0 { 1e-9 } else { 0.0 })));
    let chi2 = chi2_cells(&cells, 5.0);
    FitReport {
        name: name.to_string(),
        chi2,
        observed,
        expected,
        lost: (lost, expected_lost),
        res: *res,
    }
}

/// Assert that every report passes at the Sidak-corrected level for an overall `alpha`,
/// printing the p-value range and the tables of every failure.
pub fn assert_all_pass(reports: &[FitReport], alpha: f64) {
    let level = sidak(alpha, reports.len());
    let pmin = reports.iter().map(|r| r.chi2.p_value).fold(1.0, f64::min);
    let pmax = reports.iter().map(|r| r.chi2.p_value).fold(0.0, f64::max);
    println!(
        "{} chi-square tests, per-test level {:.2e} (Sidak, overall {}), p in [{:.3e}, {:.3}]",
        reports.len(),
        level,
        alpha,
        pmin,
        pmax
    );
    let failures: Vec<&FitReport> = reports
        .iter()
        .filter(|r| !(r.chi2.p_value >= level))
        .collect();
    for f in &failures {
        eprintln!("{}", f.dump());
    }
    assert!(
        failures.is_empty(),
        "{} of {} chi-square tests failed: {}",
        failures.len(),
        reports.len(),
        failures
            .iter()
            .map(|f| f.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    );
}
