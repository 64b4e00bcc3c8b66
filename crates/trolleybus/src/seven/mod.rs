//! The 7-DOF parameter set derived from the vehicle data by code.
//!
//! 1. Lump the 29 bodies into sprung mass, two front half axles and the rear
//!    axle ([`crate::lumping`]).
//! 2. Solve the static equilibrium of the lumped vehicle with the *nonlinear*
//!    air springs (tables and stops) and tyres (`k1 δ + k2 δ²`) under gravity:
//!    Newton's method on the seven coordinates q = [φ, θ, z, z1, z2, z3, φ3]
//!    (displacements from the design position; small rotations), with the
//!    exact tangent matrix `K = Σ k_e a_e a_eᵀ`.
//! 3. Take the tangent stiffness of every spring and tyre at its equilibrium
//!    deflection, and the sheet's linear damper rule.
//!
//! The result is a `linear7::Params` ([`Derivation::params`]), the workspace's
//! one 7-DOF parameter type; where each data element went is in
//! [`Derivation::springs`], [`Derivation::dampers`], [`Derivation::tyres`].
//! Its M, B, K are `linear7`'s assembly; [`modes_7`] adds the undamped modes and
//! [`mbs_model`] rebuilds any such set as a multibody model for cross-checks.
//!
//! Levers: an element on a front half axle that slides on a prismatic guide
//! fixed in the car body (the 29-body topology) deflects by the slide
//! `z1 − (z + y_w φ − x_w θ)`, (x_w, y_w) = wheel centre, where z1 is measured;
//! so in the 7-DOF set such springs and dampers act at the wheel centre's x, y,
//! not at their own attachment points (the sheet's hand lumping puts the front
//! springs at y = ±0.78; the tree makes them act at ±0.9765). Rear-axle elements
//! act at their own positions.
//!
//! Kinematics: a point (x, y) of the sprung mass relative to its CoG rises by
//! `z + y φ − x θ`; a point of the rear axle at lateral position y (relative to
//! the sprung CoG, as in `linear7`) by `z3 + y φ3`; a front half axle moves by
//! z1 (left) or z2 (right). Spring compression = rise of the lower end − rise of
//! the upper end; tyre deflection = design deflection − rise of the wheel centre.
//! Virtual work gives the generalised force `−F a` of a spring of force F and
//! `+F a` of a tyre, where a maps q to the element's lower-end rise.

use nalgebra::{DMatrix, SMatrix, SVector};

use crate::data::VehicleData;
use crate::elements::{AirSpringLaw, DamperLaw, TyreLaw};
use crate::error::TrolleybusError;
use crate::lumping::{Lumping, lump};
use crate::topology::topology;

const LUMP_ROOTS_SPRUNG: &str = crate::topology::LUMP_ROOTS[0];

/// Number of coordinates of the 7-DOF model.
pub const N7: usize = linear7::assemble::N;
/// Names of the 7-DOF coordinates, in order (`linear7`'s).
pub const COORDINATES_7: [&str; N7] = linear7::COORDINATE_NAMES;

/// Which unsprung body an element's lower end is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Corner {
    /// Left front half axle (z1).
    FrontLeft,
    /// Right front half axle (z2).
    FrontRight,
    /// Rear axle (z3, φ3).
    Rear,
}

/// Where an element of the vehicle data went in the derived `linear7::Params`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Placement {
    /// Name in the vehicle data (tyres: 1, 2, 31, …).
    pub name: String,
    /// Axle its lower end is on.
    pub corner: Corner,
    /// Field path in `linear7::Params` (and `linear7`'s element name), e.g.
    /// `rear_springs[2]`.
    pub field: String,
}

/// Static equilibrium of the lumped nonlinear vehicle.
#[derive(Debug, Clone, PartialEq)]
pub struct Statics7 {
    /// q at equilibrium, from the design position (rad, m).
    pub q: [f64; N7],
    /// Air springs: compression (m), force (N), tangent stiffness (N/m), data order.
    pub springs: Vec<(String, f64, f64, f64)>,
    /// Tyres: deflection (m), force (N), tangent stiffness (N/m), workspace order.
    pub tyres: Vec<(String, f64, f64, f64)>,
    /// Tangent stiffness matrix `Σ k_e a_e a_eᵀ` of the lumped nonlinear vehicle
    /// at the equilibrium (N/m, N/rad, N·m/rad; row-major, q order), assembled
    /// with each element's own upper and lower lever arms.
    pub tangent: [[f64; N7]; N7],
    /// Newton iterations used.
    pub iterations: usize,
    /// Final residual, max norm (N, N·m).
    pub residual: f64,
}

