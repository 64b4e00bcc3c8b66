//! Time integration of ordinary differential equations `y' = f(t, y)`:
//! adaptive explicit and implicit Runge–Kutta methods with dense output,
//! event location and discontinuity breakpoints.
//!
//! This module is generic: it knows nothing of bodies. A model implements
//! [`OdeSystem`] and calls [`integrate`].
//!
//! # Methods
//! * [`Method::Dopri5`] — Dormand–Prince 5(4) (Hairer, Nørsett & Wanner,
//!   *Solving ODEs I*, §II.5): 7 stages, FSAL (6 new right-hand sides per
//!   step), error estimated by the embedded 4th-order solution, Hairer's PI
//!   step-size controller (β = 0.04), automatic initial step, 4th-order
//!   continuous extension (Dormand–Prince dense output). For non-stiff
//!   problems; its stability region limits `h·|λ| ≲ 3.3`.
//! * [`Method::Esdirk`] — Kennedy & Carpenter's ESDIRK4(3)6L\[2\]SA (the
//!   implicit half of ARK4(3)6L\[2\]SA, *Appl. Numer. Math.* 44, 2003):
//!   6 stages, explicit first stage, `γ = 1/4`, stiffly accurate and
//!   L-stable, 4th order with an embedded 3rd-order error estimate and a
//!   3rd-order dense output. Each implicit stage solves
//!   `z − hγ f(t + c_i h, z) = ψ_i` by modified Newton with the matrix
//!   `I − hγJ`: the Jacobian `J` is kept across steps, breakpoints and
//!   events until Newton fails, converges slowly (contraction > 0.5), or has
//!   spent more extra iterations than a new Jacobian costs
//!   ([`OdeSystem::jacobian_cost`]), and
//!   the LU factors are kept while `h` is unchanged (a proposed growth by
//!   less than 20 % is declined to keep them). A step whose Newton iteration
//!   diverges is retried with a fresh Jacobian, then with a quarter of the
//!   step. Stage values are predicted by extrapolating the previous step's
//!   dense output. When `J` has the block form `[[0, I], [A, B]]` of a
//!   second-order system `y = (q, q̇)` (checked exactly on every Jacobian;
//!   forward differences reproduce those rows exactly), the Newton system is
//!   reduced to the half-size `I − hγB − (hγ)²A`: 8× less factorisation and
//!   2× less solve work. The error estimate is filtered by
//!   `(I − hγJ)⁻¹` (Shampine's device, as in Radau5) so that stiff,
//!   strongly damped components do not dictate the step.
//! * [`Method::Bdf`] — variable-order (1–5), variable-step NDF/BDF
//!   multistep method in the quasi-constant step form of Shampine &
//!   Reichelt's `ode15s` (numerical differentiation formulas at orders 1–4,
//!   BDF5 at order 5), as in SciPy's `BDF`: one implicit equation per step,
//!   solved by modified Newton with `I − (h/α_k)J` (half size for a
//!   second-order system, as above); order and step chosen after `k + 1`
//!   equal steps from the error estimates of orders `k − 1, k, k + 1`;
//!   the interpolating polynomial as dense output; restarts at order 1. It
//!   needs the fewest right-hand sides per step (1–3) but is not A-stable
//!   above order 2: lightly damped stiff oscillations (|λ|h ≳ 1 at an angle
//!   near 90°) hold its step down, and its global error per tolerance is
//!   larger than the Runge–Kutta methods' (see `tests/ode_stiff.rs`). Best
//!   on stiff problems whose fast modes are strongly damped.
//!
//! # Structure
//! One loop (`driver.rs`) drives every method through the same stepper
//! interface: argument checks, output by dense output, event location,
//! breakpoints. What the methods share lives in one core, so that a method
//! file holds only its formulas (tableau or difference table, error
//! estimate, dense output) and the order of its operations in a step:
//! * `stepper.rs` — the stepper interface; the state every method keeps
//!   (options, time, the time at which `f` of the current state was
//!   evaluated); the restart preamble (`f` at the restart with its
//!   finiteness check, the first step: the user's `h0` at `t0`, else
//!   Hairer's estimate); the head of every trial step (step budget,
//!   landing exactly on the next breakpoint or the end, the step floor,
//!   the breakpoint side of the last stage); the step-size controller
//!   (safety factor, bounds of `h_new/h`, no growth right after a rejection;
//!   Hairer's PI form for DOPRI5, the elementary form for ESDIRK and BDF,
//!   each method giving its constants).
//! * `implicit.rs` — what ESDIRK and BDF share: the Jacobian and the Newton
//!   matrix (with the half-size second-order reduction of `lu.rs`), the
//!   modified Newton iteration with Hairer & Wanner's convergence monitor,
//!   and the refresh policy (when `J` and the LU factors are renewed, the
//!   retry after a Newton failure), with each method's constants.
//!
//! # Error control
//! With the weights `sc_i = atol + rtol·max(|y_i(t)|, |y_i(t+h)|)` (BDF:
//! `atol + rtol·|y_i(t+h)|`) a step is accepted when the weighted RMS norm
//! of the local error estimate is ≤ 1.
//!
//! # Events
//! After every accepted step the integrator evaluates the system's event
//! functions `g_i` at the step end. A sign change (from `< 0` to `≥ 0`,
//! direction +1, or from `> 0` to `≤ 0`, direction −1) is located on the
//! dense output by the Illinois variant of regula falsi to a bracket of
//! width `|Δt| ≤ 1e-12·max(1, |t|)` s; the reported time is the bracket end
//! on the new side of zero. The earliest root of all event functions wins;
//! outputs up to it are written, [`OdeSystem::on_event`] is called and the
//! integrator restarts there (FSAL derivative and step history are reset;
//! the implicit method also refreshes its Jacobian). The restart state lies
//! within the root tolerance of the zero, on either side, so the function
//! that fired (and any that is exactly 0 there) is not monitored during the
//! first step after the restart; its sign at that step's end becomes the
//! new reference. Two sign changes of the same `g_i` within one step, or a
//! second zero of the fired function within the first step after it, are
//! not seen (that first step starts from the small automatic initial step).
//!
//! # Breakpoints
//! Times where `f` is discontinuous in `t` (road-profile edges). No step
//! crosses one: the step that reaches it lands on it exactly and the
//! integrator restarts there. `f` is never evaluated exactly at a
//! breakpoint `t_b`: a stage that falls on it from the left is evaluated at
//! `t_b − δ` and the restart derivative at `t_b + δ`, with
//! `δ = 256·ε·max(1, |t_b|)` (≈ 5.7e-14 s for `t_b ≤ 1`), so piecewise
//! definitions see the side they belong to even after the rounding of
//! `t_b = x_b / v`.
//!
//! # Output
//! `y` and `y'` at the requested times only, from the dense output of the
//! step that contains each time (never by stepping onto output times):
//! collected in a [`Solution`] by [`integrate`], or handed one by one to a
//! sink by [`integrate_with`], which stores nothing per output time.
//!
//! # Allocation
//! All work vectors are allocated once per call of [`integrate`]; a step
//! allocates nothing. The default finite-difference Jacobian allocates three
//! vectors per Jacobian evaluation (rare events, not steps); [`integrate`]'s
//! solution allocates its output vectors, one pair per output time
//! ([`integrate_with`] none).
//!
//! ```
//! use mbs::ode::{integrate, Method, OdeSystem, Options};
//!
//! /// y' = −y, y(0) = 1.
//! struct Decay;
//! impl OdeSystem for Decay {
//!     type Error = std::convert::Infallible;
//!     fn dim(&self) -> usize { 1 }
//!     fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Self::Error> {
//!         dy[0] = -y[0];
//!         Ok(())
//!     }
//! }
//!
//! for method in [Method::Dopri5, Method::Esdirk, Method::Bdf] {
//!     let opts = Options { method, rtol: 1e-8, atol: 1e-12, ..Options::default() };
//!     let sol = integrate(&mut Decay, 0.0, &[1.0], &[0.5, 1.0], &[], &opts).unwrap();
//!     // Tolerance: 1e-8 relative requested, global error a few times that.
//!     assert!((sol.y[1][0] - (-1.0f64).exp()).abs() < 1e-7);
//!     assert!((sol.dy[1][0] + (-1.0f64).exp()).abs() < 1e-7);
//! }
//! ```

