//! Output times of a simulation: an explicit list, or a uniform grid whose times
//! are computed when asked, so that a long record does not hold its time axis.
//!
//! Both solvers (`linear7`, `mbs`) take their sample times as [`Times`]; a slice
//! or a `Vec` converts into it, so callers with an explicit list pass it as
//! before.

/// Sample times (s): a borrowed list or the uniform grid `tᵢ = (start + i)/rate`.
///
/// The uniform grid's times are computed as `(start + i) as f64 / rate`, the
/// same expression (and so the same bits) as a list built with
/// `(0..n).map(|i| i as f64 / rate)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Times<'a> {
    /// An explicit list.
    List(&'a [f64]),
    /// `count` times `(start + i)/rate`, i = 0 … count − 1 (rate in Hz, > 0).
    Uniform {
        /// Index of the first time on the full grid.
        start: usize,
        /// Number of times.
        count: usize,
        /// Samples per second (Hz).
        rate: f64,
    },
}

impl<'a> Times<'a> {
    /// The grid 0, 1/rate, …, (count − 1)/rate.
    #[must_use]
    pub fn uniform(count: usize, rate: f64) -> Times<'static> {
        Times::Uniform {
            start: 0,
            count,
            rate,
        }
    }

    /// Number of times.
    #[must_use]
    pub fn len(&self) -> usize {
        match self {
            Times::List(t) => t.len(),
            Times::Uniform { count, .. } => *count,
        }
    }

    /// True when there are no times.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Time `i` (s).
    ///
    /// # Panics
    /// If `i ≥ len()`, like slice indexing.
    #[must_use]
    pub fn get(&self, i: usize) -> f64 {
        match self {
            Times::List(t) => t[i],
            Times::Uniform { start, count, rate } => {
                assert!(i < *count, "time index {i} out of {count}");
                (start + i) as f64 / rate
            }
        }
    }

    /// The first time, if any.
    #[must_use]
    pub fn first(&self) -> Option<f64> {
        (!self.is_empty()).then(|| self.get(0))
    }

    /// The last time, if any.
    #[must_use]
    pub fn last(&self) -> Option<f64> {
        (!self.is_empty()).then(|| self.get(self.len() - 1))
    }

    /// The times in order.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = f64> + '_ {
        (0..self.len()).map(move |i| self.get(i))
    }

    /// Times `a .. b` (indices), as a [`Times`] of the same kind.
    ///
    /// # Panics
    /// If `a > b` or `b > len()`, like slice indexing.
    #[must_use]
    pub fn range(&self, a: usize, b: usize) -> Times<'a> {
        match *self {
            Times::List(t) => Times::List(&t[a..b]),
            Times::Uniform { start, count, rate } => {
                assert!(a <= b && b <= count, "time range {a}..{b} out of {count}");
                Times::Uniform {
                    start: start + a,
                    count: b - a,
                    rate,
                }
            }
        }
    }

    /// The times from index `a` on.
    #[must_use]
    pub fn starting_at(&self, a: usize) -> Times<'a> {
        self.range(a, self.len())
    }

    /// The number of leading times for which `pred` holds, for a `pred` that is
    /// true on a prefix and false after it (as `slice::partition_point`).
    pub fn partition_point(&self, mut pred: impl FnMut(f64) -> bool) -> usize {
        let (mut lo, mut hi) = (0, self.len());
        while lo < hi {
            let mid = lo + (hi - lo) / 2;
            if pred(self.get(mid)) {
                lo = mid + 1;
            } else {
                hi = mid;
            }
        }
        lo
    }

    /// The times as a `Vec`.
    #[must_use]
    pub fn to_vec(&self) -> Vec<f64> {
        self.iter().collect()
    }
}

impl<'a> From<&'a [f64]> for Times<'a> {
    fn from(t: &'a [f64]) -> Self {
        Times::List(t)
    }
}

impl<'a> From<&'a Vec<f64>> for Times<'a> {
    fn from(t: &'a Vec<f64>) -> Self {
        Times::List(t)
    }
}

impl<'a, const N: usize> From<&'a [f64; N]> for Times<'a> {
    fn from(t: &'a [f64; N]) -> Self {
        Times::List(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_uniform_grid_is_the_list_bit_for_bit() {
        for rate in [1000.0, 300.0, 7.0, 1e4 / 3.0] {
            let list: Vec<f64> = (0..5001).map(|i| i as f64 / rate).collect();
            let grid = Times::uniform(list.len(), rate);
            assert_eq!(grid.len(), list.len());
            assert!(
                grid.iter()
                    .zip(&list)
                    .all(|(a, b)| a.to_bits() == b.to_bits())
            );
            let (l, g) = (Times::from(&list), grid.range(1234, 4321));
            assert!(
                g.iter()
                    .zip(l.range(1234, 4321).iter())
                    .all(|(a, b)| a.to_bits() == b.to_bits())
            );
            for cut in [-1.0, 0.0, 0.5, 2.0, 4.9999, 100.0] {
                assert_eq!(
                    grid.partition_point(|t| t < cut),
                    list.partition_point(|&t| t < cut)
                );
                assert_eq!(
                    g.partition_point(|t| t <= cut),
                    list[1234..4321].partition_point(|&t| t <= cut)
                );
            }
        }
        assert_eq!(Times::uniform(0, 1.0).last(), None);
    }
}