impl Statics7 {
    /// Sum of the tyre forces (N).
    #[must_use]
    pub fn tyre_force_sum(&self) -> f64 {
        self.tyres.iter().map(|t| t.2).sum()
    }
}

/// Everything the derivation produces.
#[derive(Debug, Clone, PartialEq)]
pub struct Derivation {
    /// The lumped bodies.
    pub lumping: Lumping,
    /// The nonlinear static equilibrium.
    pub statics: Statics7,
    /// The linear parameter set (positions relative to the sprung CoG; front
    /// elements on z1 for y > 0, z2 for y < 0; rear on the axle).
    pub params: linear7::Params,
    /// Air springs in data order: where each went in [`Derivation::params`].
    pub springs: Vec<Placement>,
    /// Dampers in data order.
    pub dampers: Vec<Placement>,
    /// Tyres in data (= workspace) order.
    pub tyres: Vec<Placement>,
}

impl Derivation {
    /// The sprung centre of mass in the vehicle frame (m): `params.cog_x`,
    /// `params.cog_y` and its height.
    #[must_use]
    pub fn sprung_cog(&self) -> [f64; 3] {
        let c = self.lumping.groups[0].cog;
        [c.x, c.y, c.z]
    }
}

fn corner_of(l: &Lumping, body: &str, item: &str) -> Result<Corner, TrolleybusError> {
    match l.group_of(body) {
        Some(1) => Ok(Corner::FrontLeft),
        Some(2) => Ok(Corner::FrontRight),
        Some(3) => Ok(Corner::Rear),
        _ => Err(TrolleybusError::OutOfRange {
            field: item.to_string(),
            value: f64::NAN,
            reason: format!("`{body}` is not on a front half axle or the rear axle after lumping"),
        }),
    }
}

/// Map from q to the rise of an unsprung point at lateral position y (rel. sprung CoG).
fn lower_map(c: Corner, y: f64) -> SVector<f64, N7> {
    let mut a = SVector::<f64, N7>::zeros();
    match c {
        Corner::FrontLeft => a[3] = 1.0,
        Corner::FrontRight => a[4] = 1.0,
        Corner::Rear => {
            a[5] = 1.0;
            a[6] = y;
        }
    }
    a
}

/// Map from q to the rise of a sprung point (x, y) rel. its CoG.
fn upper_map(x: f64, y: f64) -> SVector<f64, N7> {
    let mut a = SVector::<f64, N7>::zeros();
    a[0] = y;
    a[1] = -x;
    a[2] = 1.0;
    a
}

/// Undamped natural frequencies (Hz, ascending) and mass-normalised mode shapes
/// (columns) of `K v = ω² M v`, with M and K from `linear7`'s assembly.
///
/// Kept beside `linear7::Model::modes`, which reports the modes of the *damped*
/// system (`√r/2π` of each quadratic factor of D(s)): with non-proportional
/// damping those differ from the undamped eigenfrequencies (by up to 1 % for
/// the reference vehicle).
///
/// # Errors
/// [`TrolleybusError::Linear7`] for invalid parameters,
/// [`TrolleybusError::OutOfRange`] if M is not positive definite.
pub fn modes_7(p: &linear7::Params) -> Result<(Vec<f64>, DMatrix<f64>), TrolleybusError> {
    p.validate()?;
    let a = linear7::assemble::assemble(p);
    let dense = |m: &linear7::assemble::Mat7| DMatrix::from_fn(N7, N7, |i, j| m[i][j]);
    generalized_modes(&dense(&a.m), &dense(&a.k))
}