mod bdf;
mod dopri5;
mod driver;
mod error;
mod esdirk;
mod implicit;
/// The dense LU of the implicit integrators (public only for the `lu` benchmark).
#[doc(hidden)]
pub mod lu;
pub mod samples;
mod stepper;

pub use error::OdeError;

use nalgebra::DMatrix;

/// A first-order system `y' = f(t, y)` of dimension [`OdeSystem::dim`].
///
/// Units are the caller's; the integrator only needs `t` in the same unit as
/// the output times and tolerances consistent with `y`.
pub trait OdeSystem {
    /// The error of [`OdeSystem::rhs`] and [`OdeSystem::jacobian`]; it comes
    /// back unchanged (with the time) in [`OdeError::System`].
    type Error: std::fmt::Display + std::fmt::Debug;

    /// Dimension of `y`.
    fn dim(&self) -> usize;

    /// Writes `f(t, y)` into `dy` (both of length [`OdeSystem::dim`]).
    /// An `Err` aborts the integration with [`OdeError::System`].
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Self::Error>;

    /// Writes `∂f/∂y` at `(t, y)` into `jac` (`dim × dim`, already sized).
    /// Only the implicit method calls it. The default uses forward
    /// differences ([`finite_difference_jacobian`]: `dim + 1` calls of
    /// [`OdeSystem::rhs`]).
    fn jacobian(&mut self, t: f64, y: &[f64], jac: &mut DMatrix<f64>) -> Result<(), Self::Error> {
        finite_difference_jacobian(self, t, y, jac)
    }

