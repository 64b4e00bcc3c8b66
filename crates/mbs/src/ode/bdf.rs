//! Variable-order (1–5), variable-step backward differentiation formulas in
//! the numerical-differentiation-formula (NDF) variant of Shampine &
//! Reichelt (*The MATLAB ODE suite*, SIAM J. Sci. Comput. 18, 1997), in the
//! quasi-constant step form of SciPy's `BDF` (which follows `ode15s`).
//!
//! The solution history is held as modified divided differences
//! `D_0 = y_n, D_j = ∇^j y_n` on an equidistant grid `t_n − m h`; a change of
//! `h` re-grids them by the matrices `R(ρ)U` of Shampine & Reichelt
//! (`change_d`), a change of order adds or drops the highest difference.
//! One step of order `k` solves, with the predictor `y⁽⁰⁾ = Σ_{j≤k} D_j`,
//! `ψ = Σ_{j=1..k} γ_j D_j / α_k`, `c = h/α_k`,
//! `(y − y⁽⁰⁾) + ψ = c f(t + h, y)` (`γ_j = Σ_{i≤j} 1/i`,
//! `α_k = (1 − κ_k)γ_k`, κ = (0, −0.1850, −1/9, −0.0823, −0.0415, 0):
//! orders 1–4 are NDFs, order 5 is the BDF) by modified Newton with the
//! matrix `I − cJ`. The local error is `C_k·(y − y⁽⁰⁾)`,
//! `C_k = κ_k γ_k + 1/(k + 1)`; after `k + 1` steps of equal size the
//! orders `k − 1` and `k + 1` are estimated from `D_k` and `D_{k+2}` and the
//! order and step with the largest admissible step are chosen (factor
//! ≤ 10). A rejected step shrinks by `max(0.2, 0.9·err^(−1/(k+1)))`, a
//! Newton failure with a fresh Jacobian by 0.5.
//!
//! Newton (Hairer & Wanner's convergence monitor, as in the ESDIRK and
//! Radau5): contraction `θ = ‖Δ_k‖/‖Δ_{k−1}‖`, `η = θ/(1 − θ)` (for the
//! first iteration `max(η_old, ε)^0.8` from the previous solve), stop when
//! `η‖Δ‖ ≤ κ_N`, `κ_N = max(10ε/rtol, min(0.03, √rtol))`, at most four
//! iterations, fail on `θ ≥ 0.99` or a prediction of no convergence within
//! four. The Jacobian is kept across steps, breakpoints and events; it is
//! re-evaluated after a Newton failure with a stale one and before the
//! next step when the contraction of the last one exceeded 0.5, at the
//! predicted end of the step being attempted `(t + h, y⁽⁰⁾)` (the one state
//! Newton solves for; at the current state if that one is not finite). The LU
//! factors are kept while `c` is unchanged (the step is changed at most once
//! every `k + 1` steps). The Newton matrix is factored in half size for a
//! second-order system (`lu::NewtonMatrix`).
//!
//! Dense output: the interpolating polynomial of the difference table,
//! `y(τ) = D_0 + Σ_{j=1..k} D_j Π_{m<j} (τ − t_n + m h)/((m + 1) h)`, and its
//! derivative. Restarts (initial, breakpoint, event) begin again at order 1.

use super::implicit::{Implicit, NewtonEquation, NewtonPolicy};
use super::stepper::{Core, Restart, StepControl, Stepper};
use super::{OdeError, OdeSystem, Options, Stats};

/// Highest order.
const MAX_ORDER: usize = 5;
/// Newton iterations per step before giving up.
const NEWTON_MAX_IT: usize = 4;
/// Smallest step factor after a rejection.
const MIN_FACTOR: f64 = 0.2;
/// Largest step factor after an accepted step.
const MAX_FACTOR: f64 = 10.0;
/// NDF coefficients κ_k (Shampine & Reichelt, table 1; κ_5 = 0: BDF5).
const KAPPA: [f64; MAX_ORDER + 1] = [0.0, -0.1850, -1.0 / 9.0, -0.0823, -0.0415, 0.0];

/// `γ_k = Σ_{j=1..k} 1/j`.
fn gamma(k: usize) -> f64 {
    (1..=k).map(|j| 1.0 / j as f64).sum()
}

/// `α_k = (1 − κ_k) γ_k`.
fn alpha(k: usize) -> f64 {
    (1.0 - KAPPA[k]) * gamma(k)
}

/// Error constant `C_k = κ_k γ_k + 1/(k + 1)`.
fn error_const(k: usize) -> f64 {
    KAPPA[k] * gamma(k) + 1.0 / (k + 1) as f64
}

