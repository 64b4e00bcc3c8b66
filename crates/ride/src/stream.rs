//! The comfort and wheel-load metrics of [`crate::comfort`] and [`crate::wheel`]
//! accumulated sample by sample, in memory independent of the record length.
//!
//! - [`WeightingStream`] weights a record by overlap-save: blocks of B new samples
//!   behind the last M − B ≥ [`crate::Weighting::padding`] samples (zeros before the
//!   first: the record at rest), one FFT of size M each, the multiplier the
//!   analogue H on that grid as in [`crate::Weighting::apply`]. H sampled up to
//!   fs/2 has a small non-causal part (falling as 1/j samples before t = 0), so
//!   each block looks ahead by up to half a block; the stream then agrees with
//!   the whole-record method to about 1e-6 of the signal's peak (tested against a
//!   reference with ten times the padding, which both methods are that close to).
//! - [`ComfortAcc`] keeps the sums of a², a⁴, the peak and a running-RMS window
//!   (τ·fs squares for the linear window, one number for the exponential one).
//! - [`WheelLoadAcc`] keeps the mean and variance by Welford's update, the
//!   extremes and the off-road counts.

use std::collections::VecDeque;
use std::sync::Arc;

use rustfft::num_complex::Complex64;
use rustfft::{Fft, FftPlanner};

use crate::comfort::{
    ComfortMetrics, Integration, MTVV_RATIO_LIMIT, RunningRms, VDV_RATIO_LIMIT, comfort_categories,
};
use crate::error::{RideError, check_rate};
use crate::{Weighting, WheelLoadMetrics};

/// New samples per overlap-save block, at least (and at least the padding).
const MIN_BLOCK: usize = 4096;

/// A weighting applied to a record as it arrives (module docs).
pub struct WeightingStream {
    /// Past inputs each block sees before its first output.
    keep: usize,
    /// Outputs per block.
    hop: usize,
    forward: Arc<dyn Fft<f64>>,
    inverse: Arc<dyn Fft<f64>>,
    multiplier: Vec<Complex64>,
    /// The last `keep` inputs followed by the pending new ones.
    input: Vec<f64>,
    buf: Vec<Complex64>,
    scratch: Vec<Complex64>,
}

impl std::fmt::Debug for WeightingStream {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WeightingStream")
            .field("keep", &self.keep)
            .field("hop", &self.hop)
            .finish()
    }
}

impl WeightingStream {
    /// A stream weighting samples at rate `fs` (Hz) with `weighting`.
    pub fn new(weighting: Weighting, fs: f64) -> Result<Self, RideError> {
        weighting.check_rate(fs)?;
        let pad = weighting.padding(fs);
        let block = pad.max(MIN_BLOCK);
        let m = crate::weighting::fft_size(pad + block);
        let mut planner = FftPlanner::<f64>::new();
        let (forward, inverse) = (planner.plan_fft_forward(m), planner.plan_fft_inverse(m));
        let df = fs / m as f64;
        let scratch = vec![
            Complex64::new(0.0, 0.0);
            forward
                .get_inplace_scratch_len()
                .max(inverse.get_inplace_scratch_len())
        ];
        let multiplier: Vec<Complex64> = (0..=m / 2)
            .map(|k| weighting.response(k as f64 * df))
            .collect();
        let mut s = Self {
            keep: m - block,
            hop: block,
            forward,
            inverse,
            multiplier,
            input: Vec::new(),
            buf: vec![Complex64::new(0.0, 0.0); m],
            scratch,
        };
        // The analogue H sampled up to fs/2 is not band-limited, so the sequence it
        // multiplies by reaches a little before t = 0 (the whole-record method
        // takes those samples from after the one it weights). Each block therefore
        // emits only up to `lead` samples before its end, the samples after them
        // kept as look-ahead: `lead` is where that non-causal part has fallen
        // below WRAP_TOLERANCE of the response's peak (measured on the grid), at
        // most half a block.
        let mut impulse = vec![0.0; m];
        impulse[0] = 1.0;
        s.convolve(&impulse);
        let h: Vec<f64> = s.buf.iter().map(|c| c.re).collect();
        let peak = h.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        // Times m − j with j < m − pad lie beyond the causal tail (fallen below the
        // tolerance by `pad`), so what exceeds it there is the non-causal part.
        let lead = (1..m - pad)
            .rev()
            .find(|&j| h[m - j].abs() > crate::weighting::WRAP_TOLERANCE * peak)
            .map_or(0, |j| j + 1);
        // That part falls only as 1/j (a jump of H at fs/2): half a block bounds
        // the look-ahead, leaving about 1e-6 of the peak (see the tests).
        let lead = lead.min(block / 2);
        s.hop = block - lead;
        s.keep = m - block;
        s.input = vec![0.0; s.keep];
        Ok(s)
    }

