//! Static equilibrium: `Q(q) = τ(q, 0) − C(q, 0) = 0` (gravity and force
//! elements, q̇ = 0, flat road, tyre forces from the state) by Newton's method
//! with a central-difference Jacobian. The Newton step is the least-squares
//! solution by faer's SVD (singular values below 1e-10·σ_max dropped), so
//! coordinates no element restrains (a free vehicle's longitudinal position,
//! lateral position and yaw) are left where they are instead of making the
//! Jacobian singular. Globalisation: the step is limited to
//! `max_step` (m or rad) per coordinate and halved until ‖Q‖ decreases
//! (Armijo condition with slope 1e-4). Element states (a Maxwell damper's)
//! are at their own equilibrium throughout (damper force zero) and are
//! reported with the result ([`Equilibrium::z`]).

use faer::{Mat, MatRef};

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
    let mut jac = Mat::<f64>::zeros(n, n);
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
        let rhs: Vec<f64> = r.iter().map(|v| -v).collect();
        let (dq, _rank) = truncated_svd_solve(jac.as_ref(), &rhs, SVD_RTOL).ok_or_else(|| {
            MbsError::NoConvergence {
                what: "static equilibrium (non-finite Jacobian or its SVD did not converge)".into(),
                residual: norm,
                iterations: it,
            }
        })?;
        let biggest = dq.iter().fold(0.0f64, |m, v| m.max(v.abs()));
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

/// Singular values of the statics Jacobian below this fraction of the
/// largest are dropped from the Newton step (see the module docs).
const SVD_RTOL: f64 = 1e-10;

/// The minimum-norm least-squares solution of `a x = b` by faer's SVD
/// `a = U Σ Vᵀ`, singular values σ ≤ `rtol`·σ_max (σ_max floored at the
/// smallest positive f64) dropped: `x = Σ_{σ_i > tol} v_i (u_iᵀ b) / σ_i`,
/// with the number of kept singular values (the numerical rank).
/// `None` for a non-finite `a` (faer's SVD would pass NaN through) or an
/// SVD iteration that does not converge.
fn truncated_svd_solve(a: MatRef<'_, f64>, b: &[f64], rtol: f64) -> Option<(Vec<f64>, usize)> {
    if !(0..a.ncols()).all(|j| (0..a.nrows()).all(|i| a[(i, j)].is_finite())) {
        return None;
    }
    let svd = a.thin_svd().ok()?;
    let (u, s, v) = (svd.U(), svd.S().column_vector(), svd.V());
    let smax = (0..s.nrows()).fold(0.0f64, |m, i| m.max(s[i]));
    let tol = rtol * smax.max(f64::MIN_POSITIVE);
    let mut x = vec![0.0; a.ncols()];
    let mut rank = 0;
    for k in 0..s.nrows() {
        if s[k] > tol {
            rank += 1;
            let c = (0..b.len()).map(|i| u[(i, k)] * b[i]).sum::<f64>() / s[k];
            for (j, xj) in x.iter_mut().enumerate() {
                *xj += v[(j, k)] * c;
            }
        }
    }
    Some((x, rank))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 4×4 Jacobian of known rank 2, `A = P diag(3, 1e-3, 0, 0) Qᵀ` with
    /// orthogonal P, Q (products of Givens rotations), against its closed-form
    /// pseudo-inverse solution `x = Q diag(1/3, 1e3, 0, 0) Pᵀ b`, and the same
    /// with a third singular value 1e-12 (below 1e-10·σ_max: dropped, rank 2)
    /// and 1e-9 (kept, rank 3).
    #[test]
    fn truncated_svd_solve_matches_the_closed_form_pseudo_inverse() {
        let givens = |n: usize, i: usize, j: usize, t: f64| {
            let mut g = Mat::<f64>::identity(n, n);
            g[(i, i)] = t.cos();
            g[(j, j)] = t.cos();
            g[(i, j)] = -t.sin();
            g[(j, i)] = t.sin();
            g
        };
        let p = givens(4, 0, 1, 0.4) * givens(4, 1, 3, -1.1) * givens(4, 2, 3, 0.7);
        let q = givens(4, 0, 2, 0.9) * givens(4, 1, 2, 0.3) * givens(4, 0, 3, -0.5);
        let b = [1.0, -2.0, 0.5, 3.0];
        for (s3, rank) in [(0.0, 2), (1e-12, 2), (1e-9, 3)] {
            let sig = [3.0, 1e-3, s3, 0.0];
            let d = Mat::<f64>::from_fn(4, 4, |i, j| if i == j { sig[i] } else { 0.0 });
            let a = &p * &d * q.transpose();
            let (x, r) = truncated_svd_solve(a.as_ref(), &b, SVD_RTOL).expect("converges");
            assert_eq!(r, rank, "σ3 = {s3}");
            // Closed form with exactly the kept singular values.
            let ptb: Vec<f64> = (0..4)
                .map(|k| (0..4).map(|i| p[(i, k)] * b[i]).sum())
                .collect();
            let want: Vec<f64> = (0..4)
                .map(|j| (0..rank).map(|k| q[(j, k)] * ptb[k] / sig[k]).sum::<f64>())
                .collect();
            let scale = want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for j in 0..4 {
                // Rounding A's entries (≈ n·ε·σ_max each) and the
                // backward-stable SVD perturb the kept σ_min by that much:
                // relative error ≈ 4·ε·σ_max/σ_min kept = 4·ε·3e3 ≈ 3e-12 for
                // rank 2 and 4·ε·3e9 ≈ 3e-6 for rank 3 (measured 8e-14 and
                // 3.5e-6); 3e-11 and 3e-5 are ten times those.
                let rtol = if rank == 2 { 3e-11 } else { 3e-5 };
                assert!(
                    (x[j] - want[j]).abs() <= rtol * scale,
                    "σ3 = {s3}, x[{j}] = {} vs {}",
                    x[j],
                    want[j]
                );
            }
        }
    }

    /// A non-finite Jacobian is reported (`None`), not turned into a step.
    #[test]
    fn truncated_svd_solve_reports_a_non_finite_jacobian() {
        let a = Mat::<f64>::from_fn(2, 2, |i, j| if i == j { f64::NAN } else { 0.0 });
        let x = truncated_svd_solve(a.as_ref(), &[1.0, 1.0], SVD_RTOL);
        assert!(x.is_none());
    }
}