/// `R(ρ)` of Shampine & Reichelt (order `k`): `R_ij = Π_{m=1..i} (m − 1 − ρj)/m`
/// (`R_0j = 1`, `R_i0 = 0` for `i ≥ 1`).
fn compute_r(k: usize, rho: f64) -> [[f64; MAX_ORDER + 1]; MAX_ORDER + 1] {
    let mut r = [[0.0; MAX_ORDER + 1]; MAX_ORDER + 1];
    for j in 0..=k {
        r[0][j] = 1.0;
    }
    for i in 1..=k {
        for j in 1..=k {
            r[i][j] = r[i - 1][j] * ((i - 1) as f64 - rho * j as f64) / i as f64;
        }
    }
    r
}

/// Re-grids the differences `D_0..D_k` from step `h` to `ρh` (the same
/// interpolating polynomial): `D ← (R(ρ)U)ᵀ D`, `U = R(1)`.
fn change_d(d: &mut [Vec<f64>], k: usize, rho: f64) {
    if rho == 1.0 {
        return;
    }
    let r = compute_r(k, rho);
    let u = compute_r(k, 1.0);
    let mut ru = [[0.0; MAX_ORDER + 1]; MAX_ORDER + 1];
    for i in 0..=k {
        for j in 0..=k {
            ru[i][j] = (0..=k).map(|m| r[i][m] * u[m][j]).sum();
        }
    }
    let n = d[0].len();
    let mut col = [0.0; MAX_ORDER + 1];
    for c in 0..n {
        for (m, v) in col.iter_mut().enumerate().take(k + 1) {
            *v = d[m][c];
        }
        for i in 0..=k {
            let mut s = 0.0;
            for m in 0..=k {
                s += ru[m][i] * col[m];
            }
            d[i][c] = s;
        }
    }
}

/// One step's equation `(z − y⁽⁰⁾) + ψ = c f(t, z)` in the correction
/// `d = z − y⁽⁰⁾` (accumulated from the Newton corrections): residual
/// `c f(z) − ψ − d`.
struct Corrector<'a> {
    psi: &'a [f64],
    dcor: &'a mut [f64],
    c: f64,
}

impl NewtonEquation for Corrector<'_> {
    fn residual(&self, fz: &[f64], _z: &[f64], del: &mut [f64]) {
        for r in 0..del.len() {
            del[r] = self.c * fz[r] - self.psi[r] - self.dcor[r];
        }
    }

    fn corrected(&mut self, del: &[f64]) {
        for (d, x) in self.dcor.iter_mut().zip(del) {
            *d += x;
        }
    }
}

/// BDF/NDF state and work vectors.
pub(crate) struct Bdf {
    core: Core,
    ctl: StepControl,
    imp: Implicit,
    /// Step size the difference table is gridded on (the next step's size).
    h: f64,
    order: usize,
    n_equal_steps: usize,
    /// `D_0..D_{MAX_ORDER+2}`.
    d: Vec<Vec<f64>>,
    /// `y'(t)` (the restart derivative, then the interpolant's derivative).
    f_cur: Vec<f64>,
    y_pred: Vec<f64>,
    psi: Vec<f64>,
    z: Vec<f64>,
    /// `y − y⁽⁰⁾` of the Newton iterate.
    dcor: Vec<f64>,
}

impl Bdf {
    pub(crate) fn new(n: usize, opts: &Options) -> Self {
        let v = || vec![0.0; n];
        Self {
            core: Core::new(opts),
            // The safety factor and exponent of a rejection depend on the
            // Newton iterations and the order (`step`).
            ctl: StepControl::elementary(0.9, MIN_FACTOR, MAX_FACTOR, 0.5),
            // At most four iterations, κ_N = max(10ε/rtol, min(0.03, √rtol));
            // refresh J after a step contracting slower than 0.5.
            imp: Implicit::new(
                n,
                NewtonPolicy {
                    max_it: NEWTON_MAX_IT,
                    tol: (10.0 * f64::EPSILON / opts.rtol).max(0.03f64.min(opts.rtol.sqrt())),
                    theta_refresh: 0.5,
                    theta_stale: None,
                },
            ),
            h: 0.0,
            order: 1,
            n_equal_steps: 0,
            d: (0..MAX_ORDER + 3).map(|_| v()).collect(),
            f_cur: v(),
            y_pred: v(),
            psi: v(),
            z: v(),
            dcor: v(),
        }
    }

    /// Re-grids the table to step `h_new` (order unchanged).
    fn set_h(&mut self, h_new: f64) {
        change_d(&mut self.d, self.order, h_new / self.h);
        self.h = h_new;
        self.n_equal_steps = 0;
    }

