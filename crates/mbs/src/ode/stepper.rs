//! The stepper core shared by the three methods: the interface the driver
//! calls ([`Stepper`]), the state every stepper keeps ([`Core`]: options,
//! time, the restart preamble and the head of every trial step), Hairer's
//! initial-step estimate and the step-size controller ([`StepControl`]).
//! The implicit methods add [`super::implicit::Implicit`] (Jacobian, Newton
//! matrix, Newton iteration and their refresh policy). A method file keeps
//! only its formulas: stages or difference table, error estimate, dense
//! output.

use super::{OdeError, OdeSystem, Options, Stats};

/// The time shift `δ` used to evaluate `f` on the correct side of a
/// breakpoint `t_b` (see the module docs).
pub(crate) fn breakpoint_shift(t_b: f64) -> f64 {
    256.0 * f64::EPSILON * t_b.abs().max(1.0)
}

/// Why the stepper is (re)started.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Restart {
    /// At `t0`.
    Initial,
    /// On a breakpoint (`f` jumps in `t`, the Jacobian barely changes).
    Breakpoint,
    /// After an event (the system may have switched mode).
    Event,
}

/// One adaptive method as seen by the driver.
pub(crate) trait Stepper {
    /// (Re)starts at `(t, y)`; `t_f` is the time at which `f(t, y)` is
    /// evaluated (`t`, or `t + δ` on a breakpoint). The first step is the
    /// user's `h0` at `t0`, else Hairer's estimate.
    fn restart<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
        t_f: f64,
        why: Restart,
        stats: &mut Stats,
    ) -> Result<(), OdeError<S::Error>>;

    /// Takes one accepted step (retrying internally after rejections), not
    /// beyond `t_limit`; when the step reaches `t_limit` it ends exactly on
    /// it. `limit_is_breakpoint`: evaluate `f` at `t_limit − δ` there.
    fn step<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t_limit: f64,
        limit_is_breakpoint: bool,
        stats: &mut Stats,
    ) -> Result<(), OdeError<S::Error>>;

    /// The shared state (time, options).
    fn core(&self) -> &Core;
    /// Current state.
    fn y(&self) -> &[f64];
    /// Current derivative `f(t, y)` (the FSAL stage).
    fn dy(&self) -> &[f64];
    /// Dense output on the last accepted step `[t_prev, t]`: state into `y`
    /// and its time derivative into `dy`.
    fn dense(&self, t: f64, y: &mut [f64], dy: &mut [f64]);

    /// Current time (end of the last accepted step, or the restart time).
    fn t(&self) -> f64 {
        self.core().t
    }
    /// Start of the last accepted step.
    fn t_prev(&self) -> f64 {
        self.core().t_prev
    }
}

/// Maps a system error to [`OdeError::System`].
pub(crate) fn sys_err<E>(t: f64) -> impl FnOnce(E) -> OdeError<E> {
    move |source| OdeError::System { t, source }
}

/// Weighted RMS norm `√(Σ (v_i/sk_i)² / n)` (`n ≥ 1`).
pub(crate) fn wrms(v: &[f64], sk: &[f64]) -> f64 {
    let n = v.len().max(1) as f64;
    let s: f64 = v.iter().zip(sk).map(|(x, s)| (x / s) * (x / s)).sum();
    (s / n).sqrt()
}

/// State every stepper shares: the options, the current time, the start of
/// the last accepted step and the time at which `f` (and `J`) of the
/// current state were evaluated.
#[derive(Debug, Clone)]
pub(crate) struct Core {
    pub(crate) opts: Options,
    /// Current time.
    pub(crate) t: f64,
    /// Start of the last accepted step (`t` right after a restart).
    pub(crate) t_prev: f64,
    /// Time at which `f(t, y)` was evaluated: `t`, or the side of a
    /// breakpoint (`t + δ` after a restart on it, `t − δ` after a step that
    /// landed on it).
    pub(crate) t_f: f64,
}

/// One trial step as laid out by [`Core::trial`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct Trial {
    /// Step size (clipped to land on the limit).
    pub(crate) h: f64,
    /// End of the step (`t_limit` exactly when it lands there).
    pub(crate) t_new: f64,
    /// Time of the last stage's `f`: `t_new`, or `t_limit − δ` on a
    /// breakpoint.
    pub(crate) t_eval: f64,
}

impl Core {
    pub(crate) fn new(opts: &Options) -> Self {
        Self {
            opts: *opts,
            t: 0.0,
            t_prev: 0.0,
            t_f: 0.0,
        }
    }

