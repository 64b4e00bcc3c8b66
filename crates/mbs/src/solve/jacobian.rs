//! The state Jacobian ∂f/∂y of `y' = f(t, y) = [q̇, q̈, ż]` assembled from the
//! force elements, for the implicit integrator's Newton matrix.
//!
//! With `H q̈ = Q(q, q̇, z, t)` and the element states' `ż = r(q, q̇, z)`:
//! `J = [[0, 1, 0], [H⁻¹ ∂Q/∂q, H⁻¹ ∂Q/∂q̇, H⁻¹ ∂Q/∂z], [∂r/∂q, ∂r/∂q̇, ∂r/∂z]]`
//! (the last block row and column are empty for a model without element
//! states, and the Jacobian is the familiar `[[0, 1], [·, ·]]`), where each element contributes
//! `∂Q/∂q ≈ −Σ k_eff g gᵀ` and `∂Q/∂q̇ ≈ −Σ c_eff g gᵀ`: g is the row of
//! the element's deflection Jacobian over the coordinates (from the freedom
//! axes S of the ancestors of its attachment bodies: the velocity of a world
//! point P moved by coordinate k is `S_k,lin + S_k,ang × P`), k_eff and c_eff
//! are the slopes of its laws at the current deflection and rate (bushings:
//! one row per axis; tyres and stops only while they carry load).
//!
//! Deliberately omitted, being small against the stiff element terms that
//! make an implicit method worthwhile: the geometric stiffness of loaded
//! elements (force/length across the line of action), gravity, the
//! velocity-product terms, and ∂H/∂q·q̈. This is an approximation for a
//! modified Newton iteration, not an exact derivative: it changes how fast
//! Newton converges, never the converged solution. [`JacobianKind::FiniteDifference`]
//! gives the exact (to differencing error) alternative.

use nalgebra::DMatrix;

use crate::elements::{Inputs, JacobianRows};
use crate::solve::system::System;

/// How [`System`] computes its state Jacobian for the implicit integrator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum JacobianKind {
    /// Assembled from the force elements (see the module docs): one
    /// evaluation of forces and mass matrix plus 2n sparse solves.
    #[default]
    Elements,
    /// Forward differences of the full right-hand side (2n + 1 evaluations).
    FiniteDifference,
}

impl System {
    /// The element-assembled Jacobian (see the module docs) at (t, y) into
    /// `jac` ((2n + m) × (2n + m)).
    pub fn element_jacobian(
        &mut self,
        t: f64,
        y: &[f64],
        jac: &mut DMatrix<f64>,
    ) -> crate::Result<()> {
        let n = self.dof();
        let dim = self.dim();
        if y.len() != dim {
            return Err(crate::MbsError::Dimension {
                what: "y".into(),
                expected: dim,
                got: y.len(),
            });
        }
        if jac.nrows() != dim || jac.ncols() != dim {
            *jac = DMatrix::zeros(dim, dim);
        }
        // Element states (deflections, contact) and the factorised mass matrix.
        let ev = self.evaluation();
        let (q, rest) = y.split_at(n);
        let (v, z) = rest.split_at(n);
        let mut qdd = std::mem::take(&mut self.jac.col);
        let r = self.accelerations_factored(t, q, v, Some(z), &mut qdd, ev);
        self.jac.col = qdd;
        r?;
        // The borrows below are disjoint fields of the system: the model and
        // the evaluation data are read, the Jacobian scratch is written.
        let System {
            model,
            ws,
            out,
            contact,
            jac: scratch,
            ..
        } = self;
        let inp = Inputs {
            t,
            q,
            qd: v,
            road: None,
            contact,
            mode: ev.contact,
            z: Some(z),
        };
        for m in [
            &mut scratch.kq,
            &mut scratch.cv,
            &mut scratch.qz,
            &mut scratch.zq,
            &mut scratch.zz,
        ] {
            m.fill(0.0);
        }
        let mut acc = JacobianRows {
            kq: &mut scratch.kq,
            cv: &mut scratch.cv,
            qz: &mut scratch.qz,
            zq: &mut scratch.zq,
            zz: &mut scratch.zz,
            row: &mut scratch.row,
        };
        for el in &model.elements {
            el.jacobian(model, ws, &inp, out, &mut acc);
        }
        // Middle blocks H⁻¹ ∂Q/∂q, H⁻¹ ∂Q/∂q̇ and H⁻¹ ∂Q/∂z, column by column.
        jac.fill(0.0);
        let col = &mut scratch.col;
        for j in 0..n {
            jac[(j, n + j)] = 1.0;
            for (src, off) in [(&scratch.kq, 0), (&scratch.cv, n)] {
                col.copy_from_slice(src.column(j).as_slice());
                ws.solve(model, col);
                for i in 0..n {
                    jac[(n + i, off + j)] = col[i];
                }
            }
        }
        let m = dim - 2 * n;
        for j in 0..m {
            col.copy_from_slice(scratch.qz.column(j).as_slice());
            ws.solve(model, col);
            for i in 0..n {
                jac[(n + i, 2 * n + j)] = col[i];
            }
        }
        // Bottom block row: the element states' rates.
        for i in 0..m {
            for j in 0..n {
                jac[(2 * n + i, j)] = scratch.zq[(i, j)];
            }
            for j in 0..m {
                jac[(2 * n + i, 2 * n + j)] = scratch.zz[(i, j)];
            }
        }
        Ok(())
    }
}
