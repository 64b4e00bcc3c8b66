//! Static equilibrium, linearisation and modal analysis.
//!
//! * **Equilibrium** solves `Q(q) = τ(q, 0) − C(q, 0) = 0` (gravity and force
//!   elements, q̇ = 0, flat road, tyre forces from the state) by Newton's method
//!   with a central-difference Jacobian. The Newton step is the least-squares
//!   solution by SVD (singular values below 1e-10·σ_max dropped), so
//!   coordinates no element restrains (a free vehicle's longitudinal position,
//!   lateral position and yaw) are left where they are instead of making the
//!   Jacobian singular. Globalisation: the step is limited to
//!   `max_step` (m or rad) per coordinate and halved until ‖Q‖ decreases
//!   (Armijo condition with slope 1e-4).
//! * **Linearisation** at q (q̇ = 0): `M = H(q)`, `K = −∂Q/∂q`, `B = −∂Q/∂q̇`
//!   by central differences, so that `M δq̈ + B δq̇ + K δq = 0`.
//! * **Modes** are the eigenvalues λ of the state matrix
//!   `A = [[0, 1], [−M⁻¹K, −M⁻¹B]]` (real Schur form, nalgebra); for each
//!   conjugate pair (Im λ > 0) or real λ: undamped frequency |λ|/2π, damped
//!   frequency Im λ/2π, damping ratio −Re λ/|λ|, and the mode shape (first n
//!   components of the eigenvector, by two steps of inverse iteration) scaled
//!   so that its largest component is 1. Eigenvalues with |λ| below
//!   1e-9·max|A| are rigid-body modes and reported as exactly 0.

use nalgebra::{Complex, DMatrix, DVector};

use crate::error::{MbsError, Result};
use crate::system::{ContactMode, System};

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
}

impl Equilibrium {
    /// State `[q, 0]` at the equilibrium.
    pub fn state(&self) -> Vec<f64> {
        let mut y = self.q.clone();
        y.extend(std::iter::repeat_n(0.0, self.q.len()));
        y
    }
}

struct StaticGuard<'a> {
    sys: &'a mut System,
    mode: ContactMode,
}

impl<'a> StaticGuard<'a> {
    fn new(sys: &'a mut System) -> StaticGuard<'a> {
        let mode = sys.contact_mode();
        sys.set_contact_mode(ContactMode::State);
        sys.set_flat_road(true);
        StaticGuard { sys, mode }
    }
}

impl Drop for StaticGuard<'_> {
    fn drop(&mut self) {
        self.sys.set_contact_mode(self.mode);
        self.sys.set_flat_road(false);
    }
}

fn max_abs(v: &[f64], free: &[bool]) -> f64 {
    v.iter()
        .zip(free)
        .filter(|(_, f)| **f)
        .fold(0.0, |m, (x, _)| m.max(x.abs()))
}

