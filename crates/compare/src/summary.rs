//! A one-call summary of a history: the metrics a report table shows.

use serde::Serialize;

use crate::{
    CompareError, DecayOptions, DominantFrequency, Envelope, Extremes, LogDecrement,
    dominant_frequency, envelope, extremes, log_decrement, rms,
};

/// Extremes, RMS, dominant frequency and decay of one history in one window.
///
/// The decay metrics and the frequency are `None` when the history does not allow
/// them (too few peaks, a zero signal); the reason is then in `notes`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Extremes over the window.
    pub extremes: Extremes,
    /// RMS over the window (unit of the history).
    pub rms: f64,
    /// Dominant frequency in `[0.2, 50]` Hz, when the grid is uniform and the signal non-zero.
    pub dominant: Option<DominantFrequency>,
    /// Logarithmic decrement of the peaks.
    pub log_decrement: Option<LogDecrement>,
    /// Exponential envelope of the peaks.
    pub envelope: Option<Envelope>,
    /// Why a metric is missing, one line each.
    pub notes: Vec<String>,
}

/// Summarises the samples of `t`, `v` with `t0 ≤ t ≤ t1` (decay with `opts`'s
/// baseline and floor, over the same window).
pub fn summarize(
    t: &[f64],
    v: &[f64],
    t0: f64,
    t1: f64,
    opts: &DecayOptions,
) -> Result<Summary, CompareError> {
    let (tw, vw) = crate::window(t, v, t0, t1)?;
    let extremes = extremes(tw, vw)?;
    let rms = rms(tw, vw)?;
    let mut notes = Vec::new();
    let dominant = keep(
        dominant_frequency(tw, vw, 0.2, 50.0),
        "dominant frequency",
        &mut notes,
    );
    let o = opts.window(t0, t1);
    let log_decrement = keep(
        log_decrement(tw, vw, &o),
        "logarithmic decrement",
        &mut notes,
    );
    let envelope = keep(envelope(tw, vw, &o), "envelope", &mut notes);
    Ok(Summary {
        extremes,
        rms,
        dominant,
        log_decrement,
        envelope,
        notes,
    })
}

fn keep<T>(r: Result<T, CompareError>, what: &str, notes: &mut Vec<String>) -> Option<T> {
    match r {
        Ok(x) => Some(x),
        Err(e) => {
            notes.push(format!("{what}: {e}"));
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_of_a_damped_sine_is_consistent_with_the_parts() {
        let t: Vec<f64> = (0..=4000).map(|i| i as f64 * 1e-3).collect();
        let w = 2.0 * std::f64::consts::PI * 1.5;
        let v: Vec<f64> = t
            .iter()
            .map(|&s| (-0.05 * w * s).exp() * (w * s).sin())
            .collect();
        let s = summarize(&t, &v, 0.0, 4.0, &DecayOptions::default()).unwrap();
        assert!(s.notes.is_empty(), "{:?}", s.notes);
        // ζ = 0.05 shifts the damped frequency by 0.1 % and the Hann lobe of a
        // decaying signal is broadened: 1.5 Hz within 2 %.
        let f = s.dominant.unwrap().frequency_hz;
        assert!((f - 1.5).abs() < 0.03, "{f}");
        // envelope rate ζω within 0.5 % (undamped-ω parametrisation, ω_d ≈ ω)
        let e = s.envelope.unwrap();
        assert!((e.rate - 0.05 * w).abs() < 5e-3 * 0.05 * w, "{}", e.rate);
        let flat = summarize(&t, &vec![0.0; t.len()], 0.0, 4.0, &DecayOptions::default()).unwrap();
        assert_eq!(flat.notes.len(), 3);
    }
}
