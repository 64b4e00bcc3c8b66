//! Dormand–Prince 5(4) with FSAL, Hairer's PI controller and the
//! Dormand–Prince 4th-order continuous extension.
//!
//! Step from `(t, y)` with size `h`: stages
//! `k_i = f(t + c_i h, y + h Σ_{j<i} a_ij k_j)`, `i = 1..7`, with
//! `y_new = y + h Σ b_i k_i` (5th order, `b = a_7·`, so `k_7 = f(t+h, y_new)`
//! is the next step's `k_1`) and the error estimate
//! `err = h Σ e_i k_i` (difference to the embedded 4th-order solution).
//! Step-size proposal (Hairer's dopri5.f):
//! `h_new = h / clamp(err^0.17 · err_prev^−0.04 / 0.9, 1/10, 5)` (so
//! `h/5 ≤ h_new ≤ 10h`).
//! Dense output on `θ = (t* − t)/h ∈ [0, 1]`:
//! `y(θ) = r1 + θ(r2 + (1−θ)(r3 + θ(r4 + (1−θ) r5)))`.

use super::stepper::{Core, Restart, StepControl, Stepper, sys_err};
use super::{OdeError, OdeSystem, Options, Stats};

const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// PI controller: exponent of the previous error (Hairer's `BETA`).
const BETA: f64 = 0.04;

/// DOPRI5 state and work vectors.
pub(crate) struct Dopri5 {
    core: Core,
    ctl: StepControl,
    h_next: f64,
    y: Vec<f64>,
    y_new: Vec<f64>,
    ytmp: Vec<f64>,
    k: [Vec<f64>; 7],
    /// Dense output coefficients of the last accepted step.
    r: [Vec<f64>; 5],
}

impl Dopri5 {
    pub(crate) fn new(n: usize, opts: &Options) -> Self {
        let v = || vec![0.0; n];
        Self {
            core: Core::new(opts),
            // Hairer's dopri5.f: SAFE = 0.9, h/5 ≤ h_new ≤ 10h (FAC1 = 0.2,
            // FAC2 = 10), err exponent 1/5 − 0.75·BETA.
            ctl: StepControl::pi(0.9, 0.2, 10.0, 0.2 - BETA * 0.75, BETA),
            h_next: 0.0,
            y: v(),
            y_new: v(),
            ytmp: v(),
            k: [v(), v(), v(), v(), v(), v(), v()],
            r: [v(), v(), v(), v(), v()],
        }
    }

    fn stage<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        out: usize,
        stats: &mut Stats,
    ) -> Result<(), OdeError<S::Error>> {
        stats.rhs_evals += 1;
        sys.rhs(t, &self.ytmp, &mut self.k[out]).map_err(sys_err(t))
    }
}