/// `K v = ω² M v` for symmetric K and symmetric positive definite M: frequencies
/// (Hz, ascending, negative ω² reported as negative Hz) and M-orthonormal shapes
/// (columns, `Vᵀ M V = I`; the sign of each column is arbitrary).
///
/// faer: Cholesky `M = L Lᵀ` (lower triangle of M read), the symmetric
/// eigenproblem of `L⁻¹ K L⁻ᵀ` (by triangular solves, symmetrised), shapes
/// `L⁻ᵀ u`.
///
/// # Errors
/// [`TrolleybusError::OutOfRange`] if M and K are not square of the same size,
/// if M is not positive definite, or if the eigenvalue iteration does not
/// converge; for a non-finite entry of M or K, the matrix and the value.
pub fn generalized_modes(
    m: &DMatrix<f64>,
    k: &DMatrix<f64>,
) -> Result<(Vec<f64>, DMatrix<f64>), TrolleybusError> {
    use faer::{Mat, Side};
    let n = m.nrows();
    if m.ncols() != n || k.nrows() != n || k.ncols() != n {
        return Err(TrolleybusError::OutOfRange {
            field: "mass and stiffness matrices".to_string(),
            value: n as f64,
            reason: format!(
                "must be square of the same size (M {}×{}, K {}×{})",
                m.nrows(),
                m.ncols(),
                k.nrows(),
                k.ncols()
            ),
        });
    }
    // faer's eigensolver passes NaN through rather than failing: check first.
    for (field, a) in [("mass matrix", m), ("stiffness matrix", k)] {
        if let Some(&v) = a.iter().find(|v| !v.is_finite()) {
            return Err(TrolleybusError::OutOfRange {
                field: field.to_string(),
                value: v,
                reason: "has a non-finite entry".to_string(),
            });
        }
    }
    let llt = Mat::<f64>::from_fn(n, n, |i, j| m[(i, j)])
        .llt(Side::Lower)
        .map_err(|_| TrolleybusError::OutOfRange {
            field: "mass matrix".to_string(),
            value: f64::NAN,
            reason: "not positive definite".to_string(),
        })?;
    let l = llt.L();
    // X = L⁻¹ K, then A = L⁻¹ Xᵀ = L⁻¹ K L⁻ᵀ (K symmetric).
    let mut x = Mat::<f64>::from_fn(n, n, |i, j| k[(i, j)]);
    l.solve_lower_triangular_in_place(x.as_mut());
    let mut a = x.transpose().to_owned();
    l.solve_lower_triangular_in_place(a.as_mut());
    let a = Mat::<f64>::from_fn(n, n, |i, j| 0.5 * (a[(i, j)] + a[(j, i)]));
    let eig = a
        .self_adjoint_eigen(Side::Lower)
        .map_err(|_| TrolleybusError::OutOfRange {
            field: "stiffness matrix".to_string(),
            value: f64::NAN,
            reason: "the eigenvalues of L⁻¹ K L⁻ᵀ did not converge".to_string(),
        })?;
    // faer sorts the eigenvalues ascending; the sort keeps that documented
    // order independent of the library's.
    let w2 = eig.S().column_vector();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| w2[i].total_cmp(&w2[j]));
    let mut v = eig.U().to_owned();
    l.transpose().solve_upper_triangular_in_place(v.as_mut());
    let freqs = order
        .iter()
        .map(|&i| w2[i].signum() * w2[i].abs().sqrt() / (2.0 * std::f64::consts::PI))
        .collect();
    let shapes = DMatrix::from_fn(n, n, |r, c| v[(r, order[c])]);
    Ok((freqs, shapes))
}

/// The Newton step `dq = K⁻¹ r` of the lumped statics by faer's
/// partial-pivoting LU; `None` for a singular tangent, which shows as a
/// non-finite step (faer does not report a zero pivot).
fn newton_step(k: &SMatrix<f64, N7, N7>, r: &SVector<f64, N7>) -> Option<SVector<f64, N7>> {
    use faer::linalg::solvers::Solve;
    let lu = faer::Mat::<f64>::from_fn(N7, N7, |i, j| k[(i, j)]).partial_piv_lu();
    let x = lu.solve(faer::Col::<f64>::from_fn(N7, |i| r[i]));
    let dq = SVector::<f64, N7>::from_fn(|i, _| x[i]);
    dq.iter().all(|v| v.is_finite()).then_some(dq)
}

struct SpringIn {
    name: String,
    corner: Corner,
    x: f64,
    y: f64,
    y_lower: f64,
    law: AirSpringLaw,
}

struct TyreIn {
    name: String,
    corner: Corner,
    x: f64,
    y: f64,
    delta0: f64,
    law: TyreLaw,
}

/// Relative convergence of the lumped static equilibrium: residual max norm
/// below 1e-12 of the total weight (≈ 1e-7 N on 1.07e5 N) — Newton converges
/// quadratically, so this costs one or two extra iterations over 1e-9.
const STATICS_RTOL: f64 = 1e-12;

