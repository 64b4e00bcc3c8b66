//! Kennedy & Carpenter's ESDIRK4(3)6L\[2\]SA with modified Newton.
//!
//! Stages (`γ = 1/4`, `c = (0, 1/2, 83/250, 31/50, 17/20, 1)`):
//! `k_1 = f(t, y)` (FSAL: the previous step's last stage), then for
//! `i = 2..6` the implicit equation
//! `z_i = ψ_i + hγ f(t + c_i h, z_i)`, `ψ_i = y + h Σ_{j<i} a_ij k_j`,
//! solved by modified Newton, `(I − hγJ) Δ = ψ_i + hγ f(z) − z`, with
//! `k_i = (z_i − ψ_i)/(hγ)` (not `f(z_i)`, which would amplify the Newton
//! residual by the stiffness). Stiffly accurate: `y_new = z_6`.
//! Error estimate `(I − hγJ)⁻¹ h Σ (b_i − b̂_i) k_i` with the embedded
//! 3rd-order weights `b̂`; controller `h_new = h·clamp(0.9·err^(−1/4), 0.2, 5)`.
//! Dense output `y(t + θh) = y + h Σ b*_i(θ) k_i`,
//! `b*_i(θ) = Σ_{j=1..3} b*_ij θ^j` (3rd order, `b*(1) = b`).
//!
//! The Newton matrix is factored in half size when `J` has the
//! second-order block form `[[0, I], [A, B]]` (see `lu::NewtonMatrix`).
//! `J` is evaluated at the start, after a Newton failure with a stale `J`,
//! and before the next step when the last one's contraction exceeded 0.5 or
//! when the extra iterations of slowly contracting (θ > 0.05) stage solves
//! since the last `J` add up to more than a Jacobian costs
//! ([`OdeSystem::jacobian_cost`] right-hand sides: `dim + 1` for finite
//! differences, far fewer for an assembled one); it is kept across
//! breakpoints and events.
//!
//! Newton convergence (Hairer & Wanner, *Solving ODEs II*, §IV.8): with the
//! contraction `θ_k = ‖Δ_k‖/‖Δ_{k−1}‖` and `η = θ/(1−θ)` (from the previous
//! solve for the first iteration, `η = max(η_old, ε)^0.8`), the iteration
//! stops when `η‖Δ‖ ≤ 0.03` in the error-weighted norm, and fails when
//! `θ ≥ 0.99` or when `θ^(7−k)/(1−θ)·‖Δ‖` predicts no convergence within 7
//! iterations.

use super::implicit::{Implicit, NewtonEquation, NewtonPolicy};
use super::stepper::{Core, Restart, StepControl, Stepper};
use super::{OdeError, OdeSystem, Options, Stats};

const GAMMA: f64 = 0.25;
pub(crate) const C: [f64; 6] = [0.0, 0.5, 83.0 / 250.0, 31.0 / 50.0, 17.0 / 20.0, 1.0];
pub(crate) const A: [[f64; 6]; 6] = [
    [0.0; 6],
    [0.25, 0.25, 0.0, 0.0, 0.0, 0.0],
    [8611.0 / 62500.0, -1743.0 / 31250.0, 0.25, 0.0, 0.0, 0.0],
    [
        5012029.0 / 34652500.0,
        -654441.0 / 2922500.0,
        174375.0 / 388108.0,
        0.25,
        0.0,
        0.0,
    ],
    [
        15267082809.0 / 155376265600.0,
        -71443401.0 / 120774400.0,
        730878875.0 / 902184768.0,
        2285395.0 / 8070912.0,
        0.25,
        0.0,
    ],
    [
        82889.0 / 524892.0,
        0.0,
        15625.0 / 83664.0,
        69875.0 / 102672.0,
        -2260.0 / 8211.0,
        0.25,
    ],
];
/// Embedded 3rd-order weights.
pub(crate) const BHAT: [f64; 6] = [
    4586570599.0 / 29645900160.0,
    0.0,
    178811875.0 / 945068544.0,
    814220225.0 / 1159782912.0,
    -3700637.0 / 11593932.0,
    61727.0 / 225920.0,
];
/// Dense output `b*_ij`, `b*_i(θ) = Σ_j B_STAR[i][j] θ^(j+1)`.
pub(crate) const B_STAR: [[f64; 3]; 6] = [
    [
        6943876665148.0 / 7220017795957.0,
        -54480133.0 / 30881146.0,
        6818779379841.0 / 7100303317025.0,
    ],
    [0.0, 0.0, 0.0],
    [
        7640104374378.0 / 9702883013639.0,
        -11436875.0 / 14766696.0,
        2173542590792.0 / 12501825683035.0,
    ],
    [
        -20649996744609.0 / 7521556579894.0,
        174696575.0 / 18121608.0,
        -31592104683404.0 / 5083833661969.0,
    ],
    [
        8854892464581.0 / 2390941311638.0,
        -12120380.0 / 966161.0,
        61146701046299.0 / 7138195549469.0,
    ],
    [
        -11397109935349.0 / 6675773540249.0,
        3843.0 / 706.0,
        -17219254887155.0 / 4939391667607.0,
    ],
];