    /// The restart preamble: moves to `(t, y)` and writes `f(t_f, y)` into
    /// `f` (one counted right-hand side; a non-finite one is
    /// [`OdeError::NonFinite`]).
    pub(crate) fn restart<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
        t_f: f64,
        f: &mut [f64],
        stats: &mut Stats,
    ) -> Result<(), OdeError<S::Error>> {
        self.t = t;
        self.t_prev = t;
        self.t_f = t_f;
        stats.rhs_evals += 1;
        sys.rhs(t_f, y, f).map_err(sys_err(t_f))?;
        if f.iter().any(|v| !v.is_finite()) {
            return Err(OdeError::NonFinite { t });
        }
        Ok(())
    }

    /// The first step after [`Core::restart`] with `f0 = f(t_f, y)`: the
    /// user's `h0` at `t0`, else (at every restart) Hairer's estimate for a
    /// method of order `order` (one right-hand side; `y1`, `f1` scratch).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn first_step<S: OdeSystem>(
        &self,
        sys: &mut S,
        why: Restart,
        y: &[f64],
        f0: &[f64],
        order: i32,
        y1: &mut [f64],
        f1: &mut [f64],
        stats: &mut Stats,
    ) -> Result<f64, OdeError<S::Error>> {
        match (why, self.opts.h0) {
            (Restart::Initial, Some(h0)) => Ok(h0),
            _ => initial_step(sys, self.t_f, y, f0, order, &self.opts, y1, f1, stats),
        }
    }

    /// The head of every trial step of size `h` towards `t_limit`: the
    /// step budget, the step clipped to land exactly on `t_limit` when it
    /// (nearly) reaches it, the floor `max(h_min, 16 ulp(t))` (not applied
    /// to a step that lands), and the stage times.
    pub(crate) fn trial<E>(
        &self,
        h: f64,
        t_limit: f64,
        limit_is_breakpoint: bool,
        stats: &Stats,
    ) -> Result<Trial, OdeError<E>> {
        if stats.steps + stats.rejected >= self.opts.max_steps {
            return Err(OdeError::MaxSteps {
                t: self.t,
                steps: stats.steps + stats.rejected,
            });
        }
        let lands = self.t + 1.01 * h >= t_limit;
        let h = if lands { t_limit - self.t } else { h };
        if self.below_floor(h) && !lands {
            return Err(OdeError::StepSizeTooSmall { t: self.t, h });
        }
        let t_new = if lands { t_limit } else { self.t + h };
        let t_eval = if lands && limit_is_breakpoint {
            t_limit - breakpoint_shift(t_limit)
        } else {
            t_new
        };
        Ok(Trial { h, t_new, t_eval })
    }

    /// Whether `h` is below the smallest step allowed at `t`: the user's
    /// `h_min` or 16 ulp of `t`.
    pub(crate) fn below_floor(&self, h: f64) -> bool {
        h < self.opts.h_min.max(16.0 * f64::EPSILON * self.t.abs())
    }

    /// Moves to the end of the accepted `trial`.
    pub(crate) fn advance(&mut self, trial: &Trial) {
        self.t_prev = self.t;
        self.t = trial.t_new;
        self.t_f = trial.t_eval;
    }
}

/// Hairer's initial step estimate (*Solving ODEs I*, §II.4, `HINIT` of
/// dopri5.f) for a method of order `order`: `h` with `h^order` times an
/// estimate of the `order`-th derivative ≈ 0.01 in the weighted norm.
/// `f0 = f(t_f, y0)`; uses `y1`, `f1` as scratch; one call of `rhs`.
#[allow(clippy::too_many_arguments)]
fn initial_step<S: OdeSystem>(
    sys: &mut S,
    t_f: f64,
    y0: &[f64],
    f0: &[f64],
    order: i32,
    opts: &Options,
    y1: &mut [f64],
    f1: &mut [f64],
    stats: &mut Stats,
) -> Result<f64, OdeError<S::Error>> {
    let n = y0.len().max(1) as f64;
    let mut dnf = 0.0;
    let mut dny = 0.0;
    for (y, f) in y0.iter().zip(f0) {
        let sk = opts.atol + opts.rtol * y.abs();
        dnf += (f / sk) * (f / sk);
        dny += (y / sk) * (y / sk);
    }
    dnf = (dnf / n).sqrt();
    dny = (dny / n).sqrt();
    let mut h = if dnf <= 1e-5 || dny <= 1e-5 {
        1e-6
    } else {
        0.01 * dny / dnf
    };
    h = h.min(opts.h_max);
    for i in 0..y0.len() {
        y1[i] = y0[i] + h * f0[i];
    }
    sys.rhs(t_f + h, y1, f1).map_err(sys_err(t_f + h))?;
    stats.rhs_evals += 1;
    let mut der2 = 0.0;
    for i in 0..y0.len() {
        let sk = opts.atol + opts.rtol * y0[i].abs();
        let d = (f1[i] - f0[i]) / sk;
        der2 += d * d;
    }
    let der2 = (der2 / n).sqrt() / h;
    let der12 = der2.max(dnf);
    let h1 = if !der12.is_finite() {
        // A non-finite trial derivative: start small, the step loop shrinks
        // further or reports NonFinite.
        1e-6 * h
    } else if der12 <= 1e-15 {
        (h * 1e-3).max(1e-6)
    } else {
        (0.01 / der12).powf(1.0 / f64::from(order))
    };
    Ok((100.0 * h).min(h1).min(opts.h_max).max(0.0))
}