/// Derives the 7-DOF set and everything on the way.
///
/// # Errors
/// Lumping or topology errors, [`TrolleybusError::Equilibrium`] if Newton fails.
pub fn derive(data: &VehicleData) -> Result<Derivation, TrolleybusError> {
    let topo = topology(data)?;
    let lumping = lump(data, &topo)?;
    let g = data.gravity;
    let s = &lumping.groups[0];
    let (xc, yc) = (s.cog.x, s.cog.y);
    // Lever of an element between the sprung body and a front half axle. The
    // half axle slides on a prismatic guide fixed in the car body, so it rolls
    // and pitches with the body and the element's deflection is its slide
    // s = z1 − (z + y_w φ − x_w θ), with (x_w, y_w) the point where z1 is
    // measured (the wheel centre): the element acts with that lever, whatever
    // its own position. Elements on the rear axle (a free body) act at their
    // own position.
    let guided_lever = |corner: Corner| -> Option<(f64, f64)> {
        let root = match corner {
            Corner::FrontLeft => crate::topology::LUMP_ROOTS[1],
            Corner::FrontRight => crate::topology::LUMP_ROOTS[2],
            Corner::Rear => return None,
        };
        let j = topo.joint_of(root)?;
        if j.kind != crate::topology::JointKind::Pri3
            || j.parent.as_deref() != Some(LUMP_ROOTS_SPRUNG)
        {
            return None;
        }
        data.tyres.iter().find_map(|t| {
            let same = corner_of(&lumping, &t.wheel, "").ok() == Some(corner);
            let c = data.bodies.get(&t.wheel)?.centre_of_mass();
            same.then_some((c.x - xc, c.y - yc))
        })
    };
    let lever = |corner: Corner, upper: [f64; 3]| {
        guided_lever(corner).unwrap_or((upper[0] - xc, upper[1] - yc))
    };
    let mut springs = Vec::new();
    for e in &data.air_springs {
        let item = format!("air_springs[{}]", e.name);
        let corner = corner_of(&lumping, &e.lower_body, &item)?;
        let (x, y) = lever(corner, e.upper);
        springs.push(SpringIn {
            name: e.name.clone(),
            corner,
            x,
            y,
            y_lower: e.lower[1] - yc,
            law: AirSpringLaw::new(data.table(&item, &e.table)?, &data.air_spring_stops),
        });
    }
    let mut tyres = Vec::new();
    for t in &data.tyres {
        let item = format!("tyres[{}]", t.name);
        let wheel = data.body(&item, &t.wheel)?.centre_of_mass();
        let model = data.tyre_model(t)?;
        tyres.push(TyreIn {
            name: t.name.clone(),
            corner: corner_of(&lumping, &t.wheel, &item)?,
            x: wheel.x - xc,
            y: wheel.y - yc,
            delta0: model.static_deflection,
            law: TyreLaw::new(model),
        });
    }
    // Gravity: on z, z1, z2, z3 and the rear group's moment on φ3.
    let mut q_grav = SVector::<f64, N7>::zeros();
    q_grav[2] = -lumping.groups[0].mass * g;
    q_grav[3] = -lumping.groups[1].mass * g;
    q_grav[4] = -lumping.groups[2].mass * g;
    q_grav[5] = -lumping.groups[3].mass * g;
    q_grav[6] = -lumping.groups[3].mass * g * (lumping.groups[3].cog.y - yc);
    let weight = lumping.groups.iter().map(|l| l.mass).sum::<f64>() * g;
    let eval = |q: &SVector<f64, N7>| {
        let mut r = q_grav;
        let mut k = SMatrix::<f64, N7, N7>::zeros();
        for sp in &springs {
            let a = lower_map(sp.corner, sp.y_lower) - upper_map(sp.x, sp.y);
            let (f, kt) = sp.law.force(a.dot(q));
            r -= a * f;
            k += a * a.transpose() * kt;
        }
        for ty in &tyres {
            let a = lower_map(ty.corner, ty.y);
            let (f, kt) = ty.law.elastic(ty.delta0 - a.dot(q));
            r += a * f;
            k += a * a.transpose() * kt;
        }
        (r, k)
    };
    let mut q = SVector::<f64, N7>::zeros();
    let mut iterations = 0;
    let mut residual = f64::INFINITY;
    let mut tangent = SMatrix::<f64, N7, N7>::zeros();
    while iterations < 50 {
        let (r, k) = eval(&q);
        residual = r.amax();
        tangent = k;
        if residual <= STATICS_RTOL * weight {
            break;
        }
        let dq = newton_step(&k, &r).ok_or_else(|| TrolleybusError::Equilibrium {
            model: "lumped 7-DOF vehicle".to_string(),
            residual,
            iterations,
        })?;
        q += dq;
        iterations += 1;
    }
    if residual > STATICS_RTOL * weight {
        return Err(TrolleybusError::Equilibrium {
            model: "lumped 7-DOF vehicle".to_string(),
            residual,
            iterations,
        });
    }
    let front = |c: Corner| c != Corner::Rear;
    // The field path of the next element of `list` on `corner`, counting the
    // front and rear lists separately (`linear7`'s element names).
    let place = |placed: &[Placement], name: &str, corner: Corner, list: &str| {
        let side = if front(corner) { "front" } else { "rear" };
        let n = placed
            .iter()
            .filter(|e| front(e.corner) == front(corner))
            .count();
        Placement {
            name: name.to_string(),
            corner,
            field: format!("{side}_{list}[{n}]"),
        }
    };
    let mut params = linear7::Params {
        description: format!("{}: 7-DOF set derived from the 29-body vehicle data", data.name),
        sources: std::collections::BTreeMap::from([(
            "all".to_string(),
            "estimate: derived by trolleybus::seven from the vehicle data (lumping, tangent stiffness at the computed static equilibrium, the sheet's damper rule)".to_string(),
        )]),
        m: lumping.groups[0].mass,
        m1: lumping.groups[1].mass,
        m2: lumping.groups[2].mass,
        m3: lumping.groups[3].mass,
        ix: lumping.groups[0].ix(),
        iy: lumping.groups[0].iy(),
        i3x: lumping.groups[3].ix(),
        dxy: lumping.groups[0].dxy(),
        cog_x: xc,
        cog_y: yc,
        front_springs: Vec::new(),
        rear_springs: Vec::new(),
        front_dampers: Vec::new(),
        rear_dampers: Vec::new(),
        front_tyres: Vec::new(),
        rear_tyres: Vec::new(),
    };
    // Springs and dampers act on the axle at the lateral position of their
    // upper end: `linear7::Params` has one y per element, which is exact when
    // the lower end is at the same y (as in the reference data); the statics
    // above use both ends.
    let mut st_springs = Vec::new();
    let mut pl_springs = Vec::new();
    for sp in &springs {
        let a = lower_map(sp.corner, sp.y_lower) - upper_map(sp.x, sp.y);
        let x = a.dot(&q);
        let (f, k) = sp.law.force(x);
        st_springs.push((sp.name.clone(), x, f, k));
        pl_springs.push(place(&pl_springs, &sp.name, sp.corner, "springs"));
        let s = linear7::Spring {
            x: sp.x,
            y: sp.y,
            k,
        };
        if front(sp.corner) {
            params.front_springs.push(s);
        } else {
            params.rear_springs.push(s);
        }
    }
    let mut st_tyres = Vec::new();
    let mut pl_tyres = Vec::new();
    for ty in &tyres {
        let a = lower_map(ty.corner, ty.y);
        let d = ty.delta0 - a.dot(&q);
        let (f, k) = ty.law.elastic(d);
        st_tyres.push((ty.name.clone(), d, f, k));
        pl_tyres.push(place(&pl_tyres, &ty.name, ty.corner, "tyres"));
        let t = linear7::TyreParams {
            name: ty.name.clone(),
            x: ty.x,
            y: ty.y,
            k,
            b: ty.law.damping,
        };
        if front(ty.corner) {
            params.front_tyres.push(t);
        } else {
            params.rear_tyres.push(t);
        }
    }
    let mut pl_dampers = Vec::new();
    for e in &data.dampers {
        let item = format!("dampers[{}]", e.name);
        let corner = corner_of(&lumping, &e.lower_body, &item)?;
        let (x, y) = lever(corner, e.upper);
        pl_dampers.push(place(&pl_dampers, &e.name, corner, "dampers"));
        let b = DamperLaw::new(data.table(&item, &e.table)?).linear_coefficient();
        let d = linear7::Damper { x, y, b };
        if front(corner) {
            params.front_dampers.push(d);
        } else {
            params.rear_dampers.push(d);
        }
    }
    let statics = Statics7 {
        q: q.into(),
        springs: st_springs,
        tyres: st_tyres,
        tangent: std::array::from_fn(|i| std::array::from_fn(|j| tangent[(i, j)])),
        iterations,
        residual,
    };
    Ok(Derivation {
        lumping,
        statics,
        params,
        springs: pl_springs,
        dampers: pl_dampers,
        tyres: pl_tyres,
    })
}