    /// Adds the next sample; every weighted sample that is ready goes to `out`, in
    /// order.
    pub fn push(&mut self, x: f64, out: &mut impl FnMut(f64)) {
        self.input.push(x);
        if self.input.len() == self.buf.len() {
            self.run(self.hop, out);
        }
    }

    /// Weights the samples still pending (the record ends at rest: zeros follow,
    /// as after the whole-record method's record) and hands them to `out`.
    pub fn finish(mut self, out: &mut impl FnMut(f64)) {
        while self.input.len() > self.keep {
            let pending = self.input.len() - self.keep;
            self.input.resize(self.buf.len(), 0.0);
            let n = pending.min(self.hop);
            self.run(n, out);
            self.input.truncate(self.keep + pending - n);
        }
    }

    /// `buf` ← the circular convolution of `frame` (length M) with the weighting.
    fn convolve(&mut self, frame: &[f64]) {
        let m = self.buf.len();
        for (b, &x) in self.buf.iter_mut().zip(frame) {
            *b = Complex64::new(x, 0.0);
        }
        self.forward
            .process_with_scratch(&mut self.buf, &mut self.scratch);
        for (k, &h) in self.multiplier.iter().enumerate() {
            self.buf[k] *= h;
            if k != 0 && m - k != k {
                self.buf[m - k] *= h.conj();
            }
        }
        self.inverse
            .process_with_scratch(&mut self.buf, &mut self.scratch);
        let scale = 1.0 / m as f64;
        for c in &mut self.buf {
            *c *= scale;
        }
    }

    /// One overlap-save block: the outputs of the `valid` samples after `keep`;
    /// then the oldest `valid` inputs are dropped.
    fn run(&mut self, valid: usize, out: &mut impl FnMut(f64)) {
        let frame = std::mem::take(&mut self.input);
        self.convolve(&frame);
        self.input = frame;
        for c in &self.buf[self.keep..self.keep + valid] {
            out(c.re);
        }
        self.input.drain(..valid);
    }
}

/// [`crate::comfort_metrics`] of a weighted record, sample by sample.
#[derive(Debug, Clone)]
pub struct ComfortAcc {
    fs: f64,
    running: RunningRms,
    n: usize,
    sq: f64,
    quad: f64,
    peak: f64,
    /// Linear window: its squares and their sum; exponential: the state in `y`.
    window: VecDeque<f64>,
    width: usize,
    wsum: f64,
    y: f64,
    decay: f64,
    mtvv: f64,
}

impl ComfortAcc {
    /// An accumulator for a weighted record at rate `fs` (Hz).
    pub fn new(fs: f64, running: &RunningRms) -> Result<Self, RideError> {
        check_rate(fs)?;
        if !(running.tau.is_finite() && running.tau > 0.0) {
            return Err(RideError::InvalidTau { tau: running.tau });
        }
        let width = ((running.tau * fs).round() as usize).max(1);
        Ok(Self {
            fs,
            running: *running,
            n: 0,
            sq: 0.0,
            quad: 0.0,
            peak: 0.0,
            window: VecDeque::with_capacity(width + 1),
            width,
            wsum: 0.0,
            y: 0.0,
            decay: (-1.0 / (fs * running.tau)).exp(),
            mtvv: 0.0,
        })
    }

    /// Adds the next weighted sample.
    pub fn push(&mut self, a: f64) {
        let s = a * a;
        let i = self.n;
        self.n += 1;
        self.sq += s;
        self.quad += s * s;
        self.peak = self.peak.max(a.abs());
        match self.running.integration {
            Integration::Linear => {
                let w = self.width;
                // Re-summed exactly once a window length, as `running_rms` does (the
                // same terms in the same order), so the sliding add/subtract cannot
                // accumulate cancellation error on long records.
                if i >= w && (i - w).is_multiple_of(w) {
                    self.window.pop_front();
                    self.wsum = self.window.iter().sum();
                } else if i >= w {
                    self.wsum -= self.window.pop_front().unwrap_or(0.0);
                }
                self.window.push_back(s);
                self.wsum += s;
                if i + 1 >= w {
                    self.mtvv = self.mtvv.max((self.wsum.max(0.0) / w as f64).sqrt());
                }
            }
            Integration::Exponential => {
                self.y = self.decay * self.y + (1.0 - self.decay) * s;
                self.mtvv = self.mtvv.max(self.y.sqrt());
            }
        }
    }

