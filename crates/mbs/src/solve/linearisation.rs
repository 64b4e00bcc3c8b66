//! Linearisation at q (q̇ = 0): `M = H(q)`, `K = −∂Q/∂q`, `B = −∂Q/∂q̇` by
//! central differences of the generalised forces, so that
//! `M δq̈ + B δq̇ + K δq = 0`. Evaluated on a flat road with state-based tyre
//! contact ([`Evaluation::STATIC`]).
//!
//! Element states z (a Maxwell damper's) are held at their equilibrium
//! value for q ([`System::state_equilibrium`]) in [`linearize`]: M, B, K
//! are then the second-order part alone. [`linearize_states`] adds their
//! blocks, `M δq̈ + B δq̇ + K δq + K_z δz = 0`,
//! `δż = R_q δq + R_v δq̇ + R_z δz`, and [`StateLinearization::modes`]
//! gives the modes of the full state matrix (a Maxwell damper between two
//! fixed points adds the real eigenvalue −k/c).

use nalgebra::DMatrix;

use faer::linalg::solvers::Solve;

use crate::error::{MbsError, Result};
use crate::solve::modes::{Mode, mass_factor, modes_of_state_matrix, to_faer};
use crate::solve::statics::fd_step;
use crate::solve::system::{Evaluation, System};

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

impl Linearization {
    /// The linearisation restricted to the coordinates `keep` (indices, in the
    /// order given): the others held at their operating point, e.g. free spins
    /// removed before a modal analysis.
    ///
    /// # Panics
    /// If an index is out of range.
    #[must_use]
    pub fn select(&self, keep: &[usize]) -> Linearization {
        let sub = |a: &DMatrix<f64>| a.select_rows(keep).select_columns(keep);
        Linearization {
            q: keep.iter().map(|&k| self.q[k]).collect(),
            m: sub(&self.m),
            b: sub(&self.b),
            k: sub(&self.k),
        }
    }
}

/// A linearisation with the element states:
/// `M δq̈ + B δq̇ + K δq + K_z δz = 0`, `δż = R_q δq + R_v δq̇ + R_z δz`
/// about (q, q̇ = 0, z).
#[derive(Debug, Clone, PartialEq)]
pub struct StateLinearization {
    /// M, B, K with the element states held at `z`.
    pub lin: Linearization,
    /// Element states of the operating point (their equilibrium at q).
    pub z: Vec<f64>,
    /// `K_z = −∂Q/∂z` (n × m).
    pub kz: DMatrix<f64>,
    /// `R_q = ∂ż/∂q` (m × n).
    pub rq: DMatrix<f64>,
    /// `R_v = ∂ż/∂q̇` (m × n).
    pub rv: DMatrix<f64>,
    /// `R_z = ∂ż/∂z` (m × m).
    pub rz: DMatrix<f64>,
}

impl StateLinearization {
    /// The state matrix A of `[δq, δq̇, δz]′ = A [δq, δq̇, δz]`:
    /// `[[0, I, 0], [−M⁻¹K, −M⁻¹B, −M⁻¹K_z], [R_q, R_v, R_z]]`.
    ///
    /// # Errors
    /// A mass matrix that is not positive definite.
    pub fn state_matrix(&self) -> Result<DMatrix<f64>> {
        let n = self.lin.m.nrows();
        let m = self.z.len();
        let chol = mass_factor(&self.lin.m)?;
        let mut a = DMatrix::<f64>::zeros(2 * n + m, 2 * n + m);
        for (block, off) in [(&self.lin.k, 0), (&self.lin.b, n), (&self.kz, 2 * n)] {
            let s = chol.solve(&to_faer(block));
            for i in 0..n {
                for j in 0..s.ncols() {
                    a[(n + i, off + j)] = -s[(i, j)];
                }
            }
        }
        for i in 0..n {
            a[(i, n + i)] = 1.0;
        }
        for i in 0..m {
            for j in 0..n {
                a[(2 * n + i, j)] = self.rq[(i, j)];
                a[(2 * n + i, n + j)] = self.rv[(i, j)];
            }
            for j in 0..m {
                a[(2 * n + i, 2 * n + j)] = self.rz[(i, j)];
            }
        }
        Ok(a)
    }