/// Convenience: only the derived `linear7` parameter set.
///
/// # Errors
/// As [`derive()`].
pub fn derive_7dof(data: &VehicleData) -> Result<linear7::Params, TrolleybusError> {
    Ok(derive(data)?.params)
}

mod mbs_twin;

pub use mbs_twin::{MBS_COORDINATES, mbs_model};

#[cfg(test)]
mod tests {
    use super::*;

    fn derivation() -> Derivation {
        derive(&VehicleData::skoda_21tr().expect("reference data")).expect("derivation")
    }

    /// The 2-DOF generalized eigenproblem with a full (non-diagonal) M:
    /// det(K − λM) = 0 is the quadratic det(M) λ² − (M₁₁K₂₂ + M₂₂K₁₁ − 2M₁₂K₁₂) λ
    /// + det(K) = 0.
    #[test]
    fn generalized_modes_match_the_closed_form_two_dof_roots() {
        let tau = 2.0 * std::f64::consts::PI;
        // Positive definite K (both ω² > 0) and an indefinite K (one ω² < 0,
        // reported as a negative frequency).
        for kk in [[3.0e4, -1.0e4, 2.0e4], [-1.0e4, 0.5e4, 2.0e4]] {
            let m = DMatrix::<f64>::from_row_slice(2, 2, &[200.0, 50.0, 50.0, 100.0]);
            let k = DMatrix::<f64>::from_row_slice(2, 2, &[kk[0], kk[1], kk[1], kk[2]]);
            let a = m.determinant();
            let b = -(m[(0, 0)] * k[(1, 1)] + m[(1, 1)] * k[(0, 0)] - 2.0 * m[(0, 1)] * k[(0, 1)]);
            let c = k.determinant();
            let d = (b * b - 4.0 * a * c).sqrt();
            let lam = [(-b - d) / (2.0 * a), (-b + d) / (2.0 * a)];
            let (f, v) = generalized_modes(&m, &k).expect("modes");
            for i in 0..2 {
                let want = lam[i].signum() * lam[i].abs().sqrt() / tau;
                // Well-conditioned 2×2 (cond(M) ≈ 3.6): the roots to 1e-13
                // relative, a few hundred ulps for the quadratic's own rounding.
                assert!(
                    (f[i] - want).abs() < 1e-13 * want.abs(),
                    "f[{i}] {} vs {want}",
                    f[i]
                );
                // K v = λ M v and vᵀ M v = 1 to 1e-12 of the scale of K v.
                let vi = v.column(i);
                let res = &k * vi - &m * vi * lam[i];
                assert!(
                    res.amax() < 1e-12 * (&k * vi).amax().max(1.0),
                    "residual {res}"
                );
                assert!(((vi.transpose() * &m * vi)[(0, 0)] - 1.0).abs() < 1e-13);
            }
        }
    }

