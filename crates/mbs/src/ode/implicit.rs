//! The core of the implicit methods (ESDIRK and BDF): the Jacobian `J`, the
//! Newton matrix `I − sJ` (half size for a second-order system, see
//! [`NewtonMatrix`]), the modified Newton iteration with Hairer & Wanner's
//! convergence monitor, and the policy that decides when `J` and the LU
//! factors are renewed:
//!
//! * `J` is evaluated at the first trial after the initial restart, kept
//!   across steps, breakpoints and events, and renewed
//!   - after a Newton failure with a stale `J` (the trial is repeated with
//!     the same step; a failure with a fresh `J` shrinks the step instead —
//!     the divergence retry policy, [`Implicit::newton_failed`]),
//!   - before the next step when the last accepted one's contraction
//!     exceeded `theta_refresh`,
//!   - optionally, when the iterations beyond the first of slowly
//!     contracting solves (θ > `theta_stale`) since the last `J` add up to
//!     more than a Jacobian costs ([`OdeSystem::jacobian_cost`]);
//! * the LU factors are kept while `s` is unchanged (and renewed with `J`).
//!
//! Each method supplies its implicit equation as a [`NewtonEquation`].

use super::lu::NewtonMatrix;
use super::stepper::{sys_err, wrms};
use super::{OdeError, OdeSystem, Stats};
use nalgebra::DMatrix;

/// Verdict of one iteration of a modified Newton solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum NewtonVerdict {
    /// The iterate (with this correction) is accepted.
    Converged,
    /// Iterate again.
    Continue,
    /// Diverging, or too slow to converge within the allowed iterations.
    Diverged,
}

/// Hairer & Wanner's convergence test of modified Newton (*Solving ODEs II*,
/// §IV.8) after iteration `it` (0-based) of at most `max_it`, with the
/// correction norms `dnorm` and `dnorm_old` (the previous iteration's) in the
/// error-weighted norm. Contraction `θ = dnorm/dnorm_old` (its maximum kept
/// in `theta_max`), `η = θ/(1 − θ)`, for the first iteration
/// `max(η_old, ε)^0.8` from the previous solve (`eta`, updated on
/// convergence). Converged when `dnorm = 0` or `η·dnorm ≤ tol`; diverged when
/// `θ ≥ 0.99` or `θ^(max_it−1−it)/(1 − θ)·dnorm > tol`.
fn newton_test(
    it: usize,
    max_it: usize,
    dnorm: f64,
    dnorm_old: f64,
    tol: f64,
    eta: &mut f64,
    theta_max: &mut f64,
) -> NewtonVerdict {
    let eta_now = if it == 0 {
        eta.max(f64::EPSILON).powf(0.8)
    } else {
        let theta = dnorm / dnorm_old;
        *theta_max = theta_max.max(theta);
        if theta >= 0.99 {
            return NewtonVerdict::Diverged;
        }
        let left = (max_it - 1 - it) as i32;
        if theta.powi(left) / (1.0 - theta) * dnorm > tol {
            return NewtonVerdict::Diverged;
        }
        theta / (1.0 - theta)
    };
    if dnorm == 0.0 || eta_now * dnorm <= tol {
        *eta = eta_now;
        NewtonVerdict::Converged
    } else {
        NewtonVerdict::Continue
    }
}

/// An implicit equation `r(z) = 0` solved by [`Implicit::newton`]: the
/// correction is `Δ = (I − sJ)⁻¹ r`, `z ← z + Δ`.
pub(crate) trait NewtonEquation {
    /// Writes the residual `r` at `z` into `del`, given `fz = f(t, z)`.
    fn residual(&self, fz: &[f64], z: &[f64], del: &mut [f64]);
    /// Called after the correction `del` has been added to `z`.
    fn corrected(&mut self, _del: &[f64]) {}
}

/// The constants of a method's Newton iteration and refresh policy.
#[derive(Debug, Clone, Copy)]
pub(crate) struct NewtonPolicy {
    /// Iterations per solve before giving up.
    pub(crate) max_it: usize,
    /// Stopping threshold `η‖Δ‖ ≤ tol` in the error-weighted norm.
    pub(crate) tol: f64,
    /// An accepted step whose largest contraction exceeded this refreshes
    /// `J` before the next step.
    pub(crate) theta_refresh: f64,
    /// `Some(θ_s)`: a converged solve contracting slower than `θ_s` adds
    /// its iterations beyond the first to the count that refreshes `J` once
    /// it exceeds [`OdeSystem::jacobian_cost`]; `None`: not counted.
    pub(crate) theta_stale: Option<f64>,
}