fn fd_step(q: f64) -> f64 {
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
    let guard = StaticGuard::new(sys);
    let sys = &mut *guard.sys;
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
        sys.generalized_forces(0.0, q, &zero, r)?;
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
            return Ok(Equilibrium {
                q,
                residual: norm,
                iterations: it,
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
        return Ok(Equilibrium {
            q,
            residual: norm,
            iterations: opts.max_iterations,
        });
    }
    Err(MbsError::NoConvergence {
        what: "static equilibrium".into(),
        residual: norm,
        iterations: opts.max_iterations,
    })
}

/// Linearised equations `M δq̈ + B δq̇ + K δq = 0` about (q, q̇ = 0).
#[derive(Debug, Clone, PartialEq)]
pub struct Linearization {
    /// Coordinates of the operating point.
    pub q: Vec<f64>,
    /// Mass matrix H(q).
    pub m: DMatrix<f64>,
    /// Damping matrix −∂Q/∂q̇.
    pub b: DMatrix<f64>,
    /// Stiffness matrix −∂Q/∂q.
    pub k: DMatrix<f64>,
}

/// Linearises the system about (q, q̇ = 0) on a flat road with state-based
/// tyre contact, by central differences of the generalised forces.
pub fn linearize(sys: &mut System, q: &[f64]) -> Result<Linearization> {
    let n = sys.dof();
    if q.len() != n {
        return Err(MbsError::Dimension {
            what: "q".into(),
            expected: n,
            got: q.len(),
        });
    }
    let guard = StaticGuard::new(sys);
    let sys = &mut *guard.sys;
    let m = sys.mass_matrix(q);
    let mut k = DMatrix::zeros(n, n);
    let mut b = DMatrix::zeros(n, n);
    let mut qt = q.to_vec();
    let mut v = vec![0.0; n];
    let mut rp = vec![0.0; n];
    let mut rm = vec![0.0; n];
    let zero = vec![0.0; n];
    for j in 0..n {
        let h = fd_step(q[j]);
        qt[j] = q[j] + h;
        sys.generalized_forces(0.0, &qt, &zero, &mut rp)?;
        qt[j] = q[j] - h;
        sys.generalized_forces(0.0, &qt, &zero, &mut rm)?;
        qt[j] = q[j];
        for i in 0..n {
            k[(i, j)] = -(rp[i] - rm[i]) / (2.0 * h);
        }
        // Rates: ±1e-6 (m/s, rad/s) keeps the tyres' max(0, ·) on one side at equilibrium.
        let hv = 1e-6;
        v[j] = hv;
        sys.generalized_forces(0.0, q, &v, &mut rp)?;
        v[j] = -hv;
        sys.generalized_forces(0.0, q, &v, &mut rm)?;
        v[j] = 0.0;
        for i in 0..n {
            b[(i, j)] = -(rp[i] - rm[i]) / (2.0 * hv);
        }
    }
    Ok(Linearization {
        q: q.to_vec(),
        m,
        b,
        k,
    })
}

/// One mode of the linearised system.
#[derive(Debug, Clone, PartialEq)]
pub struct Mode {
    /// Eigenvalue λ of the state matrix (1/s).
    pub eigenvalue: Complex<f64>,
    /// Undamped natural frequency |λ|/2π (Hz).
    pub frequency: f64,
    /// Damped frequency Im λ/2π (Hz); 0 for a real (overdamped) mode.
    pub damped_frequency: f64,
    /// Damping ratio −Re λ/|λ| (1 for a real negative λ, 0 undamped).
    pub damping_ratio: f64,
    /// Mode shape over the coordinates, largest component scaled to 1.
    pub shape: Vec<Complex<f64>>,
}

/// Modes of a linearisation, sorted by undamped frequency; one entry per
/// complex-conjugate pair, one per real eigenvalue.
pub fn modal_analysis(lin: &Linearization) -> Result<Vec<Mode>> {
    let n = lin.m.nrows();
    let minv = lin
        .m
        .clone()
        .cholesky()
        .ok_or_else(|| MbsError::SingularMassMatrix {
            coordinate: "(linearisation)".into(),
            time: 0.0,
        })?;
    let mk = minv.solve(&lin.k);
    let mb = minv.solve(&lin.b);
    let mut a = DMatrix::<f64>::zeros(2 * n, 2 * n);
    for i in 0..n {
        a[(i, n + i)] = 1.0;
        for j in 0..n {
            a[(n + i, j)] = -mk[(i, j)];
            a[(n + i, n + j)] = -mb[(i, j)];
        }
    }
    let eig = a.complex_eigenvalues();
    let ac: DMatrix<Complex<f64>> = a.map(|x| Complex::new(x, 0.0));
    let scale = a.amax().max(1.0);
    let mut modes = Vec::new();
    for lambda in eig.iter() {
        if lambda.im < -1e-9 * scale.sqrt() {
            continue;
        }
        let lam = if lambda.im.abs() <= 1e-9 * scale.sqrt() {
            Complex::new(lambda.re, 0.0)
        } else {
            *lambda
        };
        // Inverse iteration with a shift slightly off λ.
        let shift = lam + Complex::new(1e-9 * scale, 1e-9 * scale);
        let mut sh = ac.clone();
        for i in 0..2 * n {
            sh[(i, i)] -= shift;
        }
        let lu = sh.lu();
        let mut x = DVector::<Complex<f64>>::from_element(2 * n, Complex::new(1.0, 0.3));
        for _ in 0..3 {
            if let Some(y) = lu.solve(&x) {
                let nrm = y.iter().map(|c| c.norm()).fold(0.0, f64::max);
                if nrm > 0.0 && nrm.is_finite() {
                    x = y / Complex::new(nrm, 0.0);
                }
            }
        }
        let mut shape: Vec<Complex<f64>> = (0..n).map(|i| x[i]).collect();
        if let Some(big) = shape
            .iter()
            .copied()
            .max_by(|p, q| p.norm().total_cmp(&q.norm()))
            && big.norm() > 0.0
        {
            for c in &mut shape {
                *c /= big;
            }
        }
        let mut mag = lam.norm();
        let mut lam = lam;
        // Rigid-body (zero-frequency) modes: |λ| at rounding level of A.
        if mag < 1e-9 * scale {
            lam = Complex::new(0.0, 0.0);
            mag = 0.0;
        }
        modes.push(Mode {
            eigenvalue: lam,
            frequency: mag / (2.0 * std::f64::consts::PI),
            damped_frequency: lam.im / (2.0 * std::f64::consts::PI),
            damping_ratio: if mag > 0.0 { -lam.re / mag } else { 0.0 },
            shape,
        });
    }
    modes.sort_by(|p, q| p.frequency.total_cmp(&q.frequency));
    Ok(modes)
}
