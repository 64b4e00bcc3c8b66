//! The metrics of [`crate::extremes()`], [`crate::rms`], [`crate::difference`] and
//! [`crate::time_shift`] accumulated sample by sample, in memory independent of the
//! record length (a time-shift search keeps its lag window, nothing more).
//!
//! Each accumulator adds the same terms in the same order as the function on a
//! whole record, so its result is the same number, bit for bit, for records on one
//! grid (the pair accumulators take `a` and `b` on the same time grid; the
//! whole-record functions also interpolate between grids).

use crate::{CompareError, Difference, Extremes, TimeShift};

/// Running [`Extremes`] (the first sample of a repeated extreme, as
/// [`crate::extremes()`]).
#[derive(Debug, Clone, Copy, Default)]
pub struct ExtremesAcc {
    best: Option<Extremes>,
}

impl ExtremesAcc {
    /// Adds the sample `v` at time `t`.
    pub fn push(&mut self, t: f64, v: f64) {
        match &mut self.best {
            None => {
                self.best = Some(Extremes {
                    max: v,
                    t_max: t,
                    min: v,
                    t_min: t,
                    peak_to_peak: 0.0,
                })
            }
            Some(e) => {
                if v > e.max {
                    e.max = v;
                    e.t_max = t;
                }
                if v < e.min {
                    e.min = v;
                    e.t_min = t;
                }
                e.peak_to_peak = e.max - e.min;
            }
        }
    }

    /// The extremes so far (an error before the first sample, as
    /// [`crate::extremes()`] of an empty record).
    pub fn finish(&self) -> Result<Extremes, CompareError> {
        self.best.ok_or(CompareError::TooFewSamples {
            what: "extremes",
            got: 0,
            need: 1,
        })
    }
}

/// Running trapezoidal RMS √(∫v² dt / T), as [`crate::rms`].
#[derive(Debug, Clone, Copy, Default)]
pub struct RmsAcc {
    first: Option<f64>,
    last: Option<(f64, f64)>,
    acc: f64,
    n: usize,
}

impl RmsAcc {
    /// Adds the sample `v` at time `t` (times increasing).
    pub fn push(&mut self, t: f64, v: f64) {
        if let Some((tp, vp)) = self.last {
            self.acc += 0.5 * (v * v + vp * vp) * (t - tp);
        } else {
            self.first = Some(t);
        }
        self.last = Some((t, v));
        self.n += 1;
    }

    /// The RMS so far (an error with fewer than two samples).
    pub fn finish(&self) -> Result<f64, CompareError> {
        match (self.first, self.last) {
            (Some(t0), Some((t1, _))) if self.n >= 2 => Ok((self.acc / (t1 - t0)).sqrt()),
            _ => Err(CompareError::TooFewSamples {
                what: "rms",
                got: self.n,
                need: 2,
            }),
        }
    }
}

/// Running [`Difference`] of `b` against `a`, both sampled at the same times.
#[derive(Debug, Clone, Copy, Default)]
pub struct DifferenceAcc {
    n: usize,
    t0: f64,
    last: (f64, f64, f64),
    dmax: (f64, f64),
    dd: f64,
    aa: f64,
    bb: f64,
    ab: f64,
}

impl DifferenceAcc {
    /// Adds the pair `(a, b)` at time `t` (times increasing).
    pub fn push(&mut self, t: f64, a: f64, b: f64) {
        let d = (b - a).abs();
        if self.n == 0 {
            self.t0 = t;
            self.dmax = (-1.0, t);
        } else {
            let (tp, ap, bp) = self.last;
            let h = t - tp;
            self.dd += 0.5 * ((b - a).powi(2) + (bp - ap).powi(2)) * h;
            self.aa += 0.5 * (a * a + ap * ap) * h;
            self.bb += 0.5 * (b * b + bp * bp) * h;
            self.ab += 0.5 * (a * b + ap * bp) * h;
        }
        if d > self.dmax.0 {
            self.dmax = (d, t);
        }
        self.last = (t, a, b);
        self.n += 1;
    }