/// Jacobian, Newton matrix and Newton state of an implicit method, with the
/// work vectors of the iteration.
pub(crate) struct Implicit {
    policy: NewtonPolicy,
    jac: DMatrix<f64>,
    lu: NewtonMatrix,
    /// `s` of the current LU factors of `I − sJ` (NaN: none).
    lu_s: f64,
    /// `J` was evaluated at the current state.
    jac_fresh: bool,
    /// Evaluate `J` before the next trial.
    need_jac: bool,
    /// `η` of the last converged solve.
    eta: f64,
    /// Largest contraction of the solves of the current trial.
    theta_max: f64,
    /// Iterations beyond the first in solves that contracted slower than
    /// `theta_stale`, since the last Jacobian.
    extra_iterations: usize,
    /// `f(t, z)` of the Newton iterate.
    pub(crate) fz: Vec<f64>,
    /// The Newton correction (work vector: also the error estimate).
    pub(crate) del: Vec<f64>,
    /// Error weights `atol + rtol·|y|` of the Newton norm (and the error
    /// norm).
    pub(crate) sk: Vec<f64>,
}

impl Implicit {
    pub(crate) fn new(n: usize, policy: NewtonPolicy) -> Self {
        Self {
            policy,
            jac: DMatrix::zeros(n, n),
            lu: NewtonMatrix::new(n),
            lu_s: f64::NAN,
            jac_fresh: false,
            need_jac: true,
            eta: 1.0,
            theta_max: 0.0,
            extra_iterations: 0,
            fz: vec![0.0; n],
            del: vec![0.0; n],
            sk: vec![0.0; n],
        }
    }

    /// At a restart: a new `J` only at the initial one. After a breakpoint
    /// or an event the old `J` is kept: a mode switch that makes it too
    /// wrong shows up as slow or failing Newton iterations, which refresh it
    /// (cheaper than refreshing at every tyre lift-off when the change is
    /// mild).
    pub(crate) fn restart(&mut self, initial: bool) {
        if initial {
            self.need_jac = true;
        }
        self.jac_fresh = false;
    }

    /// Weighted RMS norm of `v` with the weights [`Implicit::sk`].
    pub(crate) fn wrms(&self, v: &[f64]) -> f64 {
        wrms(v, &self.sk)
    }

    /// Whether `J` is to be renewed before the next trial.
    pub(crate) fn jacobian_pending(&self) -> bool {
        self.need_jac
    }