    /// The metrics of the record (errors as [`crate::comfort_metrics`]'s).
    pub fn finish(&self) -> Result<ComfortMetrics, RideError> {
        if self.n == 0 {
            return Err(RideError::Empty {
                what: "weighted signal",
            });
        }
        if self.running.integration == Integration::Linear && self.width > self.n {
            return Err(RideError::RecordShorterThanTau {
                duration: self.n as f64 / self.fs,
                tau: self.running.tau,
            });
        }
        let rms = (self.sq / self.n as f64).sqrt();
        let vdv = (self.quad / self.fs).powf(0.25);
        let duration = self.n as f64 / self.fs;
        let ratio = |x: f64| (rms > 0.0).then(|| x / rms);
        let mtvv_ratio = ratio(self.mtvv);
        let vdv_ratio = ratio(vdv / duration.powf(0.25));
        Ok(ComfortMetrics {
            duration,
            a_w: rms,
            peak: self.peak,
            vdv,
            mtvv: self.mtvv,
            running: self.running,
            crest_factor: ratio(self.peak),
            mtvv_ratio,
            vdv_ratio,
            mtvv_ratio_exceeded: mtvv_ratio.is_some_and(|r| r > MTVV_RATIO_LIMIT),
            vdv_ratio_exceeded: vdv_ratio.is_some_and(|r| r > VDV_RATIO_LIMIT),
            categories: comfort_categories(rms),
        })
    }
}

/// [`crate::wheel_load_metrics`] of a force record, sample by sample.
#[derive(Debug, Clone)]
pub struct WheelLoadAcc {
    fs: f64,
    static_load: f64,
    n: usize,
    mean: f64,
    m2: f64,
    min: f64,
    max: f64,
    off: usize,
    lift_offs: usize,
    was_on: Option<bool>,
}

impl WheelLoadAcc {
    /// An accumulator for a force record at rate `fs` (Hz) of a tyre with static
    /// load `static_load` (N, > 0).
    pub fn new(fs: f64, static_load: f64) -> Result<Self, RideError> {
        check_rate(fs)?;
        if !(static_load.is_finite() && static_load > 0.0) {
            return Err(RideError::NonPositiveStaticLoad { value: static_load });
        }
        Ok(Self {
            fs,
            static_load,
            n: 0,
            mean: 0.0,
            m2: 0.0,
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
            off: 0,
            lift_offs: 0,
            was_on: None,
        })
    }

    /// Adds the next force `f` (N) and whether the tyre touches the road (`None`:
    /// it does when F > 0, as [`crate::wheel_load_metrics`] without flags).
    pub fn push(&mut self, f: f64, contact: Option<bool>) {
        self.n += 1;
        // Welford's update: the variance without the cancellation of Σf² − n·mean²
        // (a tyre's load is a large static part plus a small dynamic one).
        let d = f - self.mean;
        self.mean += d / self.n as f64;
        self.m2 += d * (f - self.mean);
        self.min = self.min.min(f);
        self.max = self.max.max(f);
        let on = contact.unwrap_or(f > 0.0);
        if !on {
            self.off += 1;
            if self.was_on == Some(true) {
                self.lift_offs += 1;
            }
        }
        self.was_on = Some(on);
    }