    #[test]
    fn generalized_modes_reject_bad_matrices_with_the_field() {
        let m = DMatrix::<f64>::identity(2, 2);
        let k = DMatrix::<f64>::identity(2, 2);
        let not_pd = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
        let e = generalized_modes(&not_pd, &k).unwrap_err().to_string();
        assert!(
            e.contains("mass matrix") && e.contains("positive definite"),
            "{e}"
        );
        let e = generalized_modes(&m, &DMatrix::identity(3, 3))
            .unwrap_err()
            .to_string();
        assert!(e.contains("same size"), "{e}");
        let nan = DMatrix::from_row_slice(2, 2, &[f64::NAN, 0.0, 0.0, 1.0]);
        let e = generalized_modes(&m, &nan).unwrap_err().to_string();
        assert!(e.contains("stiffness matrix") && e.contains("NaN"), "{e}");
        let e = generalized_modes(&nan, &k).unwrap_err().to_string();
        assert!(e.contains("mass matrix") && e.contains("NaN"), "{e}");
    }

    /// The faer route against nalgebra's (the one it replaced: Cholesky,
    /// `symmetric_eigen` of L⁻¹ K L⁻ᵀ) on the reference vehicle's 7-DOF set.
    #[test]
    fn modes_7_agree_with_the_nalgebra_route() {
        let p = derivation().params;
        let (f, v) = modes_7(&p).expect("modes");
        let a = linear7::assemble::assemble(&p);
        let m = DMatrix::from_fn(N7, N7, |i, j| a.m[i][j]);
        let k = DMatrix::from_fn(N7, N7, |i, j| a.k[i][j]);
        let linv = m
            .clone()
            .cholesky()
            .expect("spd")
            .l()
            .try_inverse()
            .expect("inv");
        let s = &linv * &k * linv.transpose();
        let eig = ((&s + s.transpose()) * 0.5).symmetric_eigen();
        let mut order: Vec<usize> = (0..N7).collect();
        order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
        for (c, &i) in order.iter().enumerate() {
            let want = eig.eigenvalues[i].sqrt() / (2.0 * std::f64::consts::PI);
            // Two backward-stable solvers: ω² agree to ≈ ε·ω²_max, relative
            // ε·(11.3/0.69)² ≈ 6e-14 for the lowest mode (3e-14 in f; 2.3e-14
            // measured); 1e-12 leaves a factor 30.
            assert!(
                (f[c] - want).abs() < 1e-12 * want,
                "f[{c}] {} vs {want}",
                f[c]
            );
            // Shapes up to sign: errors ≈ ε·ω²_max/gap, the closest pair
            // (8.46, 8.56 Hz) 1.3 % of ω²_max apart: ≈ 2e-14 (5e-14 measured);
            // 1e-11 of the shape's size leaves a factor 200 for cond(L).
            let w = linv.transpose() * eig.eigenvectors.column(i);
            let sign = if w.dot(&v.column(c)) < 0.0 { -1.0 } else { 1.0 };
            let diff = (v.column(c) * sign - &w).amax();
            assert!(diff < 1e-11 * w.amax(), "shape {c}: {diff}");
        }
    }