    /// Writes the interpolant's value and derivative at `tau`.
    fn interpolate(&self, tau: f64, y: &mut [f64], dy: &mut [f64]) {
        let k = self.order;
        let h = self.h;
        let mut p = [0.0; MAX_ORDER + 1];
        let mut dp = [0.0; MAX_ORDER + 1];
        p[0] = 1.0;
        for j in 1..=k {
            let m = (j - 1) as f64;
            let denom = h * (m + 1.0);
            let x = (tau - (self.core.t - h * m)) / denom;
            p[j] = p[j - 1] * x;
            dp[j] = dp[j - 1] * x + p[j - 1] / denom;
        }
        for r in 0..y.len() {
            let mut s = self.d[0][r];
            let mut ds = 0.0;
            for j in 1..=k {
                s += p[j] * self.d[j][r];
                ds += dp[j] * self.d[j][r];
            }
            y[r] = s;
            dy[r] = ds;
        }
    }
}

impl Stepper for Bdf {
    fn restart<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
        t_f: f64,
        why: Restart,
        stats: &mut Stats,
    ) -> Result<(), OdeError<S::Error>> {
        self.d[0].copy_from_slice(y);
        self.core.restart(sys, t, y, t_f, &mut self.f_cur, stats)?;
        self.imp.restart(why == Restart::Initial);
        // Order 1 with an error ∝ h²y'': Hairer's estimate for order 2.
        let h = self.core.first_step(
            sys,
            why,
            y,
            &self.f_cur,
            2,
            &mut self.z,
            &mut self.imp.fz,
            stats,
        )?;
        self.h = h.min(self.core.opts.h_max);
        for (d1, f) in self.d[1].iter_mut().zip(&self.f_cur) {
            *d1 = f * self.h;
        }
        for dj in &mut self.d[2..] {
            dj.fill(0.0);
        }
        self.order = 1;
        self.n_equal_steps = 0;
        Ok(())
    }

    fn step<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t_limit: f64,
        limit_is_breakpoint: bool,
        stats: &mut Stats,
    ) -> Result<(), OdeError<S::Error>> {
        let n = self.f_cur.len();
        let (atol, rtol) = (self.core.opts.atol, self.core.opts.rtol);
        if self.h > self.core.opts.h_max {
            self.set_h(self.core.opts.h_max);
        }
        loop {
            let trial = self
                .core
                .trial(self.h, t_limit, limit_is_breakpoint, stats)?;
            let h = trial.h;
            if h != self.h {
                self.set_h(h);
            }
            let k = self.order;
            let alpha_k = alpha(k);
            let c = h / alpha_k;
            let g: [f64; MAX_ORDER + 1] = std::array::from_fn(gamma);
            for r in 0..n {
                let mut yp = 0.0;
                let mut ps = 0.0;
                for j in 0..=k {
                    yp += self.d[j][r];
                }
                for j in 1..=k {
                    ps += g[j] * self.d[j][r];
                }
                self.y_pred[r] = yp;
                self.psi[r] = ps / alpha_k;
                self.imp.sk[r] = atol + rtol * yp.abs();
            }
            // J at the predicted end of the step (the state Newton solves
            // for: a table kink crossed during the step enters with the
            // slope of the side the step ends on); at the current state if
            // the prediction leaves the system's domain.
            let current = Some((self.core.t_f, &self.d[0][..]));
            self.imp.update_jacobian(
                sys,
                trial.t_eval,
                &self.y_pred,
                current,
                self.core.t,
                stats,
            )?;
            if !self.imp.factor(c, stats) {
                let h = self.ctl.shrink(h, 0.5, stats);
                self.set_h(h);
                continue;
            }
            self.imp.begin_trial();
            self.z.copy_from_slice(&self.y_pred);
            self.dcor.fill(0.0);
            let mut eq = Corrector {
                psi: &self.psi,
                dcor: &mut self.dcor,
                c,
            };
            let Some(iterations) =
                self.imp
                    .newton(sys, trial.t_eval, &mut self.z, &mut eq, stats)?
            else {
                if !self.imp.newton_failed(stats) {
                    let h = self.ctl.shrink(h, 0.5, stats);
                    self.set_h(h);
                }
                continue;
            };
            let safety =
                0.9 * (2 * NEWTON_MAX_IT + 1) as f64 / (2 * NEWTON_MAX_IT + iterations) as f64;
            for r in 0..n {
                self.imp.sk[r] = atol + rtol * self.z[r].abs();
            }
            let err = error_const(k) * self.imp.wrms(&self.dcor);
            if err.is_nan() || err > 1.0 {
                let h = self
                    .ctl
                    .reject_with(h, err, 1.0 / (k + 1) as f64, safety, stats);
                self.set_h(h);
                continue;
            }
            // Accepted: D_{k+2} = d − D_{k+1}, D_{k+1} = d, D_i += D_{i+1}.
            stats.steps += 1;
            self.n_equal_steps += 1;
            self.core.advance(&trial);
            self.imp.accepted(sys);
            for r in 0..n {
                let dc = self.dcor[r];
                self.d[k + 2][r] = dc - self.d[k + 1][r];
                self.d[k + 1][r] = dc;
                for i in (0..=k).rev() {
                    let next = self.d[i + 1][r];
                    self.d[i][r] += next;
                }
            }
            if self.n_equal_steps > k {
                let norm_of =
                    |this: &Self, j: usize, kk: usize| error_const(kk) * this.imp.wrms(&this.d[j]);
                let err_m = if k > 1 {
                    norm_of(self, k, k - 1)
                } else {
                    f64::INFINITY
                };
                let err_p = if k < MAX_ORDER {
                    norm_of(self, k + 2, k + 1)
                } else {
                    f64::INFINITY
                };
                let fac = |e: f64, p: usize| {
                    if e == 0.0 {
                        f64::INFINITY
                    } else {
                        e.powf(-1.0 / p as f64)
                    }
                };
                let factors = [fac(err_m, k), fac(err, k + 1), fac(err_p, k + 2)];
                let mut best = 1;
                for (i, f) in factors.iter().enumerate() {
                    if *f > factors[best] {
                        best = i;
                    }
                }
                let new_order = k + best - 1;
                self.order = new_order;
                let factor = self.ctl.fac_max().min(safety * factors[best]);
                change_d(&mut self.d, new_order, factor);
                self.h *= factor;
                self.n_equal_steps = 0;
            }
            // y'(t_n) of the (re-gridded) interpolant: every product
            // Π_{m<j} vanishes at τ = t_n and its derivative is 1/(j h).
            let (order, h_now) = (self.order, self.h);
            for r in 0..n {
                self.f_cur[r] = (1..=order).map(|j| self.d[j][r] / (j as f64 * h_now)).sum();
            }
            return Ok(());
        }
    }

    fn core(&self) -> &Core {
        &self.core
    }

    fn y(&self) -> &[f64] {
        &self.d[0]
    }

    fn dy(&self) -> &[f64] {
        &self.f_cur
    }

    fn dense(&self, t: f64, y: &mut [f64], dy: &mut [f64]) {
        if self.core.t == self.core.t_prev {
            y.copy_from_slice(&self.d[0]);
            dy.copy_from_slice(&self.f_cur);
            return;
        }
        self.interpolate(t.clamp(self.core.t_prev, self.core.t), y, dy);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The coefficients against Shampine & Reichelt's table 1 (NDF error
    /// constants −1/2·… as printed there are those of the ∇ form):
    /// BDF5 (κ = 0) has the classical error constant 1/6 (of the
    /// `(y − y⁽⁰⁾)` form, `1/(k+1)`), α_k = γ_k.
    #[test]
    fn coefficients() {
        assert!((gamma(3) - 11.0 / 6.0).abs() < 1e-15);
        assert!((alpha(5) - gamma(5)).abs() < 1e-15);
        assert!((error_const(5) - 1.0 / 6.0).abs() < 1e-15);
        assert!((error_const(1) - (-0.185 + 0.5)).abs() < 1e-15);
    }

    /// Re-gridding keeps the interpolating polynomial: the differences of
    /// a cubic on the grid `t_n − m h` re-gridded to `ρh` equal the
    /// differences taken directly on the new grid (exact for a polynomial of
    /// degree ≤ k; tolerance 1e-12 for round-off in the small products).
    #[test]
    fn change_d_regrids_a_polynomial() {
        let p = |t: f64| 1.0 + 2.0 * t - 0.5 * t * t + 0.25 * t * t * t;
        let k = 3;
        let diffs = |h: f64| -> Vec<f64> {
            // Backward differences ∇^j p at t = 0 on the grid −m h.
            let mut v: Vec<f64> = (0..=k).map(|m| p(-(m as f64) * h)).collect();
            let mut out = vec![v[0]];
            for _ in 1..=k {
                for m in 0..v.len() - 1 {
                    v[m] -= v[m + 1];
                }
                v.pop();
                out.push(v[0]);
            }
            out
        };
        let h = 0.3;
        let rho = 0.37;
        let mut d: Vec<Vec<f64>> = diffs(h).into_iter().map(|x| vec![x]).collect();
        d.resize(MAX_ORDER + 3, vec![0.0]);
        change_d(&mut d, k, rho);
        let expect = diffs(rho * h);
        for j in 0..=k {
            assert!(
                (d[j][0] - expect[j]).abs() < 1e-12,
                "D_{j}: {} vs {}",
                d[j][0],
                expect[j]
            );
        }
    }
}