    /// Cost of one [`OdeSystem::jacobian`] call in right-hand-side
    /// evaluations. The implicit method refreshes `J` once the extra Newton
    /// iterations spent with a stale one exceed this. Default `dim + 1` (the
    /// forward-difference Jacobian); override it when the Jacobian is
    /// assembled more cheaply.
    fn jacobian_cost(&self) -> usize {
        self.dim() + 1
    }

    /// Number of event functions (zero crossings to locate). Default 0.
    fn n_events(&self) -> usize {
        0
    }

    /// Writes the event function values `g_i(t, y)` into `g` (length
    /// [`OdeSystem::n_events`]); each must be continuous in `(t, y)` between
    /// events.
    fn events(&mut self, _t: f64, _y: &[f64], _g: &mut [f64]) {}

    /// Called when event `i` has been located at `(t, y)`, with `dir` = +1
    /// when `g_i` rose through 0 and −1 when it fell. The system may switch
    /// an internal mode (tyre in contact / airborne) and modify `y` (an
    /// impact law); the integrator restarts from the returned state.
    fn on_event(&mut self, _t: f64, _y: &mut [f64], _i: usize, _dir: i8) -> EventAction {
        EventAction::Continue
    }
}

/// What to do after an event.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EventAction {
    /// Restart the integrator at the event and go on.
    Continue,
    /// End the integration at the event ([`Solution`] holds the outputs up
    /// to and including the event time).
    Stop,
}

/// The integration method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum Method {
    /// Dormand–Prince 5(4), explicit, with 4th-order dense output.
    #[default]
    Dopri5,
    /// Kennedy–Carpenter ESDIRK4(3)6L\[2\]SA, implicit, L-stable, with
    /// 3rd-order dense output and modified Newton.
    Esdirk,
    /// Variable-order (1–5) NDF/BDF multistep method, implicit, with the
    /// interpolating polynomial as dense output and modified Newton.
    Bdf,
}

