//! The integration loop shared by all methods: argument checks, output by
//! dense output, event location, breakpoints.

use road::Times;

use super::bdf::Bdf;
use super::dopri5::Dopri5;
use super::esdirk::Esdirk;
use super::stepper::{Restart, Stepper, breakpoint_shift};
use super::{EventAction, EventRecord, Method, OdeError, OdeSystem, Options, Stats, Summary};

/// Relative width of the final event bracket: `|Δt| ≤ EVENT_TOL·max(1,|t|)`.
const EVENT_TOL: f64 = 1e-12;
/// Breakpoints and the end closer than this (relative to `max(1,|t|)`) to
/// the current time count as reached: no step that short is taken.
const SNAP: f64 = 1e-13;

pub(crate) fn integrate<S: OdeSystem, F>(
    sys: &mut S,
    t0: f64,
    y0: &[f64],
    output_times: Times<'_>,
    breakpoints: &[f64],
    opts: &Options,
    sink: &mut F,
) -> Result<Summary, OdeError<S::Error>>
where
    F: FnMut(&mut S, f64, &[f64], &[f64]) -> Result<(), S::Error>,
{
    check(sys, t0, y0, output_times, breakpoints, opts)?;
    let n = y0.len();
    let (times, bps) = (output_times, breakpoints);
    match opts.method {
        Method::Dopri5 => run(sys, Dopri5::new(n, opts), t0, y0, times, bps, sink),
        Method::Esdirk => run(sys, Esdirk::new(n, opts), t0, y0, times, bps, sink),
        Method::Bdf => run(sys, Bdf::new(n, opts), t0, y0, times, bps, sink),
    }
}

fn check<S: OdeSystem>(
    sys: &S,
    t0: f64,
    y0: &[f64],
    output_times: Times<'_>,
    breakpoints: &[f64],
    opts: &Options,
) -> Result<(), OdeError<S::Error>> {
    let bad = |m: String| Err(OdeError::InvalidOptions(m));
    if !(opts.rtol.is_finite() && opts.rtol >= 1e-15) {
        return bad(format!(
            "options.rtol = {}: must be finite and ≥ 1e-15",
            opts.rtol
        ));
    }
    if !(opts.atol.is_finite() && opts.atol > 0.0) {
        return bad(format!(
            "options.atol = {}: must be finite and > 0",
            opts.atol
        ));
    }
    if let Some(h0) = opts.h0
        && !(h0.is_finite() && h0 > 0.0)
    {
        return bad(format!("options.h0 = {h0}: must be finite and > 0"));
    }
    if opts.h_max.is_nan() || opts.h_max <= 0.0 {
        return bad(format!("options.h_max = {}: must be > 0", opts.h_max));
    }
    if !(opts.h_min.is_finite() && opts.h_min >= 0.0 && opts.h_min < opts.h_max) {
        return bad(format!(
            "options.h_min = {}: must be finite, ≥ 0 and < h_max",
            opts.h_min
        ));
    }
    if opts.max_steps == 0 {
        return bad("options.max_steps = 0: must be > 0".into());
    }
    if !t0.is_finite() {
        return bad(format!("t0 = {t0}: must be finite"));
    }
    if y0.len() != sys.dim() {
        return bad(format!(
            "y0 has length {}, the system's dimension is {}",
            y0.len(),
            sys.dim()
        ));
    }
    let mut prev = t0;
    for (k, t) in output_times.iter().enumerate() {
        if !t.is_finite() || t < prev {
            return bad(format!(
                "output_times[{k}] = {t}: must be finite, ≥ t0 = {t0} and non-decreasing"
            ));
        }
        prev = t;
    }
    let mut prev = f64::NEG_INFINITY;
    for (k, &t) in breakpoints.iter().enumerate() {
        if !t.is_finite() || t < prev {
            return bad(format!(
                "breakpoints[{k}] = {t}: must be finite and non-decreasing"
            ));
        }
        prev = t;
    }
    if y0.iter().any(|v| !v.is_finite()) {
        return Err(OdeError::NonFinite { t: t0 });
    }
    Ok(())
}

