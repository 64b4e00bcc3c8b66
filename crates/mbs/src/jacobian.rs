//! The state Jacobian ∂f/∂y of `y' = f(t, y) = [q̇, q̈]` assembled from the
//! force elements, for the implicit integrator's Newton matrix.
//!
//! With `H q̈ = Q(q, q̇, t)`:
//! `J = [[0, 1], [H⁻¹ ∂Q/∂q, H⁻¹ ∂Q/∂q̇]]`, where each element contributes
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

use crate::model::{ElementKind, NONE, StopOn};
use crate::spatial::V3;
use crate::system::{ContactMode, System};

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

/// A sparse row over the coordinates with a dense scratch.
#[derive(Debug, Clone)]
pub(crate) struct Row {
    val: Vec<f64>,
    idx: Vec<usize>,
    mark: Vec<bool>,
}

impl Row {
    pub(crate) fn new(n: usize) -> Row {
        Row {
            val: vec![0.0; n],
            idx: Vec::with_capacity(n),
            mark: vec![false; n],
        }
    }

    fn clear(&mut self) {
        for &i in &self.idx {
            self.val[i] = 0.0;
            self.mark[i] = false;
        }
        self.idx.clear();
    }

    #[inline]
    fn add(&mut self, k: usize, v: f64) {
        if !self.mark[k] {
            self.mark[k] = true;
            self.idx.push(k);
        }
        self.val[k] += v;
    }

    /// m += coef · g gᵀ.
    fn outer(&self, m: &mut DMatrix<f64>, coef: f64) {
        if coef == 0.0 {
            return;
        }
        for &j in &self.idx {
            let gj = coef * self.val[j];
            for &i in &self.idx {
                m[(i, j)] += self.val[i] * gj;
            }
        }
    }
}

impl System {
    /// Adds `sign · (lin · v_P + ang · ω)` per coordinate for the body
    /// `body` and world point `p` to `row`.
    fn point_row(&self, row: &mut Row, body: usize, p: &V3, lin: &V3, ang: &V3, sign: f64) {
        if body == NONE {
            return;
        }
        let model = self.model();
        let ws = self.workspace();
        let mut k = model.body_last_dof[body];
        while k != NONE {
            let s = &ws.s[k];
            let vp = s.lin + s.ang.cross(p);
            row.add(k, sign * (lin.dot(&vp) + ang.dot(&s.ang)));
            k = model.dofs[k].parent;
        }
    }