/// Integrator options. Times in the unit of `t` (s for the models here).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// The method.
    pub method: Method,
    /// Relative tolerance, > 0 (and ≥ 1e-15: below that no double-precision
    /// method can deliver).
    pub rtol: f64,
    /// Absolute tolerance, > 0, in the unit of `y`.
    pub atol: f64,
    /// Initial step (> 0); `None`: Hairer's automatic estimate.
    pub h0: Option<f64>,
    /// Largest step, > 0 (may be infinite).
    pub h_max: f64,
    /// Smallest step, ≥ 0; a smaller proposal raises
    /// [`OdeError::StepSizeTooSmall`]. 0: only the 16-ulp-of-`t` floor.
    pub h_min: f64,
    /// Largest number of attempted (accepted + rejected) steps, > 0.
    pub max_steps: usize,
}

impl Default for Options {
    /// Dopri5, rtol 1e-6, atol 1e-9, automatic h0, no h_max, no h_min,
    /// 1 000 000 steps.
    fn default() -> Self {
        Self {
            method: Method::Dopri5,
            rtol: 1e-6,
            atol: 1e-9,
            h0: None,
            h_max: f64::INFINITY,
            h_min: 0.0,
            max_steps: 1_000_000,
        }
    }
}

/// The result of [`integrate`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Solution {
    /// Output times (the requested ones, up to a `Stop` event).
    pub t: Vec<f64>,
    /// `y[k]` is the state at `t[k]`.
    pub y: Vec<Vec<f64>>,
    /// `dy[k]` is `y'` at `t[k]` (from the dense output's derivative).
    pub dy: Vec<Vec<f64>>,
    /// Located events, in time order.
    pub events: Vec<EventRecord>,
    /// Work statistics.
    pub stats: Stats,
}

/// What [`integrate_with`] returns: everything of a [`Solution`] but the
/// samples, which went to the sink.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Summary {
    /// Located events, in time order.
    pub events: Vec<EventRecord>,
    /// Work statistics.
    pub stats: Stats,
}

/// One located event.
#[derive(Debug, Clone, PartialEq)]
pub struct EventRecord {
    /// Event time (the end of the located bracket on the new side of zero).
    pub t: f64,
    /// Index of the event function.
    pub index: usize,
    /// +1: `g` rose through 0; −1: it fell.
    pub direction: i8,
    /// State at the event after [`OdeSystem::on_event`] (the restart state).
    pub y: Vec<f64>,
}

/// Work statistics of one [`integrate`] call.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct Stats {
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps (error too large, Newton failure or non-finite trial).
    pub rejected: usize,
    /// Calls of [`OdeSystem::rhs`] made by the integrator itself (those
    /// inside a finite-difference Jacobian are not counted here: each
    /// Jacobian costs `dim + 1` more with the default implementation).
    pub rhs_evals: usize,
    /// Calls of [`OdeSystem::jacobian`].
    pub jacobian_evals: usize,
    /// LU factorisations of the Newton matrix.
    pub lu_decompositions: usize,
    /// Located events.
    pub events: usize,
    /// Breakpoints landed on.
    pub breakpoints: usize,
    /// Newton iterations (implicit method).
    pub newton_iterations: usize,
    /// Newton iterations that diverged or converged too slowly.
    pub newton_failures: usize,
}