impl Stepper for Dopri5 {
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
        self.ctl.restart();
        self.core.restart(sys, t, y, t_f, &mut self.k[0], stats)?;
        let (first, rest) = self.k.split_at_mut(1);
        self.h_next = self.core.first_step(
            sys,
            why,
            &self.y,
            &first[0],
            5,
            &mut self.ytmp,
            &mut rest[0],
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
            let (t, t_last) = (self.core.t, trial.t_eval);
            let y = &self.y;
            {
                let k = &self.k;
                for i in 0..n {
                    self.ytmp[i] = y[i] + h * A21 * k[0][i];
                }
            }
            self.stage(sys, t + C2 * h, 1, stats)?;
            {
                let (y, k) = (&self.y, &self.k);
                for i in 0..n {
                    self.ytmp[i] = y[i] + h * (A31 * k[0][i] + A32 * k[1][i]);
                }
            }
            self.stage(sys, t + C3 * h, 2, stats)?;
            {
                let (y, k) = (&self.y, &self.k);
                for i in 0..n {
                    self.ytmp[i] = y[i] + h * (A41 * k[0][i] + A42 * k[1][i] + A43 * k[2][i]);
                }
            }
            self.stage(sys, t + C4 * h, 3, stats)?;
            {
                let (y, k) = (&self.y, &self.k);
                for i in 0..n {
                    self.ytmp[i] =
                        y[i] + h * (A51 * k[0][i] + A52 * k[1][i] + A53 * k[2][i] + A54 * k[3][i]);
                }
            }
            self.stage(sys, t + C5 * h, 4, stats)?;
            {
                let (y, k) = (&self.y, &self.k);
                for i in 0..n {
                    self.ytmp[i] = y[i]
                        + h * (A61 * k[0][i]
                            + A62 * k[1][i]
                            + A63 * k[2][i]
                            + A64 * k[3][i]
                            + A65 * k[4][i]);
                }
            }
            // The 6th stage is at c = 1: on a breakpoint, its left side.
            self.stage(sys, t_last, 5, stats)?;
            {
                let (y, k) = (&self.y, &self.k);
                for i in 0..n {
                    self.y_new[i] = y[i]
                        + h * (A71 * k[0][i]
                            + A73 * k[2][i]
                            + A74 * k[3][i]
                            + A75 * k[4][i]
                            + A76 * k[5][i]);
                }
            }
            stats.rhs_evals += 1;
            sys.rhs(t_last, &self.y_new, &mut self.k[6])
                .map_err(sys_err(t_last))?;
            let mut err = 0.0;
            {
                let (y, yn, k) = (&self.y, &self.y_new, &self.k);
                for i in 0..n {
                    let sk = atol + rtol * y[i].abs().max(yn[i].abs());
                    let e = h
                        * (E1 * k[0][i]
                            + E3 * k[2][i]
                            + E4 * k[3][i]
                            + E5 * k[4][i]
                            + E6 * k[5][i]
                            + E7 * k[6][i])
                        / sk;
                    err += e * e;
                }
            }
            let err = (err / n.max(1) as f64).sqrt();
            if !err.is_finite() {
                // A trial step produced NaN/inf: shrink hard and retry.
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
            // Accept: PI proposal, dense coefficients, FSAL.
            self.h_next = self.ctl.accept(h, err);
            {
                let (y, yn, k) = (&self.y, &self.y_new, &self.k);
                let [r1, r2, r3, r4, r5] = &mut self.r;
                for i in 0..n {
                    let ydiff = yn[i] - y[i];
                    let bspl = h * k[0][i] - ydiff;
                    r1[i] = y[i];
                    r2[i] = ydiff;
                    r3[i] = bspl;
                    r4[i] = ydiff - h * k[6][i] - bspl;
                    r5[i] = h
                        * (D1 * k[0][i]
                            + D3 * k[2][i]
                            + D4 * k[3][i]
                            + D5 * k[4][i]
                            + D6 * k[5][i]
                            + D7 * k[6][i]);
                }
            }
            self.core.advance(&trial);
            std::mem::swap(&mut self.y, &mut self.y_new);
            self.k.swap(0, 6);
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
        &self.k[0]
    }

    fn dense(&self, t: f64, y: &mut [f64], dy: &mut [f64]) {
        let h = self.core.t - self.core.t_prev;
        if h <= 0.0 {
            y.copy_from_slice(&self.y);
            dy.copy_from_slice(&self.k[0]);
            return;
        }
        let th = ((t - self.core.t_prev) / h).clamp(0.0, 1.0);
        let th1 = 1.0 - th;
        // dP/dθ of P = r1 + θ r2 + (θ−θ²) r3 + (θ²−θ³) r4 + θ²(1−θ)² r5.
        let d3 = 1.0 - 2.0 * th;
        let d4 = th * (2.0 - 3.0 * th);
        let d5 = 2.0 * th * th1 * (1.0 - 2.0 * th);
        let [r1, r2, r3, r4, r5] = &self.r;
        for i in 0..y.len() {
            y[i] = r1[i] + th * (r2[i] + th1 * (r3[i] + th * (r4[i] + th1 * r5[i])));
            dy[i] = (r2[i] + d3 * r3[i] + d4 * r4[i] + d5 * r5[i]) / h;
        }
    }
}
