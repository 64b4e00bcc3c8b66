//! Seeded space-filling designs on the unit cube [0, 1)ᵏ.
//!
//! * [`latin_hypercube`]: each of the k coordinates takes every one of the n strata
//!   [j/n, (j+1)/n) exactly once, at a uniform position inside it; the strata are
//!   paired across coordinates by independent random permutations (ChaCha8 from the
//!   seed, so a seed gives the same design on every machine).
//! * [`sobol`]: the Sobol low-discrepancy sequence with Joe–Kuo direction numbers
//!   and hash-based Owen scrambling (the `sobol_burley` crate; the seed picks the
//!   scramble). Its points are `f32` (24 bits), ample for parameter sampling; at most
//!   2¹⁶ points and 256 dimensions. Balanced prefixes are powers of two.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::{Result, SensitivityError};

/// How the unit-cube points are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Latin hypercube ([`latin_hypercube`]).
    Lhs,
    /// Owen-scrambled Sobol sequence ([`sobol`]).
    Sobol,
}

impl Method {
    /// The design of `n` points in `k` dimensions.
    ///
    /// # Errors
    /// As [`latin_hypercube`] or [`sobol`].
    pub fn points(self, n: usize, k: usize, seed: u64) -> Result<Vec<Vec<f64>>> {
        match self {
            Method::Lhs => latin_hypercube(n, k, seed),
            Method::Sobol => sobol(n, k, seed),
        }
    }

    /// `lhs` or `sobol`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Method::Lhs => "lhs",
            Method::Sobol => "sobol",
        }
    }
}

fn at_least_one(what: &'static str, v: usize) -> Result<()> {
    if v == 0 {
        return Err(SensitivityError::Size {
            what,
            value: v,
            reason: "must be at least 1".into(),
        });
    }
    Ok(())
}

/// A Latin hypercube of `n` points in `k` dimensions (rows are points).
///
/// # Errors
/// [`SensitivityError::Size`] for `n` or `k` zero.
pub fn latin_hypercube(n: usize, k: usize, seed: u64) -> Result<Vec<Vec<f64>>> {
    at_least_one("n", n)?;
    at_least_one("k", k)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut pts = vec![vec![0.0; k]; n];
    let mut perm: Vec<usize> = (0..n).collect();
    for d in 0..k {
        // Fisher–Yates.
        for i in (1..n).rev() {
            let j = rng.random_range(0..=i);
            perm.swap(i, j);
        }
        for (i, p) in pts.iter_mut().enumerate() {
            let u: f64 = rng.random();
            // (stratum + u)/n < 1 for u < 1; min keeps it in [0, 1) after rounding.
            p[d] = ((perm[i] as f64 + u) / n as f64).min(1.0 - f64::EPSILON);
        }
    }
    Ok(pts)
}

/// Largest number of points of [`sobol`] (the crate's sequence length).
pub const SOBOL_MAX_POINTS: usize = 1 << 16;
/// Largest dimension of [`sobol`].
pub const SOBOL_MAX_DIMENSIONS: usize = 256;

/// The first `n` points of the Owen-scrambled Sobol sequence in `k` dimensions;
/// the seed (its low 32 bits mixed with the high ones) selects the scramble.
///
/// # Errors
/// [`SensitivityError::Size`] for `n` or `k` zero or above [`SOBOL_MAX_POINTS`] /
/// [`SOBOL_MAX_DIMENSIONS`].
pub fn sobol(n: usize, k: usize, seed: u64) -> Result<Vec<Vec<f64>>> {
    at_least_one("n", n)?;
    at_least_one("k", k)?;
    if n > SOBOL_MAX_POINTS {
        return Err(SensitivityError::Size {
            what: "n",
            value: n,
            reason: format!("the Sobol sequence has at most {SOBOL_MAX_POINTS} points"),
        });
    }
    if k > SOBOL_MAX_DIMENSIONS {
        return Err(SensitivityError::Size {
            what: "k",
            value: k,
            reason: format!("the Sobol sequence has at most {SOBOL_MAX_DIMENSIONS} dimensions"),
        });
    }
    let s = (seed ^ (seed >> 32)) as u32;
    Ok((0..n as u32)
        .map(|i| {
            (0..k as u32)
                .map(|d| f64::from(sobol_burley::sample(i, d, s)))
                .collect()
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn latin_hypercube_fills_every_stratum_once() {
        let (n, k) = (37, 5);
        let p = latin_hypercube(n, k, 3).unwrap();
        for d in 0..k {
            let mut seen = vec![false; n];
            for x in &p {
                assert!((0.0..1.0).contains(&x[d]));
                let s = (x[d] * n as f64).floor() as usize;
                assert!(!seen[s], "stratum {s} twice in dim {d}");
                seen[s] = true;
            }
        }
        assert_eq!(p, latin_hypercube(n, k, 3).unwrap());
        assert_ne!(p, latin_hypercube(n, k, 4).unwrap());
    }

    #[test]
    fn sobol_powers_of_two_are_stratified() {
        // A (0, m, s)-net property in one dimension: the first 2^m points of each
        // coordinate put exactly one point in each of the 2^m equal intervals.
        let p = sobol(64, 6, 11).unwrap();
        for d in 0..6 {
            let mut seen = [false; 64];
            for x in &p {
                let s = (x[d] * 64.0) as usize;
                assert!(!seen[s]);
                seen[s] = true;
            }
        }
        assert!(sobol(SOBOL_MAX_POINTS + 1, 2, 0).is_err());
        assert!(sobol(4, 0, 0).is_err());
    }
}