    #[test]
    fn newton_step_solves_the_tangent_system() {
        let k = derivation().statics.tangent;
        let k = SMatrix::<f64, N7, N7>::from_fn(|i, j| k[i][j]);
        // Manufactured solution: r = K x for a chosen x (m, rad).
        let x =
            SVector::<f64, N7>::from_column_slice(&[1e-3, -2e-3, 0.05, 0.01, -0.02, 0.03, 4e-3]);
        let r = k * x;
        let dq = newton_step(&k, &r).expect("regular tangent");
        // LU with partial pivoting: relative error ≲ n·ε·cond(K); cond(K) of
        // the tangent is ≈ 20 (asserted < 1e4 below, 2-norm by SVD), so
        // 7·ε·1e4 ≈ 1.6e-11 bounds it (2.8e-16 measured).
        let cond = {
            let s = k.svd(false, false).singular_values;
            s.max() / s.min()
        };
        assert!(cond < 1e4, "cond(K) = {cond}");
        assert!((dq - x).amax() < 2e-11 * x.amax(), "{}", (dq - x).amax());
        // The old route (nalgebra's LU) gives the same step.
        let old = k.lu().solve(&r).expect("regular");
        assert!((dq - old).amax() < 2e-11 * x.amax());
        // A coordinate without stiffness (zero row and column): singular.
        let mut sing = k;
        sing.row_mut(3).fill(0.0);
        sing.column_mut(3).fill(0.0);
        assert!(newton_step(&sing, &r).is_none());
    }

    #[test]
    fn tyre_forces_carry_the_weight_exactly() {
        let d = derivation();
        let w = 10_950.0 * 9.81;
        // Vertical force balance of the converged Newton solution: the residual is
        // ≤ 1e-12·W, so 1e-9 relative is a safe bound.
        assert!((d.statics.tyre_force_sum() - w).abs() < 1e-9 * w);
    }

    #[test]
    fn axle_loads_are_within_2_percent_of_the_sheets_targets() {
        let d = derivation();
        let g = 9.81;
        let front: f64 = d.statics.tyres[..2].iter().map(|t| t.2).sum::<f64>() / g;
        let rear: f64 = d.statics.tyres[2..].iter().map(|t| t.2).sum::<f64>() / g;
        // The sheet's mass estimates "aim at" 4 000 / 6 950 kg; 2 % is the bound.
        assert!((front - 4000.0).abs() < 0.02 * 4000.0, "front {front}");
        assert!((rear - 6950.0).abs() < 0.02 * 6950.0, "rear {rear}");
    }

    #[test]
    fn derived_set_is_close_to_the_sheets_hand_lumped_set() {
        let p = derivation().params;
        // The sheet's hand-lumped values (vehicle-data.md, "7-DOF set"), which it
        // calls approximate. Masses: the same lumping rule, so 0.1 % (the sheet
        // rounds to 0.5 kg). CoG: 5 mm (the sheet rounds to mm and places the
        // split rod halves at the rod centres' x). Sprung Ix, Iy, Dxy: 2 %, 2 %, 5 %
        // (parallel-axis terms of small bodies and slender-rod inertias the sheet
        // rounds away; Dxy is a small difference of large terms). I3x: 15 %: the
        // sheet's 570 kg·m² leaves out the wheels' own roll inertia (4 × 12) and the
        // rod halves' y², z² terms (≈ 30), which the derived value includes.
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
        assert!(rel(p.m, 9056.5) < 0.001, "m {}", p.m);
        assert!(rel(p.m1, 373.5) < 0.001, "m1 {}", p.m1);
        assert!(rel(p.m2, 367.5) < 0.001, "m2 {}", p.m2);
        assert!(rel(p.m3, 1152.5) < 0.001, "m3 {}", p.m3);
        assert!((p.cog_x + 3.650).abs() < 0.005, "x {}", p.cog_x);
        assert!((p.cog_y + 0.0095).abs() < 0.005, "y {}", p.cog_y);
        assert!(rel(p.ix, 12_047.0) < 0.02, "ix {}", p.ix);
        assert!(rel(p.iy, 104_408.0) < 0.02, "iy {}", p.iy);
        assert!(rel(p.dxy, 671.6) < 0.05, "dxy {}", p.dxy);
        assert!(rel(p.i3x, 570.0) < 0.15, "i3x {}", p.i3x);
        // The sheet's "about" linear equivalents: 80 / 70 kN/m springs, 0.977 /
        // 0.955 MN/m tyres, read at the design height. The derived tangents are
        // taken at the computed equilibrium, where the body rolls ≈ 4.5 mrad to the
        // right (its CoG is 9 mm right of the centre line), so the springs sit up
        // to ±4.4 mm off design height, where the polytropic slope changes by
        // ≈ 0.9 %/mm: 5 % for the springs, 1 % for the tyres (their loads change
        // by ≈ 1.5 %, their slope by a third of that).
        let sheet = [
            ("front springs", &p.front_springs, 80e3, 0.05),
            ("rear springs", &p.rear_springs, 70e3, 0.05),
        ];
        for (list, springs, k_sheet, tol) in sheet {
            assert_eq!(springs.len(), if list == "front springs" { 2 } else { 4 });
            for (i, s) in springs.iter().enumerate() {
                assert!(rel(s.k, k_sheet) < tol, "{list}[{i}] {}", s.k);
            }
        }
        let sheet = [
            ("front tyres", &p.front_tyres, 0.977e6, 0.01),
            ("rear tyres", &p.rear_tyres, 0.955e6, 0.01),
        ];
        for (list, tyres, k_sheet, tol) in sheet {
            assert_eq!(tyres.len(), if list == "front tyres" { 2 } else { 4 });
            for t in tyres {
                assert!(rel(t.k, k_sheet) < tol, "{} {}", t.name, t.k);
            }
        }
    }