/// Integrates `y' = f(t, y)` from `(t0, y0)` and reports `y` and `y'` at
/// every `output_times` (sorted non-decreasing, all ≥ `t0`) by dense output.
/// `output_times`: a slice or a [`road::Times`] grid (a uniform grid's times are
/// computed as they are reached, never held).
///
/// `breakpoints` (sorted non-decreasing) are times where `f` is
/// discontinuous in `t`: no step crosses one; those ≤ `t0` or beyond the last
/// output time are ignored. The integration ends at the last output time, or
/// at a [`EventAction::Stop`] event.
///
/// # Errors
/// [`OdeError::InvalidOptions`] for bad options or arguments (wrong `y0`
/// length, unsorted or non-finite times), [`OdeError::NonFinite`] for a
/// non-finite `y0` or state, and the integration failures of [`OdeError`].
pub fn integrate<'t, S: OdeSystem>(
    sys: &mut S,
    t0: f64,
    y0: &[f64],
    output_times: impl Into<road::Times<'t>>,
    breakpoints: &[f64],
    opts: &Options,
) -> Result<Solution, OdeError<S::Error>> {
    let output_times = output_times.into();
    let mut t = Vec::with_capacity(output_times.len());
    let mut y = Vec::with_capacity(output_times.len());
    let mut dy = Vec::with_capacity(output_times.len());
    let mut keep = |_: &mut S, ti: f64, yi: &[f64], dyi: &[f64]| {
        t.push(ti);
        y.push(yi.to_vec());
        dy.push(dyi.to_vec());
        Ok(())
    };
    let summary = driver::integrate(sys, t0, y0, output_times, breakpoints, opts, &mut keep)?;
    Ok(Solution {
        t,
        y,
        dy,
        events: summary.events,
        stats: summary.stats,
    })
}

/// [`integrate`] without storing the samples: each output time's `(t, y, y')`
/// goes to `sink` as soon as it is known, so that memory does not grow with the
/// number of output times.
///
/// The sink is called in time order, between steps, with the system itself:
/// the system's hybrid state (what [`OdeSystem::on_event`] switched) is the one
/// the integrator had at `t`, and an output time equal to an event time is
/// reported before the switch. The sink may evaluate the system (its
/// right-hand side, outputs) but must leave its hybrid state as it found it.
/// An `Err` from the sink ends the integration with [`OdeError::Output`].
///
/// # Errors
/// As [`integrate`], and [`OdeError::Output`].
pub fn integrate_with<'t, S: OdeSystem, F>(
    sys: &mut S,
    t0: f64,
    y0: &[f64],
    output_times: impl Into<road::Times<'t>>,
    breakpoints: &[f64],
    opts: &Options,
    mut sink: F,
) -> Result<Summary, OdeError<S::Error>>
where
    F: FnMut(&mut S, f64, &[f64], &[f64]) -> Result<(), S::Error>,
{
    driver::integrate(
        sys,
        t0,
        y0,
        output_times.into(),
        breakpoints,
        opts,
        &mut sink,
    )
}

/// Forward-difference Jacobian `∂f/∂y` of `sys` at `(t, y)` into `jac`
/// (resized to `dim × dim` if needed): column `j` is
/// `(f(t, y + δ_j e_j) − f(t, y)) / δ_j` with
/// `δ_j = √(ε·max(1e-5, |y_j|))` (Hairer's choice in Radau5), `dim + 1`
/// calls of [`OdeSystem::rhs`].
///
/// # Errors
/// The system's own error.
pub fn finite_difference_jacobian<S: OdeSystem + ?Sized>(
    sys: &mut S,
    t: f64,
    y: &[f64],
    jac: &mut DMatrix<f64>,
) -> Result<(), S::Error> {
    let n = y.len();
    if jac.nrows() != n || jac.ncols() != n {
        *jac = DMatrix::zeros(n, n);
    }
    let mut f0 = vec![0.0; n];
    let mut f1 = vec![0.0; n];
    let mut yp = y.to_vec();
    sys.rhs(t, y, &mut f0)?;
    for j in 0..n {
        let yj = y[j];
        let delta = (f64::EPSILON * yj.abs().max(1e-5)).sqrt();
        yp[j] = yj + delta;
        // The step actually taken, exactly representable.
        let delta = yp[j] - yj;
        sys.rhs(t, &yp, &mut f1)?;
        yp[j] = yj;
        let inv = 1.0 / delta;
        for (dst, (a, b)) in jac.column_mut(j).iter_mut().zip(f1.iter().zip(&f0)) {
            *dst = (a - b) * inv;
        }
    }
    Ok(())
}