/// Work vectors of the driver.
struct Work {
    y: Vec<f64>,
    dy: Vec<f64>,
    g_old: Vec<f64>,
    g_new: Vec<f64>,
    g_tmp: Vec<f64>,
    /// `armed[i]`: `g_i` has a sign reference and is monitored. A function
    /// that has just fired (or is exactly 0 at a restart) is disarmed for
    /// the first step after the restart: the restart state sits within the
    /// root tolerance of its zero, on either side, and an impact law may
    /// send the state straight back across it.
    armed: Vec<bool>,
}

/// Hands one output sample to the sink; its refusal ends the integration.
fn emit<S: OdeSystem, F>(
    sink: &mut F,
    sys: &mut S,
    t: f64,
    y: &[f64],
    dy: &[f64],
) -> Result<(), OdeError<S::Error>>
where
    F: FnMut(&mut S, f64, &[f64], &[f64]) -> Result<(), S::Error>,
{
    sink(sys, t, y, dy).map_err(|source| OdeError::Output { t, source })
}

fn run<S: OdeSystem, M: Stepper, F>(
    sys: &mut S,
    mut st: M,
    t0: f64,
    y0: &[f64],
    output_times: Times<'_>,
    breakpoints: &[f64],
    sink: &mut F,
) -> Result<Summary, OdeError<S::Error>>
where
    F: FnMut(&mut S, f64, &[f64], &[f64]) -> Result<(), S::Error>,
{
    let n = y0.len();
    let ne = sys.n_events();
    let mut sol = Summary::default();
    let Some(t_end) = output_times.last() else {
        return Ok(sol);
    };
    let mut stats = Stats::default();
    let mut w = Work {
        y: vec![0.0; n],
        dy: vec![0.0; n],
        g_old: vec![0.0; ne],
        g_new: vec![0.0; ne],
        g_tmp: vec![0.0; ne],
        armed: vec![true; ne],
    };
    // Breakpoints strictly inside (t0, t_end]; one at t0 only selects the
    // side on which f(t0) is evaluated.
    let mut bp = breakpoints.partition_point(|&b| b <= t0);
    let bp_end = breakpoints.partition_point(|&b| b <= t_end);
    let on_bp0 = breakpoints.contains(&t0);
    let t_f0 = if on_bp0 {
        t0 + breakpoint_shift(t0)
    } else {
        t0
    };
    st.restart(sys, t0, y0, t_f0, Restart::Initial, &mut stats)?;
    let mut k_out = 0;
    while k_out < output_times.len() && output_times.get(k_out) <= t0 {
        w.y.copy_from_slice(st.y());
        w.dy.copy_from_slice(st.dy());
        emit(sink, sys, t0, &w.y, &w.dy)?;
        k_out += 1;
    }
    if ne > 0 {
        sys.events(t0, y0, &mut w.g_old);
    }
    while k_out < output_times.len() {
        let t = st.t();
        let snap = SNAP * t.abs().max(1.0);
        // Breakpoints at (or a hair after) the current time are reached.
        while bp < bp_end && breakpoints[bp] <= t + snap {
            bp += 1;
        }
        if t_end - t <= snap {
            // The end is a hair away: report the current state.
            w.y.copy_from_slice(st.y());
            w.dy.copy_from_slice(st.dy());
            while k_out < output_times.len() {
                emit(sink, sys, output_times.get(k_out), &w.y, &w.dy)?;
                k_out += 1;
            }
            break;
        }
        let (t_limit, is_bp) = if bp < bp_end && breakpoints[bp] < t_end {
            (breakpoints[bp], true)
        } else {
            (t_end, bp < bp_end && breakpoints[bp] == t_end)
        };
        st.step(sys, t_limit, is_bp, &mut stats)?;
        let (ta, tb) = (st.t_prev(), st.t());
        if st.y().iter().any(|v| !v.is_finite()) {
            return Err(OdeError::NonFinite { t: ta });
        }
        if ne > 0 {
            sys.events(tb, st.y(), &mut w.g_new);
            if let Some((tr, i, dir)) = locate_earliest(sys, &st, ta, tb, &mut w) {
                while k_out < output_times.len() && output_times.get(k_out) <= tr {
                    st.dense(output_times.get(k_out), &mut w.y, &mut w.dy);
                    emit(sink, sys, output_times.get(k_out), &w.y, &w.dy)?;
                    k_out += 1;
                }
                st.dense(tr, &mut w.y, &mut w.dy);
                let action = sys.on_event(tr, &mut w.y, i, dir);
                stats.events += 1;
                sol.events.push(EventRecord {
                    t: tr,
                    index: i,
                    direction: dir,
                    y: w.y.clone(),
                });
                if action == EventAction::Stop {
                    break;
                }
                if w.y.iter().any(|v| !v.is_finite()) {
                    return Err(OdeError::NonFinite { t: tr });
                }
                st.restart(sys, tr, &w.y, tr, Restart::Event, &mut stats)?;
                sys.events(tr, &w.y, &mut w.g_old);
                for (j, armed) in w.armed.iter_mut().enumerate() {
                    *armed = j != i && w.g_old[j] != 0.0;
                }
                continue;
            }
        }
        while k_out < output_times.len() && output_times.get(k_out) <= tb {
            st.dense(output_times.get(k_out), &mut w.y, &mut w.dy);
            emit(sink, sys, output_times.get(k_out), &w.y, &w.dy)?;
            k_out += 1;
        }
        if ne > 0 {
            std::mem::swap(&mut w.g_old, &mut w.g_new);
            w.armed.fill(true);
        }
        if is_bp && tb == t_limit && k_out < output_times.len() {
            stats.breakpoints += 1;
            bp += 1;
            w.y.copy_from_slice(st.y());
            st.restart(
                sys,
                tb,
                &w.y,
                tb + breakpoint_shift(tb),
                Restart::Breakpoint,
                &mut stats,
            )?;
        }
    }
    sol.stats = stats;
    Ok(sol)
}