/// Newton: at most 7 iterations, stop at `η‖Δ‖ ≤ 0.03`; refresh `J` after a
/// step whose contraction exceeded 0.5 (that slow is close to failing), and
/// count the extra iterations of stage solves contracting slower than 0.05
/// (a linear problem with the exact `J` contracts at ~1e-6) against the
/// Jacobian's cost.
const NEWTON: NewtonPolicy = NewtonPolicy {
    max_it: 7,
    tol: 0.03,
    theta_refresh: 0.5,
    theta_stale: Some(0.05),
};
/// Step growth declined (to keep the LU factors) below this ratio.
const KEEP_H_RATIO: f64 = 1.2;

/// The stage equation `z − hγ f(t_i, z) = ψ_i`: residual `ψ + hγ f(z) − z`.
struct Stage<'a> {
    psi: &'a [f64],
    hg: f64,
}

impl NewtonEquation for Stage<'_> {
    fn residual(&self, fz: &[f64], z: &[f64], del: &mut [f64]) {
        for r in 0..del.len() {
            del[r] = self.psi[r] + self.hg * fz[r] - z[r];
        }
    }
}

/// ESDIRK state and work vectors.
pub(crate) struct Esdirk {
    core: Core,
    ctl: StepControl,
    imp: Implicit,
    h_next: f64,
    y: Vec<f64>,
    y_prev: Vec<f64>,
    f_cur: Vec<f64>,
    /// Stage derivatives of the last accepted step (dense output, predictor).
    k: [Vec<f64>; 6],
    /// Stage derivatives of the step being attempted.
    kn: [Vec<f64>; 6],
    /// `k`/`y_prev` describe a step of the current segment (no restart
    /// since), usable to predict the next step's stages.
    has_prev: bool,
    psi: Vec<f64>,
    z: Vec<f64>,
}

impl Esdirk {
    pub(crate) fn new(n: usize, opts: &Options) -> Self {
        let v = || vec![0.0; n];
        Self {
            core: Core::new(opts),
            // h_new = h·clamp(0.9·err^(−1/4), 0.2, 5).
            ctl: StepControl::elementary(0.9, 0.2, 5.0, 0.25),
            imp: Implicit::new(n, NEWTON),
            h_next: 0.0,
            y: v(),
            y_prev: v(),
            f_cur: v(),
            k: [v(), v(), v(), v(), v(), v()],
            kn: [v(), v(), v(), v(), v(), v()],
            has_prev: false,
            psi: v(),
            z: v(),
        }
    }

    /// All implicit stages; `Ok(false)`: Newton failed.
    fn stages<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        h: f64,
        t_last: f64,
        stats: &mut Stats,
    ) -> Result<bool, OdeError<S::Error>> {
        let n = self.y.len();
        let hg = h * GAMMA;
        self.imp.begin_trial();
        self.kn[0].copy_from_slice(&self.f_cur);
        // Stage predictor: the previous step's dense output extrapolated to
        // t + c_i h (3rd order), or, right after a restart, ψ_i + hγ k_{i−1}.
        let t = self.core.t;
        let h_prev = t - self.core.t_prev;
        let predict = self.has_prev && h_prev > 0.0;
        for i in 1..6 {
            let mut bp = [0.0; 6];
            if predict {
                let th = 1.0 + C[i] * h / h_prev;
                for (j, b) in bp.iter_mut().enumerate() {
                    let [b1, b2, b3] = B_STAR[j];
                    *b = h_prev * th * (b1 + th * (b2 + th * b3));
                }
            }
            for r in 0..n {
                let mut s = 0.0;
                for (j, kj) in self.kn.iter().enumerate().take(i) {
                    s += A[i][j] * kj[r];
                }
                self.psi[r] = self.y[r] + h * s;
                self.z[r] = if predict {
                    let mut e = self.y_prev[r];
                    for (j, kj) in self.k.iter().enumerate() {
                        e += bp[j] * kj[r];
                    }
                    e
                } else {
                    self.psi[r] + hg * self.kn[i - 1][r]
                };
            }
            let ti = if i == 5 { t_last } else { t + C[i] * h };
            let mut eq = Stage { psi: &self.psi, hg };
            if self
                .imp
                .newton(sys, ti, &mut self.z, &mut eq, stats)?
                .is_none()
            {
                return Ok(false);
            }
            let inv = 1.0 / hg;
            let ki = &mut self.kn[i];
            for r in 0..n {
                ki[r] = (self.z[r] - self.psi[r]) * inv;
            }
        }
        Ok(true)
    }
}