    #[test]
    fn modes_are_m_orthonormal_and_positive() {
        let p = derivation().params;
        let (f, v) = modes_7(&p).expect("modes");
        let a = linear7::assemble::assemble(&p);
        let m = DMatrix::from_fn(N7, N7, |i, j| a.m[i][j]);
        let k = DMatrix::from_fn(N7, N7, |i, j| a.k[i][j]);
        let vtmv = v.transpose() * &m * &v;
        let vtkv = v.transpose() * &k * &v;
        for i in 0..N7 {
            assert!(f[i] > 0.0);
            for j in 0..N7 {
                let e = if i == j { 1.0 } else { 0.0 };
                // Orthonormality from a symmetric eigensolver: 1e-9 is round-off
                // amplified by cond(M) ≈ 1e5/370.
                assert!((vtmv[(i, j)] - e).abs() < 1e-9);
                let w2 = (2.0 * std::f64::consts::PI * f[i]).powi(2);
                assert!((vtkv[(i, j)] - e * w2).abs() < 1e-9 * w2.max(1.0) * 1e3);
            }
        }
    }

    #[test]
    fn linear7_stiffness_is_the_tangent_of_the_lumped_statics() {
        // Two assemblies of K from different code: the Newton tangent
        // Σ k a aᵀ (virtual work, a = lower − upper rise) and linear7's energy
        // assembly of the derived set. The tangent stiffnesses are the same
        // numbers, so only the summation order differs: 1e-12 of max |K| is
        // a few thousand ulps for 16 rank-one terms.
        let d = derivation();
        let k = linear7::assemble::assemble(&d.params).k;
        let scale = k.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        for i in 0..N7 {
            for j in 0..N7 {
                let diff = (k[i][j] - d.statics.tangent[i][j]).abs();
                assert!(
                    diff < 1e-12 * scale,
                    "K[{i}][{j}]: {} vs {}",
                    k[i][j],
                    d.statics.tangent[i][j]
                );
            }
        }
    }

    #[test]
    fn placements_name_linear7_elements_of_the_right_kind() {
        let d = derivation();
        let m = linear7::Model::new(&d.params).expect("linear7 model");
        for (list, kind, n) in [
            (&d.springs, linear7::ElementKind::Spring, 6),
            (&d.dampers, linear7::ElementKind::Damper, 6),
            (&d.tyres, linear7::ElementKind::Tyre, 6),
        ] {
            assert_eq!(list.len(), n);
            for e in list {
                let i = m.element_index(&e.field).expect(&e.field);
                assert_eq!(m.matrices.elements[i].kind, kind, "{}", e.field);
                assert_eq!(e.field.starts_with("rear"), e.corner == Corner::Rear);
            }
        }
        let tyres: Vec<&str> = d.tyres.iter().map(|t| t.name.as_str()).collect();
        assert_eq!(tyres, ["1", "2", "31", "32", "41", "42"]);
    }

    #[test]
    fn mbs_model_rejects_invalid_parameters_with_the_field() {
        let mut p = derivation().params;
        p.m1 = -1.0;
        let e = mbs_model(&p).expect_err("negative mass");
        assert!(e.to_string().contains("m1"), "{e}");
    }
}