    /// The element-assembled Jacobian (see the module docs) at (t, y) into `jac` (2n × 2n).
    pub fn element_jacobian(
        &mut self,
        t: f64,
        y: &[f64],
        jac: &mut DMatrix<f64>,
    ) -> crate::Result<()> {
        let n = self.dof();
        if y.len() != 2 * n {
            return Err(crate::MbsError::Dimension {
                what: "y".into(),
                expected: 2 * n,
                got: y.len(),
            });
        }
        if jac.nrows() != 2 * n || jac.ncols() != 2 * n {
            *jac = DMatrix::zeros(2 * n, 2 * n);
        }
        // Element states (deflections, contact) and the factorised mass matrix.
        let mut qdd = std::mem::take(&mut self.jac_scratch);
        qdd.resize(n, 0.0);
        let (q, v) = y.split_at(n);
        self.accelerations_factored(t, q, v, &mut qdd)?;
        self.jac_scratch = qdd;
        let mut kq = std::mem::take(&mut self.jac_k);
        let mut cv = std::mem::take(&mut self.jac_c);
        let mut row = std::mem::replace(&mut self.jac_row, Row::new(0));
        if kq.nrows() != n {
            kq = DMatrix::zeros(n, n);
            cv = DMatrix::zeros(n, n);
            row = Row::new(n);
        }
        kq.fill(0.0);
        cv.fill(0.0);
        let zero = V3::zeros();
        for el in &self.model().elements {
            let out = self.outputs()[el.channel];
            row.clear();
            match &el.kind {
                ElementKind::SpringDamper {
                    a,
                    b,
                    spring,
                    damper,
                    l_ref,
                    ..
                } => {
                    let (pa, pb) = (self.workspace().point(a), self.workspace().point(b));
                    let d = pb - pa;
                    let l = d.norm();
                    if l <= 1e-12 {
                        continue;
                    }
                    let dir = d / l;
                    self.point_row(&mut row, b.body, &pb, &dir, &zero, 1.0);
                    self.point_row(&mut row, a.body, &pa, &dir, &zero, -1.0);
                    row.outer(&mut kq, -spring.slope(l - l_ref));
                    row.outer(&mut cv, -damper.slope(out.rate));
                }
                ElementKind::Stop {
                    on, law, damping, ..
                } => {
                    if out.force <= 0.0 {
                        continue;
                    }
                    match on {
                        StopOn::Distance(a, b) => {
                            let (pa, pb) = (self.workspace().point(a), self.workspace().point(b));
                            let d = pb - pa;
                            let l = d.norm();
                            if l <= 1e-12 {
                                continue;
                            }
                            let dir = d / l;
                            self.point_row(&mut row, b.body, &pb, &dir, &zero, 1.0);
                            self.point_row(&mut row, a.body, &pa, &dir, &zero, -1.0);
                        }
                        StopOn::Coordinate(k) => row.add(*k, 1.0),
                    }
                    let pen = out.deflection;
                    row.outer(&mut kq, -(law.slope(pen) + damping * out.rate));
                    row.outer(&mut cv, -damping * pen);
                }
                ElementKind::Bushing { a, b, k, c } => {
                    let pb = self.workspace().point(b);
                    let ra = self.workspace().frame(a);
                    for i in 0..6 {
                        if k[i] == 0.0 && c[i] == 0.0 {
                            continue;
                        }
                        row.clear();
                        let axis: V3 = ra.column(i % 3).into();
                        let (lin, ang) = if i < 3 { (axis, zero) } else { (zero, axis) };
                        self.point_row(&mut row, b.body, &pb, &lin, &ang, 1.0);
                        self.point_row(&mut row, a.body, &pb, &lin, &ang, -1.0);
                        row.outer(&mut kq, -k[i]);
                        row.outer(&mut cv, -c[i]);
                    }
                }
                ElementKind::JointSpringDamper {
                    dof,
                    spring,
                    damper,
                    ..
                } => {
                    kq[(*dof, *dof)] -= spring.slope(out.deflection);
                    cv[(*dof, *dof)] -= damper.slope(out.rate);
                }
                ElementKind::Coupling { a, b, ratio, k, c } => {
                    row.add(*a, 1.0);
                    row.add(*b, -ratio);
                    row.outer(&mut kq, -k);
                    row.outer(&mut cv, -c);
                }
                ElementKind::Tyre {
                    wheel,
                    stiffness,
                    damping,
                    lift_off,
                    slot,
                    ..
                } => {
                    let loaded = if *lift_off {
                        out.force > 0.0
                            && match self.contact_mode() {
                                ContactMode::Events => self.contact()[*slot],
                                ContactMode::State => true,
                            }
                    } else {
                        true
                    };
                    if !loaded {
                        continue;
                    }
                    let pc = self.workspace().point(wheel);
                    self.point_row(&mut row, wheel.body, &pc, &V3::z(), &zero, 1.0);
                    row.outer(&mut kq, -stiffness.slope(out.deflection));
                    row.outer(&mut cv, -damping);
                }
            }
        }
        // Lower blocks H⁻¹ ∂Q/∂q and H⁻¹ ∂Q/∂q̇, column by column.
        jac.fill(0.0);
        let mut col = std::mem::take(&mut self.jac_scratch);
        for j in 0..n {
            jac[(j, n + j)] = 1.0;
            for (src, off) in [(&kq, 0), (&cv, n)] {
                col.copy_from_slice(src.column(j).as_slice());
                self.workspace().solve(self.model(), &mut col);
                for i in 0..n {
                    jac[(n + i, off + j)] = col[i];
                }
            }
        }
        self.jac_scratch = col;
        self.jac_k = kq;
        self.jac_c = cv;
        self.jac_row = row;
        Ok(())
    }
}