    /// The difference metrics so far (an error with fewer than two pairs).
    pub fn finish(&self) -> Result<Difference, CompareError> {
        if self.n < 2 {
            return Err(CompareError::TooFewSamples {
                what: "history a",
                got: self.n,
                need: 2,
            });
        }
        let span = self.last.0 - self.t0;
        let rms_diff = (self.dd / span).sqrt();
        let (aa, bb, ab) = (self.aa, self.bb, self.ab);
        Ok(Difference {
            max_abs_diff: self.dmax.0,
            t_max_abs_diff: self.dmax.1,
            rms_diff,
            rel_rms_diff: (aa > 0.0).then(|| rms_diff / (aa / span).sqrt()),
            correlation: (aa > 0.0 && bb > 0.0).then(|| (ab / (aa * bb).sqrt()).clamp(-1.0, 1.0)),
            t_start: self.t0,
            t_end: self.last.0,
            samples: self.n,
        })
    }
}

/// Running [`TimeShift`] of `b` against `a` on a uniform grid of `n` samples
/// spaced `dt`, searched within `|s| ≤ max_lag`: it keeps the last `L` samples of
/// each history and three sums per lag (L = ⌊max_lag/dt⌋, at most n − 2, as
/// [`crate::time_shift`]).
#[derive(Debug, Clone)]
pub struct TimeShiftAcc {
    dt: f64,
    lmax: usize,
    /// The last `lmax + 1` samples of a and b, ring buffers indexed by i mod (lmax + 1).
    ra: Vec<f64>,
    rb: Vec<f64>,
    /// Per lag k = −L … L (index k + L): Σ a_i b_{i+k}, Σ a_i², Σ b_{i+k}².
    s: Vec<[f64; 3]>,
    j: usize,
}

