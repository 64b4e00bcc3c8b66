//! Variance-based sensitivity indices from the Saltelli design.
//!
//! Two independent n × k matrices A and B of unit-cube points (the first and last k
//! coordinates of one 2k-dimensional design, [`crate::Method`]) and, for each input
//! i, the matrix A_B⁽ⁱ⁾: A with its column i taken from B. The model runs at the
//! n·(k + 2) rows of A, B, A_B⁽¹⁾ … A_B⁽ᵏ⁾ ([`Design::points`], in that order).
//! With f_A, f_B, f_ABi the outputs and V the variance of all of f_A and f_B:
//!
//! * first-order index, Saltelli et al. (2010), table 2 (b):
//!   S_i = (1/n) Σ_j f_B,j · (f_ABi,j − f_A,j) / V;
//! * total index, Jansen (1999), table 2 (f):
//!   ST_i = (1/2n) Σ_j (f_A,j − f_ABi,j)² / V.
//!
//! Both are unbiased for their numerators; S_i can come out slightly negative and
//! ST_i slightly above one at small n. Confidence intervals are percentile
//! bootstrap intervals over the rows j (the same resampled j in A, B and every
//! A_B⁽ⁱ⁾, ChaCha8 from a seed).

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use crate::sampling::Method;
use crate::{Result, SensitivityError, quantile};

/// The Saltelli design of `n` base rows in `k` inputs.
#[derive(Debug, Clone)]
pub struct Design {
    n: usize,
    k: usize,
    a: Vec<Vec<f64>>,
    b: Vec<Vec<f64>>,
}

/// First-order and total indices of one output.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Indices {
    /// S_i per input.
    pub first: Vec<f64>,
    /// ST_i per input.
    pub total: Vec<f64>,
    /// Variance of the output over A and B.
    pub variance: f64,
}

/// An index with its bootstrap interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Estimate {
    /// The estimate from all rows.
    pub value: f64,
    /// Lower end of the percentile bootstrap interval.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
}

/// [`Indices`] with bootstrap intervals.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct IndicesCi {
    /// S_i per input.
    pub first: Vec<Estimate>,
    /// ST_i per input.
    pub total: Vec<Estimate>,
    /// Variance of the output over A and B.
    pub variance: f64,
    /// Confidence level of the intervals.
    pub confidence: f64,
    /// Bootstrap resamples.
    pub resamples: usize,
}

/// The fewest base rows for which indices are computed: below that the variance
/// and the bootstrap are meaningless.
pub const MIN_BASE_ROWS: usize = 8;

impl Design {
    /// A design of `n` base rows (n·(k + 2) model runs) in `k` inputs.
    ///
    /// # Errors
    /// [`SensitivityError::Size`] for `n` below [`MIN_BASE_ROWS`], `k` zero, or
    /// sizes beyond the method's (Sobol: n ≤ 2¹⁶, 2k ≤ 256).
    pub fn new(n: usize, k: usize, method: Method, seed: u64) -> Result<Self> {
        if n < MIN_BASE_ROWS {
            return Err(SensitivityError::Size {
                what: "n",
                value: n,
                reason: format!("Sobol indices need at least {MIN_BASE_ROWS} base rows"),
            });
        }
        if k == 0 {
            return Err(SensitivityError::Size {
                what: "k",
                value: 0,
                reason: "needs at least one input".into(),
            });
        }
        let pts = method.points(n, 2 * k, seed)?;
        let a = pts.iter().map(|p| p[..k].to_vec()).collect();
        let b = pts.iter().map(|p| p[k..].to_vec()).collect();
        Ok(Self { n, k, a, b })
    }

    /// Base rows n.
    #[must_use]
    pub fn n(&self) -> usize {
        self.n
    }

    /// Inputs k.
    #[must_use]
    pub fn k(&self) -> usize {
        self.k
    }

    /// Model runs n·(k + 2).
    #[must_use]
    pub fn runs(&self) -> usize {
        self.n * (self.k + 2)
    }

    /// Every point to run: A, B, A_B⁽¹⁾, …, A_B⁽ᵏ⁾, n rows each.
    #[must_use]
    pub fn points(&self) -> Vec<Vec<f64>> {
        let mut out = Vec::with_capacity(self.runs());
        out.extend(self.a.iter().cloned());
        out.extend(self.b.iter().cloned());
        for i in 0..self.k {
            for (ra, rb) in self.a.iter().zip(&self.b) {
                let mut r = ra.clone();
                r[i] = rb[i];
                out.push(r);
            }
        }
        out
    }