impl Stepper for Esdirk {
    fn restart<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
        t_f: f64,
        why: Restart,
        stats: &mut Stats,
    ) -> Result<(), OdeError<S::Error>> {
        self.y.copy_from_slice(y);
        self.core.restart(sys, t, y, t_f, &mut self.f_cur, stats)?;
        self.imp.restart(why == Restart::Initial);
        self.has_prev = false;
        self.h_next = self.core.first_step(
            sys,
            why,
            &self.y,
            &self.f_cur,
            4,
            &mut self.z,
            &mut self.imp.fz,
            stats,
        )?;
        Ok(())
    }

    fn step<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t_limit: f64,
        limit_is_breakpoint: bool,
        stats: &mut Stats,
    ) -> Result<(), OdeError<S::Error>> {
        let n = self.y.len();
        let (atol, rtol) = (self.core.opts.atol, self.core.opts.rtol);
        let mut h = self.h_next.min(self.core.opts.h_max);
        self.ctl.begin_step();
        loop {
            let trial = self.core.trial(h, t_limit, limit_is_breakpoint, stats)?;
            h = trial.h;
            let t_f = self.core.t_f;
            self.imp
                .update_jacobian(sys, t_f, &self.y, None, self.core.t, stats)?;
            if !self.imp.factor(h * GAMMA, stats) {
                h = self.ctl.shrink(h, 0.5, stats);
                continue;
            }
            for r in 0..n {
                self.imp.sk[r] = atol + rtol * self.y[r].abs();
            }
            if !self.stages(sys, h, trial.t_eval, stats)? {
                if !self.imp.newton_failed(stats) {
                    h = self.ctl.shrink(h, 0.25, stats);
                    if self.core.below_floor(h) {
                        return Err(OdeError::StepSizeTooSmall { t: self.core.t, h });
                    }
                }
                continue;
            }
            // z holds the last stage = y_new. Filtered error estimate.
            for r in 0..n {
                let mut s = 0.0;
                for (j, kj) in self.kn.iter().enumerate() {
                    s += (A[5][j] - BHAT[j]) * kj[r];
                }
                self.imp.del[r] = h * s;
                self.imp.sk[r] = atol + rtol * self.y[r].abs().max(self.z[r].abs());
            }
            self.imp.solve_del();
            let err = self.imp.wrms(&self.imp.del);
            if !err.is_finite() {
                h = self.ctl.shrink(h, 0.25, stats);
                if self.core.below_floor(h) {
                    return Err(OdeError::NonFinite { t: self.core.t });
                }
                continue;
            }
            if err > 1.0 {
                h = self.ctl.reject(h, err, stats);
                continue;
            }
            std::mem::swap(&mut self.y_prev, &mut self.y);
            self.y.copy_from_slice(&self.z);
            std::mem::swap(&mut self.k, &mut self.kn);
            self.f_cur.copy_from_slice(&self.k[5]);
            self.has_prev = true;
            self.core.advance(&trial);
            self.imp.accepted(sys);
            let mut h_new = self.ctl.accept(h, err);
            if !self.imp.jacobian_pending() && h_new >= h && h_new <= KEEP_H_RATIO * h {
                h_new = h;
            }
            self.h_next = h_new;
            stats.steps += 1;
            return Ok(());
        }
    }

    fn core(&self) -> &Core {
        &self.core
    }

    fn y(&self) -> &[f64] {
        &self.y
    }

    fn dy(&self) -> &[f64] {
        &self.f_cur
    }

    fn dense(&self, t: f64, y: &mut [f64], dy: &mut [f64]) {
        let h = self.core.t - self.core.t_prev;
        if h <= 0.0 {
            y.copy_from_slice(&self.y);
            dy.copy_from_slice(&self.f_cur);
            return;
        }
        let th = ((t - self.core.t_prev) / h).clamp(0.0, 1.0);
        let mut b = [0.0; 6];
        let mut db = [0.0; 6];
        for i in 0..6 {
            let [b1, b2, b3] = B_STAR[i];
            b[i] = th * (b1 + th * (b2 + th * b3));
            db[i] = b1 + th * (2.0 * b2 + th * 3.0 * b3);
        }
        for r in 0..y.len() {
            let mut s = 0.0;
            let mut ds = 0.0;
            for i in 0..6 {
                s += b[i] * self.k[i][r];
                ds += db[i] * self.k[i][r];
            }
            y[r] = self.y_prev[r] + h * s;
            dy[r] = ds;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Order conditions of the tableau up to order 4 (the eight rooted
    /// trees), of the embedded method up to 3, and the dense output's
    /// consistency `b*(1) = b` and conditions up to order 3 at θ = 0.37.
    /// Tolerance 1e-14: the coefficients are rationals rounded to doubles.
    #[test]
    fn tableau_order_conditions() {
        let b = A[5];
        let tol = 1e-14;
        for i in 0..6 {
            let s: f64 = A[i].iter().sum();
            assert!((s - C[i]).abs() < tol, "row sum {i}");
        }
        let dot = |w: &[f64; 6], v: &[f64; 6]| w.iter().zip(v).map(|(a, b)| a * b).sum::<f64>();
        let ac = |v: &[f64; 6]| {
            let mut r = [0.0; 6];
            for i in 0..6 {
                r[i] = (0..6).map(|j| A[i][j] * v[j]).sum();
            }
            r
        };
        let c2: [f64; 6] = C.map(|c| c * c);
        let c3: [f64; 6] = C.map(|c| c * c * c);
        let one = [1.0; 6];
        let a_c = ac(&C);
        let a_c2 = ac(&c2);
        let a_ac = ac(&a_c);
        let c_ac: [f64; 6] = std::array::from_fn(|i| C[i] * a_c[i]);
        let conditions4 = [
            (dot(&b, &one), 1.0),
            (dot(&b, &C), 0.5),
            (dot(&b, &c2), 1.0 / 3.0),
            (dot(&b, &a_c), 1.0 / 6.0),
            (dot(&b, &c3), 0.25),
            (dot(&b, &c_ac), 1.0 / 8.0),
            (dot(&b, &a_c2), 1.0 / 12.0),
            (dot(&b, &a_ac), 1.0 / 24.0),
        ];
        for (k, (v, e)) in conditions4.iter().enumerate() {
            assert!((v - e).abs() < tol, "order condition {k}: {v} vs {e}");
        }
        let conditions3 = [
            (dot(&BHAT, &one), 1.0),
            (dot(&BHAT, &C), 0.5),
            (dot(&BHAT, &c2), 1.0 / 3.0),
            (dot(&BHAT, &a_c), 1.0 / 6.0),
        ];
        for (k, (v, e)) in conditions3.iter().enumerate() {
            assert!((v - e).abs() < tol, "embedded condition {k}: {v} vs {e}");
        }
        // b* at θ = 1 equals b; at θ the conditions of order ≤ 3 read
        // Σ b*_i(θ) c_i^{q-1} = θ^q / q, Σ b*(θ) a c = θ³/6.
        let bs = |th: f64| -> [f64; 6] {
            std::array::from_fn(|i| {
                let [b1, b2, b3] = B_STAR[i];
                th * (b1 + th * (b2 + th * b3))
            })
        };
        let b1 = bs(1.0);
        for i in 0..6 {
            assert!((b1[i] - b[i]).abs() < 1e-12, "b*(1) = b at {i}");
        }
        let th = 0.37;
        let bt = bs(th);
        let dense = [
            (dot(&bt, &one), th),
            (dot(&bt, &C), th * th / 2.0),
            (dot(&bt, &c2), th.powi(3) / 3.0),
            (dot(&bt, &a_c), th.powi(3) / 6.0),
        ];
        for (k, (v, e)) in dense.iter().enumerate() {
            // 1e-12: the published b*_ij are 13-digit rational approximations.
            assert!((v - e).abs() < 1e-12, "dense condition {k}: {v} vs {e}");
        }
    }
}