impl TimeShiftAcc {
    /// A search over `n` samples spaced `dt` (s) within `|s| ≤ max_lag` (s).
    pub fn new(n: usize, dt: f64, max_lag: f64) -> Result<Self, CompareError> {
        if !(max_lag >= 0.0 && max_lag.is_finite()) {
            return Err(CompareError::InvalidOption {
                name: "max_lag",
                reason: format!("{max_lag} s is not a non-negative duration"),
            });
        }
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(CompareError::InvalidOption {
                name: "dt",
                reason: format!("{dt} s is not a positive step"),
            });
        }
        let lmax = ((max_lag / dt).floor() as usize).min(n.saturating_sub(2));
        Ok(Self {
            dt,
            lmax,
            ra: vec![0.0; lmax + 1],
            rb: vec![0.0; lmax + 1],
            s: vec![[0.0; 3]; 2 * lmax + 1],
            j: 0,
        })
    }

    /// Adds the pair `(a_j, b_j)` of the next sample j.
    ///
    /// Each product a_i·b_{i+k} is added when the later of its two samples
    /// arrives; for one lag that is in increasing i, the order of the
    /// whole-record sum.
    pub fn push(&mut self, a: f64, b: f64) {
        let (j, l, w) = (self.j, self.lmax, self.lmax + 1);
        self.ra[j % w] = a;
        self.rb[j % w] = b;
        // k ≤ 0: pairs (i = j, b_{j+k}), k = 0 first, then the negative lags.
        for d in 0..=l.min(j) {
            let y = self.rb[(j - d) % w];
            let s = &mut self.s[l - d];
            s[0] += a * y;
            s[1] += a * a;
            s[2] += y * y;
        }
        // k > 0: pairs (a_{j−k}, b_j).
        for k in 1..=l.min(j) {
            let x = self.ra[(j - k) % w];
            let s = &mut self.s[l + k];
            s[0] += x * b;
            s[1] += x * x;
            s[2] += b * b;
        }
        self.j += 1;
    }

    /// The shift found (errors as [`crate::time_shift`]'s).
    pub fn finish(&self) -> Result<TimeShift, CompareError> {
        let c: Vec<f64> = self
            .s
            .iter()
            .map(|&[s, saa, sbb]| {
                if saa > 0.0 && sbb > 0.0 {
                    s / (saa * sbb).sqrt()
                } else {
                    f64::NEG_INFINITY
                }
            })
            .collect();
        crate::pair::refine_shift(&c, self.lmax, self.dt)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A record with shifted, scaled and noisy copies: enough structure for
    /// every metric to be non-trivial.
    fn records(n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let t: Vec<f64> = (0..n).map(|i| i as f64 * 1e-3).collect();
        let a: Vec<f64> = t
            .iter()
            .map(|&x| (-(x - 0.4).powi(2) * 30.0).exp() * (17.0 * x).sin())
            .collect();
        let b: Vec<f64> = t
            .iter()
            .map(|&x| 0.8 * (-(x - 0.43).powi(2) * 30.0).exp() * (17.0 * (x - 0.03)).sin())
            .collect();
        (t, a, b)
    }

    // The accumulators add the same terms in the same order as the whole-record
    // functions, so the results agree to the last bit; 0 ulp is asserted through a
    // relative bound of 1e-15 (one rounding of headroom, never an equality).
    fn close(x: f64, y: f64) -> bool {
        (x - y).abs() <= 1e-15 * x.abs().max(y.abs()) + f64::MIN_POSITIVE
    }

    #[test]
    fn streamed_metrics_equal_the_whole_record_functions() {
        let (t, a, b) = records(1500);
        let (mut e, mut r, mut d) = (
            ExtremesAcc::default(),
            RmsAcc::default(),
            DifferenceAcc::default(),
        );
        let mut s = TimeShiftAcc::new(t.len(), 1e-3, 0.2).unwrap();
        for i in 0..t.len() {
            e.push(t[i], a[i]);
            r.push(t[i], a[i]);
            d.push(t[i], a[i], b[i]);
            s.push(a[i], b[i]);
        }
        let (e, ew) = (e.finish().unwrap(), crate::extremes(&t, &a).unwrap());
        assert!(close(e.max, ew.max) && close(e.t_max, ew.t_max));
        assert!(close(e.min, ew.min) && close(e.t_min, ew.t_min));
        assert!(close(r.finish().unwrap(), crate::rms(&t, &a).unwrap()));
        let (d, dw) = (
            d.finish().unwrap(),
            crate::difference(&t, &a, &t, &b).unwrap(),
        );
        assert!(close(d.max_abs_diff, dw.max_abs_diff));
        assert!(close(d.t_max_abs_diff, dw.t_max_abs_diff));
        assert!(close(d.rms_diff, dw.rms_diff));
        assert!(close(d.correlation.unwrap(), dw.correlation.unwrap()));
        assert!(close(d.rel_rms_diff.unwrap(), dw.rel_rms_diff.unwrap()));
        let (s, sw) = (
            s.finish().unwrap(),
            crate::time_shift(&t, &a, &t, &b, 0.2).unwrap(),
        );
        assert!(close(s.shift, sw.shift) && close(s.correlation, sw.correlation));
        // And the shift is the one built in (30 ms, to the 1 ms grid's parabola).
        assert!((s.shift - 0.03).abs() < 1e-3, "{}", s.shift);
    }

    #[test]
    fn a_lag_window_longer_than_the_record_is_clamped_as_the_whole_record_search() {
        let (t, a, b) = records(50);
        let mut s = TimeShiftAcc::new(t.len(), 1e-3, 1.0).unwrap();
        for i in 0..t.len() {
            s.push(a[i], b[i]);
        }
        let (s, sw) = (
            s.finish().unwrap(),
            crate::time_shift(&t, &a, &t, &b, 1.0).unwrap(),
        );
        assert!(close(s.shift, sw.shift) && close(s.correlation, sw.correlation));
    }

    #[test]
    fn empty_and_zero_records_are_errors_not_numbers() {
        assert!(ExtremesAcc::default().finish().is_err());
        let mut r = RmsAcc::default();
        r.push(0.0, 1.0);
        assert!(r.finish().is_err());
        let mut s = TimeShiftAcc::new(10, 1e-3, 0.002).unwrap();
        for _ in 0..10 {
            s.push(0.0, 0.0);
        }
        assert!(s.finish().is_err());
        assert!(TimeShiftAcc::new(10, 1e-3, -1.0).is_err());
    }
}