/// The step-size controller: from the weighted error norm `err` of a trial
/// of size `h`, the next size `h·clamp(safe·err^(−α)·err_old^β, fac_min,
/// fac_max)`, with no growth at the acceptance of a step that had a rejected
/// trial, and counting of rejections. Two evaluation forms of that formula
/// are kept as the methods were tuned with them (their rounding differs):
/// Hairer's PI form of dopri5.f (`h / clamp(err^α·err_old^(−β)/safe,
/// 1/fac_max, 1/fac_min)`, `err_old = max(err, 1e-4)` of the last accepted
/// step) and the elementary form (`β = 0`, `h·clamp(safe·max(err,
/// 1e-10)^(−α), …)`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct StepControl {
    /// Safety factor.
    safe: f64,
    /// Smallest factor `h_new/h`.
    fac_min: f64,
    /// Largest factor `h_new/h`.
    fac_max: f64,
    /// `α`: the exponent of the error.
    alpha: f64,
    /// `Some((β, err_old))`: Hairer's PI form.
    pi: Option<(f64, f64)>,
    /// A trial of the current step was rejected.
    rejected: bool,
}

impl StepControl {
    /// Hairer's PI controller.
    pub(crate) fn pi(safe: f64, fac_min: f64, fac_max: f64, alpha: f64, beta: f64) -> Self {
        Self {
            safe,
            fac_min,
            fac_max,
            alpha,
            pi: Some((beta, 1e-4)),
            rejected: false,
        }
    }

    /// The elementary (integral) controller `β = 0`.
    pub(crate) fn elementary(safe: f64, fac_min: f64, fac_max: f64, alpha: f64) -> Self {
        Self {
            safe,
            fac_min,
            fac_max,
            alpha,
            pi: None,
            rejected: false,
        }
    }

    /// Forgets the error history (at a restart).
    pub(crate) fn restart(&mut self) {
        if let Some((_, err_old)) = &mut self.pi {
            *err_old = 1e-4;
        }
    }

    /// Starts a new step (no trial rejected yet).
    pub(crate) fn begin_step(&mut self) {
        self.rejected = false;
    }

    /// The largest factor `h_new/h`.
    pub(crate) fn fac_max(&self) -> f64 {
        self.fac_max
    }

    /// The next step size after a trial of size `h` with error `err ≤ 1`
    /// was accepted.
    pub(crate) fn accept(&mut self, h: f64, err: f64) -> f64 {
        match &mut self.pi {
            Some((beta, err_old)) => {
                let fac = (err.powf(self.alpha) / err_old.powf(*beta) / self.safe)
                    .clamp(1.0 / self.fac_max, 1.0 / self.fac_min);
                let mut h_new = h / fac;
                if self.rejected {
                    h_new = h_new.min(h);
                }
                *err_old = err.max(1e-4);
                h_new
            }
            None => {
                let fac = self.safe * err.max(1e-10).powf(-self.alpha);
                let fac_max = if self.rejected { 1.0 } else { self.fac_max };
                h * fac.clamp(self.fac_min, fac_max)
            }
        }
    }

    /// The retry size after a trial of size `h` was rejected with error
    /// `err > 1` (finite); counts the rejection.
    pub(crate) fn reject(&mut self, h: f64, err: f64, stats: &mut Stats) -> f64 {
        self.count_rejection(stats);
        match self.pi {
            Some(_) => h / (err.powf(self.alpha) / self.safe).min(1.0 / self.fac_min),
            None => h * (self.safe * err.max(1e-10).powf(-self.alpha)).max(self.fac_min),
        }
    }

