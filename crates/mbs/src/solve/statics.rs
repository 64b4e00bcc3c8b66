//! Static equilibrium: `Q(q) = τ(q, 0) − C(q, 0) = 0` (gravity and force
//! elements, q̇ = 0, flat road, tyre forces from the state) by Newton's method
//! with a central-difference Jacobian. The Newton step is the least-squares
//! solution by SVD (singular values below 1e-10·σ_max dropped), so
//! coordinates no element restrains (a free vehicle's longitudinal position,
//! lateral position and yaw) are left where they are instead of making the
//! Jacobian singular. Globalisation: the step is limited to
//! `max_step` (m or rad) per coordinate and halved until ‖Q‖ decreases
//! (Armijo condition with slope 1e-4). Element states (a Maxwell damper's)
//! are at their own equilibrium throughout (damper force zero) and are
//! reported with the result ([`Equilibrium::z`]).

use nalgebra::{DMatrix, DVector};

use crate::error::{MbsError, Result};
use crate::solve::system::{Evaluation, System};

/// Settings of [`static_equilibrium`].
#[derive(Debug, Clone, PartialEq)]
pub struct EquilibriumOptions {
    /// Convergence when the largest |Q_k| is below this (N or N·m). `None`:
    /// 1e-9 × total weight of the model.
    pub tolerance: Option<f64>,
    /// Maximum Newton iterations.
    pub max_iterations: usize,
    /// Largest change of any coordinate in one Newton step (m or rad).
    pub max_step: f64,
    /// Coordinates held at their start values (indices into q).
    pub fixed: Vec<usize>,
}

impl Default for EquilibriumOptions {
    fn default() -> Self {
        EquilibriumOptions {
            tolerance: None,
            max_iterations: 50,
            max_step: 0.05,
            fixed: Vec::new(),
        }
    }
}

/// A static equilibrium.
#[derive(Debug, Clone, PartialEq)]
pub struct Equilibrium {
    /// Coordinates at equilibrium (m, rad).
    pub q: Vec<f64>,
    /// Largest |Q_k| at `q` (N or N·m) over the free coordinates.
    pub residual: f64,
    /// Newton iterations used.
    pub iterations: usize,
    /// Element states at equilibrium ([`System::state_equilibrium`]; empty
    /// for a model without element states).
    pub z: Vec<f64>,
}

impl Equilibrium {
    /// State `[q, 0, z]` at the equilibrium.
    pub fn state(&self) -> Vec<f64> {
        let mut y = self.q.clone();
        y.extend(std::iter::repeat_n(0.0, self.q.len()));
        y.extend_from_slice(&self.z);
        y
    }
}

fn max_abs(v: &[f64], free: &[bool]) -> f64 {
    v.iter()
        .zip(free)
        .filter(|(_, f)| **f)
        .fold(0.0, |m, (x, _)| m.max(x.abs()))
}

pub(crate) fn fd_step(q: f64) -> f64 {
    // Central differences: truncation O(h²), rounding O(ε/h); h ≈ ε^(1/3) balances them.
    6e-6 * q.abs().max(1.0)
}

/// Static equilibrium under gravity on a flat road, starting from `q_start`
/// (e.g. the design position [`crate::Model::q0`]).
pub fn static_equilibrium(
    sys: &mut System,
    q_start: &[f64],
    opts: &EquilibriumOptions,
) -> Result<Equilibrium> {
    let n = sys.dof();
    if q_start.len() != n {
        return Err(MbsError::Dimension {
            what: "q_start".into(),
            expected: n,
            got: q_start.len(),
        });
    }
    let g = sys.model().gravity();
    let weight = sys.model().total_mass() * (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
    let tol = opts.tolerance.unwrap_or(1e-9 * weight.max(1.0));
    let mut free = vec![true; n];
    for &k in &opts.fixed {
        if k < n {
            free[k] = false;
        }
    }
    let zero = vec![0.0; n];
    let mut q = q_start.to_vec();
    let mut r = vec![0.0; n];
    let mut rp = vec![0.0; n];
    let mut rm = vec![0.0; n];
    let mut qt = vec![0.0; n];
    let residual = |sys: &mut System, q: &[f64], r: &mut [f64]| -> Result<()> {
        sys.generalized_forces_with(0.0, q, &zero, r, Evaluation::STATIC)?;
        for k in 0..n {
            if !free[k] {
                r[k] = 0.0;
            }
        }
        Ok(())
    };
    residual(sys, &q, &mut r)?;
    let mut norm = max_abs(&r, &free);
    let mut jac = DMatrix::<f64>::zeros(n, n);
    for it in 0..opts.max_iterations {
        if norm <= tol {
            let z = sys.state_equilibrium(&q)?;
            return Ok(Equilibrium {
                q,
                residual: norm,
                iterations: it,
                z,
            });
        }
        for j in 0..n {
            if !free[j] {
                continue;
            }
            let h = fd_step(q[j]);
            qt.copy_from_slice(&q);
            qt[j] = q[j] + h;
            residual(sys, &qt, &mut rp)?;
            qt[j] = q[j] - h;
            residual(sys, &qt, &mut rm)?;
            for i in 0..n {
                jac[(i, j)] = (rp[i] - rm[i]) / (2.0 * h);
            }
        }
        let rhs = DVector::from_iterator(n, r.iter().map(|v| -v));
        let svd = jac.clone().svd(true, true);
        let smax = svd.singular_values.max();
        let dq = svd
            .solve(&rhs, 1e-10 * smax.max(f64::MIN_POSITIVE))
            .map_err(|m| MbsError::NoConvergence {
                what: format!("static equilibrium (SVD: {m})"),
                residual: norm,
                iterations: it,
            })?;
        let biggest = dq.amax();
        let scale = if biggest > opts.max_step {
            opts.max_step / biggest
        } else {
            1.0
        };
        // Backtracking on the max-norm of the residual.
        let mut alpha = scale;
        let mut accepted = false;
        for _ in 0..30 {
            for k in 0..n {
                qt[k] = if free[k] { q[k] + alpha * dq[k] } else { q[k] };
            }
            residual(sys, &qt, &mut rp)?;
            let nn = max_abs(&rp, &free);
            if nn.is_finite() && nn < (1.0 - 1e-4 * alpha) * norm {
                q.copy_from_slice(&qt);
                r.copy_from_slice(&rp);
                norm = nn;
                accepted = true;
                break;
            }
            alpha *= 0.5;
        }
        if !accepted {
            return Err(MbsError::NoConvergence {
                what: "static equilibrium (line search)".into(),
                residual: norm,
                iterations: it + 1,
            });
        }
    }
    if norm <= tol {
        let z = sys.state_equilibrium(&q)?;
        return Ok(Equilibrium {
            q,
            residual: norm,
            iterations: opts.max_iterations,
            z,
        });
    }
    Err(MbsError::NoConvergence {
        what: "static equilibrium".into(),
        residual: norm,
        iterations: opts.max_iterations,
    })
}