    /// The modes of [`StateLinearization::state_matrix`], as
    /// [`crate::modal_analysis`] gives them (shapes over the coordinates; a
    /// mode of the element states alone has a zero or round-off shape).
    ///
    /// # Errors
    /// A mass matrix that is not positive definite; non-finite matrices.
    pub fn modes(&self) -> Result<Vec<Mode>> {
        modes_of_state_matrix(to_faer(&self.state_matrix()?).as_ref(), self.lin.m.nrows())
    }
}

/// Linearises the system about (q, q̇ = 0) on a flat road with state-based
/// tyre contact, by central differences of the generalised forces; element
/// states held at their equilibrium (see the module docs).
pub fn linearize(sys: &mut System, q: &[f64]) -> Result<Linearization> {
    Ok(linearize_states(sys, q)?.lin)
}

/// [`linearize`] with the element-state blocks (see the module docs),
/// about their equilibrium at q.
pub fn linearize_states(sys: &mut System, q: &[f64]) -> Result<StateLinearization> {
    let n = sys.dof();
    if q.len() != n {
        return Err(MbsError::Dimension {
            what: "q".into(),
            expected: n,
            got: q.len(),
        });
    }
    let z = sys.state_equilibrium(q)?;
    let nz = z.len();
    let m = sys.mass_matrix(q);
    let mut k = DMatrix::zeros(n, n);
    let mut b = DMatrix::zeros(n, n);
    let mut kz = DMatrix::zeros(n, nz);
    let mut rq = DMatrix::zeros(nz, n);
    let mut rv = DMatrix::zeros(nz, n);
    let mut rz = DMatrix::zeros(nz, nz);
    let mut qt = q.to_vec();
    let mut v = vec![0.0; n];
    let mut zt = z.clone();
    let (mut rp, mut rm) = (vec![0.0; n], vec![0.0; n]);
    let (mut sp, mut sm) = (vec![0.0; nz], vec![0.0; nz]);
    let zero = vec![0.0; n];
    let st = Evaluation::STATIC;
    // One central difference: Q and ż at the + and − points into rp/sp, rm/sm.
    macro_rules! central {
        ($set:expr, $reset:expr, $q:expr, $v:expr, $z:expr) => {{
            $set(1.0);
            sys.generalized_forces_with_states(0.0, $q, $v, Some($z), &mut rp, st)?;
            sp.copy_from_slice(sys.state_rates());
            $set(-1.0);
            sys.generalized_forces_with_states(0.0, $q, $v, Some($z), &mut rm, st)?;
            sm.copy_from_slice(sys.state_rates());
            $reset();
        }};
    }
    for j in 0..n {
        let h = fd_step(q[j]);
        central!(
            |s: f64| qt[j] = q[j] + s * h,
            || qt[j] = q[j],
            &qt,
            &zero,
            &z
        );
        for i in 0..n {
            k[(i, j)] = -(rp[i] - rm[i]) / (2.0 * h);
        }
        for i in 0..nz {
            rq[(i, j)] = (sp[i] - sm[i]) / (2.0 * h);
        }
        // Rates: ±1e-6 (m/s, rad/s) keeps the tyres' max(0, ·) on one side at equilibrium.
        let hv = 1e-6;
        central!(|s: f64| v[j] = s * hv, || v[j] = 0.0, q, &v, &z);
        for i in 0..n {
            b[(i, j)] = -(rp[i] - rm[i]) / (2.0 * hv);
        }
        for i in 0..nz {
            rv[(i, j)] = (sp[i] - sm[i]) / (2.0 * hv);
        }
    }
    for j in 0..nz {
        let h = fd_step(z[j]);
        central!(
            |s: f64| zt[j] = z[j] + s * h,
            || zt[j] = z[j],
            q,
            &zero,
            &zt
        );
        for i in 0..n {
            kz[(i, j)] = -(rp[i] - rm[i]) / (2.0 * h);
        }
        for i in 0..nz {
            rz[(i, j)] = (sp[i] - sm[i]) / (2.0 * h);
        }
    }
    Ok(StateLinearization {
        lin: Linearization {
            q: q.to_vec(),
            m,
            b,
            k,
        },
        z,
        kz,
        rq,
        rv,
        rz,
    })
}