    /// Before a trial: evaluates `J` at `(t, y)` if it is due, and then —
    /// when `fallback = Some((t_f, y_f))` and that `J` is not finite — at
    /// `(t_f, y_f)`; a non-finite one there is [`OdeError::NonFinite`] at
    /// `t_now`.
    pub(crate) fn update_jacobian<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
        fallback: Option<(f64, &[f64])>,
        t_now: f64,
        stats: &mut Stats,
    ) -> Result<(), OdeError<S::Error>> {
        if !self.need_jac {
            return Ok(());
        }
        stats.jacobian_evals += 1;
        sys.jacobian(t, y, &mut self.jac).map_err(sys_err(t))?;
        if let Some((t_f, y_f)) = fallback
            && self.jac.iter().any(|v| !v.is_finite())
        {
            stats.jacobian_evals += 1;
            sys.jacobian(t_f, y_f, &mut self.jac)
                .map_err(sys_err(t_f))?;
            if self.jac.iter().any(|v| !v.is_finite()) {
                return Err(OdeError::NonFinite { t: t_now });
            }
        }
        self.need_jac = false;
        self.jac_fresh = true;
        self.extra_iterations = 0;
        self.lu_s = f64::NAN;
        Ok(())
    }

    /// Factors `I − sJ` unless the current factors are of this `s`;
    /// `false`: the matrix is singular (the caller shrinks the step).
    pub(crate) fn factor(&mut self, s: f64, stats: &mut Stats) -> bool {
        if self.lu_s != s {
            stats.lu_decompositions += 1;
            if self.lu.factor(s, self.jac.as_slice()).is_err() {
                self.lu_s = f64::NAN;
                return false;
            }
            self.lu_s = s;
        }
        true
    }

    /// Overwrites [`Implicit::del`] with `(I − sJ)⁻¹ del`.
    pub(crate) fn solve_del(&mut self) {
        self.lu.solve(self.jac.as_slice(), &mut self.del);
    }

    /// Starts the Newton work of a trial (its largest contraction).
    pub(crate) fn begin_trial(&mut self) {
        self.theta_max = 0.0;
    }

    /// Modified Newton for `eq` at time `t` from the prediction in `z`;
    /// `Ok(Some(iterations))` on convergence (`z` holds the solution),
    /// `Ok(None)` on divergence or a non-finite correction.
    pub(crate) fn newton<S: OdeSystem, Q: NewtonEquation>(
        &mut self,
        sys: &mut S,
        t: f64,
        z: &mut [f64],
        eq: &mut Q,
        stats: &mut Stats,
    ) -> Result<Option<usize>, OdeError<S::Error>> {
        let p = self.policy;
        let mut dnorm_old = 0.0;
        for it in 0..p.max_it {
            stats.rhs_evals += 1;
            stats.newton_iterations += 1;
            sys.rhs(t, z, &mut self.fz).map_err(sys_err(t))?;
            eq.residual(&self.fz, z, &mut self.del);
            self.solve_del();
            let dnorm = self.wrms(&self.del);
            if !dnorm.is_finite() {
                return Ok(None);
            }
            let verdict = newton_test(
                it,
                p.max_it,
                dnorm,
                dnorm_old,
                p.tol,
                &mut self.eta,
                &mut self.theta_max,
            );
            if verdict == NewtonVerdict::Diverged {
                return Ok(None);
            }
            for (zr, d) in z.iter_mut().zip(&self.del) {
                *zr += d;
            }
            eq.corrected(&self.del);
            if verdict == NewtonVerdict::Converged {
                if let Some(theta_stale) = p.theta_stale
                    && it > 0
                    && dnorm / dnorm_old > theta_stale
                {
                    self.extra_iterations += it;
                }
                return Ok(Some(it + 1));
            }
            dnorm_old = dnorm;
        }
        Ok(None)
    }

    /// After a failed Newton solve (counted): `true` when `J` was stale —
    /// it is renewed and the trial repeated with the same step; `false` when
    /// it was fresh — the caller shrinks the step (and `η` restarts at 1).
    pub(crate) fn newton_failed(&mut self, stats: &mut Stats) -> bool {
        stats.newton_failures += 1;
        if self.jac_fresh {
            self.eta = 1.0;
            false
        } else {
            self.need_jac = true;
            true
        }
    }

    /// After an accepted step (the state moved): `J` is stale now; renew it
    /// before the next step when Newton was close to failing, or when the
    /// slow-contraction iterations since the last `J` exceed what a new one
    /// costs.
    pub(crate) fn accepted<S: OdeSystem>(&mut self, sys: &S) {
        self.jac_fresh = false;
        if self.theta_max > self.policy.theta_refresh
            || (self.policy.theta_stale.is_some() && self.extra_iterations > sys.jacobian_cost())
        {
            self.need_jac = true;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `y' = A y` with `A` constant: the equation `z − s A z = b`.
    struct Linear(DMatrix<f64>);
    impl OdeSystem for Linear {
        type Error = std::convert::Infallible;
        fn dim(&self) -> usize {
            self.0.nrows()
        }
        fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Self::Error> {
            let v = &self.0 * nalgebra::DVector::from_column_slice(y);
            dy.copy_from_slice(v.as_slice());
            Ok(())
        }
        fn jacobian(
            &mut self,
            _t: f64,
            _y: &[f64],
            jac: &mut DMatrix<f64>,
        ) -> Result<(), Self::Error> {
            jac.copy_from(&self.0);
            Ok(())
        }
    }

    struct Shifted<'a> {
        b: &'a [f64],
        s: f64,
    }
    impl NewtonEquation for Shifted<'_> {
        fn residual(&self, fz: &[f64], z: &[f64], del: &mut [f64]) {
            for r in 0..del.len() {
                del[r] = self.b[r] + self.s * fz[r] - z[r];
            }
        }
    }

    const POLICY: NewtonPolicy = NewtonPolicy {
        max_it: 7,
        tol: 0.03,
        theta_refresh: 0.5,
        theta_stale: Some(0.05),
    };

    /// With the exact Jacobian, modified Newton solves a linear equation in
    /// one correction (the second only confirms it): the solution agrees
    /// with a direct solve of `(I − sA) z = b` to 1e-12 (condition number
    /// ≈ 10, round-off only). A stale Jacobian is renewed after a failure;
    /// a fresh one is not.
    #[test]
    fn newton_solves_a_linear_equation_and_renews_a_stale_jacobian() {
        // A stiff, non-symmetric 3 × 3 (odd: the full Newton matrix).
        let a = DMatrix::from_row_slice(3, 3, &[-50.0, 2.0, 0.0, 1.0, -3.0, 0.5, 0.0, 4.0, -1.0]);
        let mut sys = Linear(a.clone());
        let mut imp = Implicit::new(3, POLICY);
        let mut stats = Stats::default();
        imp.sk.fill(1e-6);
        imp.update_jacobian(&mut sys, 0.0, &[0.0; 3], None, 0.0, &mut stats)
            .unwrap();
        let s = 0.1;
        assert!(imp.factor(s, &mut stats));
        assert!(imp.factor(s, &mut stats), "kept for the same s");
        assert_eq!(stats.lu_decompositions, 1);
        let b = [1.0, -2.0, 0.5];
        let mut z = [0.0; 3];
        imp.begin_trial();
        let it = imp
            .newton(&mut sys, 0.0, &mut z, &mut Shifted { b: &b, s }, &mut stats)
            .unwrap();
        assert!(matches!(it, Some(1 | 2)), "{it:?}");
        let m = DMatrix::identity(3, 3) - a * s;
        let want = m
            .lu()
            .solve(&nalgebra::DVector::from_column_slice(&b))
            .unwrap();
        for r in 0..3 {
            assert!(
                (z[r] - want[r]).abs() < 1e-12,
                "{r}: {} vs {}",
                z[r],
                want[r]
            );
        }
        // J is fresh: a failure shrinks the step; once stale, it renews J.
        assert!(!imp.newton_failed(&mut stats));
        imp.accepted(&sys);
        assert!(imp.newton_failed(&mut stats));
        assert!(imp.jacobian_pending());
        assert_eq!(stats.newton_failures, 2);
    }
}