    fn check(&self, y: &[f64]) -> Result<()> {
        if y.len() != self.runs() {
            return Err(SensitivityError::Outputs {
                got: y.len(),
                want: self.runs(),
            });
        }
        if let Some((index, &value)) = y.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(SensitivityError::NotFinite { index, value });
        }
        Ok(())
    }

    /// The indices from the outputs `y` at [`Self::points`] over the rows `rows`
    /// (indices into 0..n, repeats allowed).
    fn indices_over(&self, y: &[f64], rows: &[usize]) -> Result<Indices> {
        let n = self.n;
        let m = rows.len() as f64;
        let (fa, fb) = (&y[..n], &y[n..2 * n]);
        let mean = rows.iter().map(|&j| fa[j] + fb[j]).sum::<f64>() / (2.0 * m);
        let variance = rows
            .iter()
            .map(|&j| (fa[j] - mean).powi(2) + (fb[j] - mean).powi(2))
            .sum::<f64>()
            / (2.0 * m - 1.0);
        let scale = y
            .iter()
            .map(|v| v.abs())
            .fold(0.0, f64::max)
            .max(f64::MIN_POSITIVE);
        if variance <= 1e-24 * scale * scale {
            return Err(SensitivityError::NoVariance { variance });
        }
        let mut first = Vec::with_capacity(self.k);
        let mut total = Vec::with_capacity(self.k);
        for i in 0..self.k {
            let fab = &y[(2 + i) * n..(3 + i) * n];
            let s: f64 = rows.iter().map(|&j| fb[j] * (fab[j] - fa[j])).sum();
            let t: f64 = rows.iter().map(|&j| (fa[j] - fab[j]).powi(2)).sum();
            first.push(s / m / variance);
            total.push(t / (2.0 * m) / variance);
        }
        Ok(Indices {
            first,
            total,
            variance,
        })
    }

    /// First-order and total indices of the outputs `y` at [`Self::points`].
    ///
    /// # Errors
    /// [`SensitivityError::Outputs`] for a wrong length,
    /// [`SensitivityError::NotFinite`], [`SensitivityError::NoVariance`].
    pub fn indices(&self, y: &[f64]) -> Result<Indices> {
        self.check(y)?;
        let rows: Vec<usize> = (0..self.n).collect();
        self.indices_over(y, &rows)
    }

    /// [`Self::indices`] with percentile bootstrap intervals at `confidence` from
    /// `resamples` resamples of the rows (seeded). A resample without variance is
    /// drawn again (at most `resamples` times over).
    ///
    /// # Errors
    /// As [`Self::indices`]; [`SensitivityError::Probability`] for a confidence
    /// outside (0, 1); [`SensitivityError::Size`] for fewer than 10 resamples.
    pub fn indices_ci(
        &self,
        y: &[f64],
        confidence: f64,
        resamples: usize,
        seed: u64,
    ) -> Result<IndicesCi> {
        let rows: Vec<usize> = (0..self.n).collect();
        self.indices_ci_rows(y, &rows, confidence, resamples, seed)
    }

    /// [`Self::indices_ci`] over the base rows `rows` only (indices into 0..n):
    /// a row whose A, B or any A_B⁽ⁱ⁾ run failed is left out whole, and the
    /// outputs at left-out rows are never read (they may be NaN).
    ///
    /// # Errors
    /// As [`Self::indices_ci`]; [`SensitivityError::Size`] for fewer than
    /// [`MIN_BASE_ROWS`] rows or a row index out of range.
    pub fn indices_ci_rows(
        &self,
        y: &[f64],
        rows: &[usize],
        confidence: f64,
        resamples: usize,
        seed: u64,
    ) -> Result<IndicesCi> {
        if !(confidence > 0.0 && confidence < 1.0) {
            return Err(SensitivityError::Probability {
                what: "confidence",
                value: confidence,
            });
        }
        if resamples < 10 {
            return Err(SensitivityError::Size {
                what: "resamples",
                value: resamples,
                reason: "a bootstrap interval needs at least 10 resamples".into(),
            });
        }
        if y.len() != self.runs() {
            return Err(SensitivityError::Outputs {
                got: y.len(),
                want: self.runs(),
            });
        }
        if rows.len() < MIN_BASE_ROWS || rows.iter().any(|&j| j >= self.n) {
            return Err(SensitivityError::Size {
                what: "rows",
                value: rows.len(),
                reason: format!(
                    "needs at least {MIN_BASE_ROWS} base rows, each below {}",
                    self.n
                ),
            });
        }
        for &j in rows {
            for m in 0..self.k + 2 {
                let index = m * self.n + j;
                if !y[index].is_finite() {
                    return Err(SensitivityError::NotFinite {
                        index,
                        value: y[index],
                    });
                }
            }
        }
        let all = self.indices_over(y, rows)?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut firsts = vec![Vec::with_capacity(resamples); self.k];
        let mut totals = vec![Vec::with_capacity(resamples); self.k];
        let mut draw = vec![0; rows.len()];
        let mut tries = 0;
        while firsts[0].len() < resamples && tries < 2 * resamples {
            tries += 1;
            for r in &mut draw {
                *r = rows[rng.random_range(0..rows.len())];
            }
            let Ok(ix) = self.indices_over(y, &draw) else {
                continue;
            };
            for i in 0..self.k {
                firsts[i].push(ix.first[i]);
                totals[i].push(ix.total[i]);
            }
        }
        let alpha = (1.0 - confidence) / 2.0;
        let est = |value: f64, mut v: Vec<f64>| {
            v.sort_by(f64::total_cmp);
            Estimate {
                value,
                lo: quantile(&v, alpha).unwrap_or(f64::NAN),
                hi: quantile(&v, 1.0 - alpha).unwrap_or(f64::NAN),
            }
        };
        let got = firsts[0].len();
        Ok(IndicesCi {
            first: all
                .first
                .iter()
                .zip(firsts)
                .map(|(&s, v)| est(s, v))
                .collect(),
            total: all
                .total
                .iter()
                .zip(totals)
                .map(|(&s, v)| est(s, v))
                .collect(),
            variance: all.variance,
            confidence,
            resamples: got,
        })
    }
}