    /// [`StepControl::reject`] in the elementary form with this step's
    /// exponent `alpha` and safety factor `safe` (a variable-order method);
    /// `fac_min` for a non-finite (NaN) error.
    pub(crate) fn reject_with(
        &mut self,
        h: f64,
        err: f64,
        alpha: f64,
        safe: f64,
        stats: &mut Stats,
    ) -> f64 {
        self.count_rejection(stats);
        let factor = if err.is_finite() {
            self.fac_min.max(safe * err.max(1e-10).powf(-alpha))
        } else {
            self.fac_min
        };
        factor * h
    }

    /// A trial rejected for another reason (non-finite error, singular
    /// Newton matrix, Newton failure): the step shrinks by `factor`.
    pub(crate) fn shrink(&mut self, h: f64, factor: f64, stats: &mut Stats) -> f64 {
        self.count_rejection(stats);
        h * factor
    }

    fn count_rejection(&mut self, stats: &mut Stats) {
        stats.rejected += 1;
        self.rejected = true;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A step that nearly reaches the limit is stretched to land on it (the
    /// limit itself is assigned as the end time, so the tolerances of 1e-15
    /// s below only keep float comparisons out of the test; they are
    /// attained exactly); on a breakpoint its last stage is evaluated `δ`
    /// before it; a free step below the floor is an error.
    #[test]
    fn trial_lands_on_the_limit() {
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-15;
        let mut core = Core::new(&Options::default());
        core.t = 0.3;
        let stats = Stats::default();
        let free: Trial = core.trial::<()>(0.1, 1.0, true, &stats).unwrap();
        assert!(close(free.h, 0.1) && close(free.t_new, 0.4) && close(free.t_eval, 0.4));
        // 0.3 + 1.01·0.695 ≥ 1: lands.
        let lands: Trial = core.trial::<()>(0.695, 1.0, true, &stats).unwrap();
        assert!(close(lands.h, 0.7) && close(lands.t_new, 1.0));
        assert!(close(lands.t_eval, 1.0 - breakpoint_shift(1.0)));
        assert!(lands.t_eval < 1.0);
        let end: Trial = core.trial::<()>(0.695, 1.0, false, &stats).unwrap();
        assert!(close(end.t_eval, 1.0));
        assert!(matches!(
            core.trial::<()>(1e-20, 1.0, false, &stats),
            Err(OdeError::StepSizeTooSmall { .. })
        ));
    }

    /// Both forms of the controller evaluate
    /// `h·clamp(safe·err^(−α), fac_min, fac_max)` (β = 0, no history): equal
    /// to the closed form within 1e-15 relative (the forms differ by a few
    /// roundings of about 1.1e-16 each), clamped at both ends, and without
    /// growth after a rejection.
    #[test]
    fn controller_forms_agree_with_the_formula() {
        let (safe, fmin, fmax, alpha) = (0.9, 0.2, 5.0, 0.25);
        let h = 0.01;
        for err in [1e-12, 1e-3, 0.2, 0.7, 1.0, 3.0, 50.0, 1e6] {
            let want = h * (safe * f64::powf(err, -alpha)).clamp(fmin, fmax);
            let mut pi = StepControl::pi(safe, fmin, fmax, alpha, 0.0);
            let mut el = StepControl::elementary(safe, fmin, fmax, alpha);
            let mut stats = Stats::default();
            let got = if err <= 1.0 {
                [pi.accept(h, err), el.accept(h, err)]
            } else {
                [pi.reject(h, err, &mut stats), el.reject(h, err, &mut stats)]
            };
            for g in got {
                assert!((g - want).abs() <= 1e-15 * want, "err {err}: {g} vs {want}");
            }
        }
        let mut el = StepControl::elementary(safe, fmin, fmax, alpha);
        let mut stats = Stats::default();
        el.begin_step();
        let h2 = el.reject(h, 2.0, &mut stats);
        assert_eq!(stats.rejected, 1);
        // Relative 1e-15: one rounding of the product.
        let after = el.accept(h2, 1e-8);
        assert!(
            (after - h2).abs() <= 1e-15 * h2,
            "no growth after a rejection"
        );
        el.begin_step();
        let grown = el.accept(h2, 1e-8);
        assert!(
            (grown - fmax * h2).abs() <= 1e-15 * grown,
            "growth capped at fac_max"
        );
    }
}