/// Whether `g` changed sign from `a` to `b` (the new value may be 0).
fn crossed(a: f64, b: f64) -> Option<i8> {
    if a < 0.0 && b >= 0.0 {
        Some(1)
    } else if a > 0.0 && b <= 0.0 {
        Some(-1)
    } else {
        None
    }
}

/// The earliest root of all event functions with a sign change over the
/// last step, as `(t, index, direction)`.
fn locate_earliest<S: OdeSystem, M: Stepper>(
    sys: &mut S,
    st: &M,
    ta: f64,
    tb: f64,
    w: &mut Work,
) -> Option<(f64, usize, i8)> {
    let mut best: Option<(f64, usize, i8)> = None;
    for i in 0..w.g_old.len() {
        if !w.armed[i] {
            continue;
        }
        let Some(dir) = crossed(w.g_old[i], w.g_new[i]) else {
            continue;
        };
        let hi = best.map_or(tb, |b| b.0);
        let tr = illinois(sys, st, i, ta, w.g_old[i], tb, w.g_new[i], w, hi);
        if let Some(tr) = tr
            && best.is_none_or(|b| tr < b.0)
        {
            best = Some((tr, i, dir));
        }
    }
    best
}

/// Illinois regula falsi for `g_i` on the dense output over `[a, b]`, with
/// `g_i(a)` on the old side and `g_i(b)` on the new side. Returns the
/// bracket end on the new side once the bracket is below the tolerance, or
/// `None` if the root lies beyond `hi` (a root of another function found
/// earlier).
#[allow(clippy::too_many_arguments)]
fn illinois<S: OdeSystem, M: Stepper>(
    sys: &mut S,
    st: &M,
    i: usize,
    mut a: f64,
    mut fa: f64,
    mut b: f64,
    mut fb: f64,
    w: &mut Work,
    hi: f64,
) -> Option<f64> {
    let tol = EVENT_TOL * b.abs().max(1.0);
    if hi < b {
        // Is there a sign change already before `hi`?
        st.dense(hi, &mut w.y, &mut w.dy);
        sys.events(hi, &w.y, &mut w.g_tmp);
        let fh = w.g_tmp[i];
        crossed(fa, fh)?;
        b = hi;
        fb = fh;
    }
    let mut side = 0i8;
    for _ in 0..200 {
        if b - a <= tol {
            break;
        }
        let mut c = b - fb * (b - a) / (fb - fa);
        if !(c > a && c < b) {
            c = 0.5 * (a + b);
        }
        st.dense(c, &mut w.y, &mut w.dy);
        sys.events(c, &w.y, &mut w.g_tmp);
        let fc = w.g_tmp[i];
        if crossed(fa, fc).is_some() {
            // c is on the new side (or exactly 0): it becomes b.
            b = c;
            fb = fc;
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        } else {
            a = c;
            fa = fc;
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        }
    }
    Some(b)
}