    /// The metrics of the record (an error before the first sample).
    pub fn finish(&self) -> Result<WheelLoadMetrics, RideError> {
        if self.n == 0 {
            return Err(RideError::Empty { what: "force" });
        }
        let std_dev = (self.m2.max(0.0) / self.n as f64).sqrt();
        Ok(WheelLoadMetrics {
            static_load: self.static_load,
            mean: self.mean,
            std_dev,
            dlc: std_dev / self.static_load,
            min: self.min,
            max: self.max,
            time_off_road: self.off as f64 / self.fs,
            lift_offs: self.lift_offs,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A ride-like record: a few tones across the Wk band plus a transient.
    fn record(n: usize, fs: f64) -> Vec<f64> {
        (0..n)
            .map(|i| {
                let t = i as f64 / fs;
                0.3 * (2.0 * std::f64::consts::PI * 1.3 * t).sin()
                    + 0.2 * (2.0 * std::f64::consts::PI * 7.0 * t).cos()
                    + 0.05 * (2.0 * std::f64::consts::PI * 31.0 * t).sin()
                    + if (2.0..2.05).contains(&t) { 1.0 } else { 0.0 }
            })
            .collect()
    }

    #[test]
    fn streamed_weighting_agrees_with_the_whole_record_fft() {
        let fs = 500.0;
        // Shorter than one block, exactly a few blocks, and ragged.
        for n in [1000, 3 * 4096 + 17, 25_000] {
            let x = record(n, fs);
            let whole = Weighting::Wk.apply(&x, fs).unwrap();
            // The reference: the same FFT weighting with ten times the padding, so
            // its own wrap error is negligible against both methods'.
            let mut long = x.clone();
            long.resize(n + 10 * Weighting::Wk.padding(fs), 0.0);
            let want = Weighting::Wk.apply(&long, fs).unwrap()[..n].to_vec();
            let mut got = Vec::with_capacity(n);
            let mut w = WeightingStream::new(Weighting::Wk, fs).unwrap();
            for &v in &x {
                w.push(v, &mut |y| got.push(y));
            }
            w.finish(&mut |y| got.push(y));
            assert_eq!(got.len(), n);
            let scale = want.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            let err = got
                .iter()
                .zip(&want)
                .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
            // Both wrap the same impulse response after it fell by WRAP_TOLERANCE
            // (1e-9); 1e-8 of the peak leaves a factor 10 for the FFT's rounding.
            let err_whole = whole
                .iter()
                .zip(&want)
                .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
            // The reference's own error is its wrap (1e-9 of the impulse response,
            // summed over the record). The stream adds the non-causal part beyond
            // its look-ahead: H sampled up to fs/2 has a jump there, so that part
            // falls only as 1/j (6e-4 of the peak at j = 1, 2e-6 at j = 1000,
            // measured). With half a block of look-ahead the stream is 8.8e-7 of
            // the peak off (measured at n = 12305, the whole-record method 2.8e-7):
            // 2e-6 of the peak bounds it, far below the 1e-4 that comfort results
            // are compared at.
            assert!(err <= 2e-6 * scale, "n = {n}: {err:e} of {scale:e}");
            assert!(
                err_whole <= 2e-6 * scale,
                "n = {n}: {err_whole:e} of {scale:e}"
            );
        }
    }

    #[test]
    fn streamed_comfort_and_loads_equal_the_whole_record_metrics() {
        let fs = 400.0;
        let a = record(4000, fs);
        for running in [
            RunningRms::default(),
            RunningRms {
                tau: 1.0,
                integration: Integration::Exponential,
            },
        ] {
            let want = crate::comfort_metrics(&a, fs, &running).unwrap();
            let mut acc = ComfortAcc::new(fs, &running).unwrap();
            a.iter().for_each(|&v| acc.push(v));
            let got = acc.finish().unwrap();
            // The same sums in the same order except a_w and VDV's (one pass each
            // either way): 1e-13 relative is a few roundings of 4000 terms.
            let close = |x: f64, y: f64| (x - y).abs() <= 1e-13 * y.abs();
            assert!(close(got.a_w, want.a_w) && close(got.vdv, want.vdv));
            assert!(close(got.mtvv, want.mtvv) && close(got.peak, want.peak));
            assert_eq!(got.categories, want.categories);
        }
        let f: Vec<f64> = a.iter().map(|v| 30e3 + 40e3 * v).collect();
        let flags: Vec<bool> = f.iter().map(|&x| x > 10e3).collect();
        let want = crate::wheel_load_metrics(&f, fs, 30e3, Some(&flags)).unwrap();
        let mut acc = WheelLoadAcc::new(fs, 30e3).unwrap();
        f.iter()
            .zip(&flags)
            .for_each(|(&x, &c)| acc.push(x, Some(c)));
        let got = acc.finish().unwrap();
        // Welford against the two-pass variance: 1e-12 relative (the dynamic part
        // is ~1/3 of the mean here, so little cancellation either way).
        assert!((got.dlc - want.dlc).abs() <= 1e-12 * want.dlc);
        assert!((got.mean - want.mean).abs() <= 1e-12 * want.mean);
        assert_eq!(
            (got.lift_offs, got.time_off_road > 0.0),
            (want.lift_offs, true)
        );
        assert!((got.time_off_road - want.time_off_road).abs() < 0.5 / fs);
        assert!(want.lift_offs > 0, "the record must exercise lift-off");
    }

    #[test]
    fn short_and_empty_records_are_errors() {
        let acc = ComfortAcc::new(400.0, &RunningRms::default()).unwrap();
        assert!(acc.finish().is_err());
        let mut acc = ComfortAcc::new(400.0, &RunningRms::default()).unwrap();
        (0..10).for_each(|_| acc.push(1.0));
        assert!(matches!(
            acc.finish(),
            Err(RideError::RecordShorterThanTau { .. })
        ));
        assert!(WheelLoadAcc::new(400.0, 0.0).is_err());
        assert!(WeightingStream::new(Weighting::Wk, 100.0).is_err());
    }
}
