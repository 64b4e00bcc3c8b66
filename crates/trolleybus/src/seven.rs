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
pub const N7: usize = 7;
/// Names of the 7-DOF coordinates, in order.
pub const COORDINATES_7: [&str; N7] = ["phi", "theta", "z", "z1", "z2", "z3", "phi3"];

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

/// One element of the 7-DOF model, positions relative to the sprung CoG.
#[derive(Debug, Clone, PartialEq)]
pub struct Element7 {
    /// Name in the vehicle data (tyres: 1, 2, 31, …).
    pub name: String,
    /// Axle it acts on.
    pub corner: Corner,
    /// Upper end (springs, dampers) or contact point (tyres), x relative to the sprung CoG (m).
    pub x: f64,
    /// Lateral position relative to the sprung CoG (m): of the upper end on the body.
    pub y: f64,
    /// Lateral position of the lower end relative to the sprung CoG (m).
    pub y_lower: f64,
    /// Linear(ised) coefficient: stiffness (N/m) or damping (N·s/m).
    pub coefficient: f64,
    /// Tyres only: radial damping (N·s/m).
    pub damping: f64,
}

/// The derived 7-DOF parameters (the shape of `linear7::Params`).
#[derive(Debug, Clone, PartialEq)]
pub struct SevenDof {
    /// Sprung mass (kg).
    pub m: f64,
    /// Left front half axle (kg).
    pub m1: f64,
    /// Right front half axle (kg).
    pub m2: f64,
    /// Rear axle (kg).
    pub m3: f64,
    /// Sprung roll inertia about its CoG (kg·m²).
    pub ix: f64,
    /// Sprung pitch inertia about its CoG (kg·m²).
    pub iy: f64,
    /// Rear-axle roll inertia about its CoG (kg·m²).
    pub i3x: f64,
    /// Sprung product of inertia ∫ x y dm (kg·m²).
    pub dxy: f64,
    /// Sprung CoG in the vehicle frame (m).
    pub cog: [f64; 3],
    /// Air springs, tangent stiffness at equilibrium (N/m).
    pub springs: Vec<Element7>,
    /// Dampers, sheet's linear rule (N·s/m).
    pub dampers: Vec<Element7>,
    /// Tyres, tangent stiffness at equilibrium (N/m) and damping, workspace order.
    pub tyres: Vec<Element7>,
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
    /// The linear parameter set.
    pub params: SevenDof,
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

/// Mass matrix of a 7-DOF set: diag(Ix, Iy, m, m1, m2, m3, I3x) with m12 = m21 = −Dxy.
#[must_use]
pub fn mass_matrix(p: &SevenDof) -> SMatrix<f64, N7, N7> {
    let mut m = SMatrix::<f64, N7, N7>::zeros();
    for (i, v) in [p.ix, p.iy, p.m, p.m1, p.m2, p.m3, p.i3x]
        .into_iter()
        .enumerate()
    {
        m[(i, i)] = v;
    }
    m[(0, 1)] = -p.dxy;
    m[(1, 0)] = -p.dxy;
    m
}

/// Stiffness matrix of a 7-DOF set (N/m, N/rad, N·m/rad).
#[must_use]
pub fn stiffness_matrix(p: &SevenDof) -> SMatrix<f64, N7, N7> {
    let mut k = SMatrix::<f64, N7, N7>::zeros();
    for s in &p.springs {
        let a = lower_map(s.corner, s.y_lower) - upper_map(s.x, s.y);
        k += a * a.transpose() * s.coefficient;
    }
    for t in &p.tyres {
        let a = lower_map(t.corner, t.y_lower);
        k += a * a.transpose() * t.coefficient;
    }
    k
}

/// Damping matrix of a 7-DOF set (N·s/m …).
#[must_use]
pub fn damping_matrix(p: &SevenDof) -> SMatrix<f64, N7, N7> {
    let mut b = SMatrix::<f64, N7, N7>::zeros();
    for d in &p.dampers {
        let a = lower_map(d.corner, d.y_lower) - upper_map(d.x, d.y);
        b += a * a.transpose() * d.coefficient;
    }
    for t in &p.tyres {
        let a = lower_map(t.corner, t.y_lower);
        b += a * a.transpose() * t.damping;
    }
    b
}

/// Undamped natural frequencies (Hz, ascending) and mass-normalised mode shapes
/// (columns) of `K v = ω² M v`, via the Cholesky factor of M.
///
/// # Errors
/// [`TrolleybusError::OutOfRange`] if M is not positive definite.
pub fn modes_7(p: &SevenDof) -> Result<(Vec<f64>, DMatrix<f64>), TrolleybusError> {
    let m = DMatrix::from_iterator(N7, N7, mass_matrix(p).iter().copied());
    let k = DMatrix::from_iterator(N7, N7, stiffness_matrix(p).iter().copied());
    generalized_modes(&m, &k)
}

/// `K v = ω² M v` for symmetric K and symmetric positive definite M: frequencies
/// (Hz, ascending, negative ω² reported as negative Hz) and M-orthonormal shapes.
///
/// # Errors
/// [`TrolleybusError::OutOfRange`] if M is not positive definite.
pub fn generalized_modes(
    m: &DMatrix<f64>,
    k: &DMatrix<f64>,
) -> Result<(Vec<f64>, DMatrix<f64>), TrolleybusError> {
    let n = m.nrows();
    let chol = m
        .clone()
        .cholesky()
        .ok_or_else(|| TrolleybusError::OutOfRange {
            field: "mass matrix".to_string(),
            value: f64::NAN,
            reason: "not positive definite".to_string(),
        })?;
    let l = chol.l();
    let linv = l
        .clone()
        .try_inverse()
        .ok_or_else(|| TrolleybusError::OutOfRange {
            field: "mass matrix".to_string(),
            value: f64::NAN,
            reason: "Cholesky factor singular".to_string(),
        })?;
    let a = &linv * k * linv.transpose();
    let a = (&a + a.transpose()) * 0.5;
    let eig = a.symmetric_eigen();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let mut freqs = Vec::with_capacity(n);
    let mut shapes = DMatrix::zeros(n, n);
    for (c, &i) in order.iter().enumerate() {
        let w2 = eig.eigenvalues[i];
        freqs.push(w2.signum() * w2.abs().sqrt() / (2.0 * std::f64::consts::PI));
        let v = linv.transpose() * eig.eigenvectors.column(i);
        shapes.set_column(c, &v);
    }
    Ok((freqs, shapes))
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
    while iterations < 50 {
        let (r, k) = eval(&q);
        residual = r.amax();
        if residual <= STATICS_RTOL * weight {
            break;
        }
        let dq = k
            .lu()
            .solve(&r)
            .ok_or_else(|| TrolleybusError::Equilibrium {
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
    let mut st_springs = Vec::new();
    let mut p_springs = Vec::new();
    for sp in &springs {
        let a = lower_map(sp.corner, sp.y_lower) - upper_map(sp.x, sp.y);
        let x = a.dot(&q);
        let (f, k) = sp.law.force(x);
        st_springs.push((sp.name.clone(), x, f, k));
        p_springs.push(Element7 {
            name: sp.name.clone(),
            corner: sp.corner,
            x: sp.x,
            y: sp.y,
            y_lower: sp.y_lower,
            coefficient: k,
            damping: 0.0,
        });
    }
    let mut st_tyres = Vec::new();
    let mut p_tyres = Vec::new();
    for ty in &tyres {
        let a = lower_map(ty.corner, ty.y);
        let d = ty.delta0 - a.dot(&q);
        let (f, k) = ty.law.elastic(d);
        st_tyres.push((ty.name.clone(), d, f, k));
        p_tyres.push(Element7 {
            name: ty.name.clone(),
            corner: ty.corner,
            x: ty.x,
            y: ty.y,
            y_lower: ty.y,
            coefficient: k,
            damping: ty.law.damping,
        });
    }
    let mut p_dampers = Vec::new();
    for e in &data.dampers {
        let item = format!("dampers[{}]", e.name);
        let corner = corner_of(&lumping, &e.lower_body, &item)?;
        let (x, y) = lever(corner, e.upper);
        p_dampers.push(Element7 {
            name: e.name.clone(),
            corner,
            x,
            y,
            y_lower: e.lower[1] - yc,
            coefficient: DamperLaw::new(data.table(&item, &e.table)?).linear_coefficient(),
            damping: 0.0,
        });
    }
    let gr = &lumping.groups;
    let params = SevenDof {
        m: gr[0].mass,
        m1: gr[1].mass,
        m2: gr[2].mass,
        m3: gr[3].mass,
        ix: gr[0].ix(),
        iy: gr[0].iy(),
        i3x: gr[3].ix(),
        dxy: gr[0].dxy(),
        cog: [gr[0].cog.x, gr[0].cog.y, gr[0].cog.z],
        springs: p_springs,
        dampers: p_dampers,
        tyres: p_tyres,
    };
    let statics = Statics7 {
        q: q.into(),
        springs: st_springs,
        tyres: st_tyres,
        iterations,
        residual,
    };
    Ok(Derivation {
        lumping,
        statics,
        params,
    })
}

/// Convenience: only the parameter set.
///
/// # Errors
/// As [`derive()`].
pub fn derive_params(data: &VehicleData) -> Result<SevenDof, TrolleybusError> {
    Ok(derive(data)?.params)
}

/// The derived set as `linear7` parameters (positions relative to the sprung
/// CoG; front elements on z1 for y > 0, z2 for y < 0; rear on the axle).
///
/// # Errors
/// As [`derive()`].
pub fn derive_7dof(data: &VehicleData) -> Result<linear7::Params, TrolleybusError> {
    Ok(to_linear7(&derive(data)?.params, &data.name))
}

/// Converts a [`SevenDof`] set to `linear7::Params`.
#[must_use]
pub fn to_linear7(p: &SevenDof, name: &str) -> linear7::Params {
    let front = |c: Corner| c != Corner::Rear;
    let spring = |e: &Element7| linear7::Spring {
        x: e.x,
        y: e.y,
        k: e.coefficient,
    };
    let damper = |e: &Element7| linear7::Damper {
        x: e.x,
        y: e.y,
        b: e.coefficient,
    };
    let tyre = |e: &Element7| linear7::TyreParams {
        name: e.name.clone(),
        x: e.x,
        y: e.y,
        k: e.coefficient,
        b: e.damping,
    };
    let mut sources = std::collections::BTreeMap::new();
    sources.insert(
        "all".to_string(),
        "estimate: derived by trolleybus::seven from the vehicle data (lumping, tangent stiffness at the computed static equilibrium, the sheet's damper rule)".to_string(),
    );
    linear7::Params {
        description: format!("{name}: 7-DOF set derived from the 29-body vehicle data"),
        sources,
        m: p.m,
        m1: p.m1,
        m2: p.m2,
        m3: p.m3,
        ix: p.ix,
        iy: p.iy,
        i3x: p.i3x,
        dxy: p.dxy,
        cog_x: p.cog[0],
        cog_y: p.cog[1],
        front_springs: p
            .springs
            .iter()
            .filter(|e| front(e.corner))
            .map(spring)
            .collect(),
        rear_springs: p
            .springs
            .iter()
            .filter(|e| !front(e.corner))
            .map(spring)
            .collect(),
        front_dampers: p
            .dampers
            .iter()
            .filter(|e| front(e.corner))
            .map(damper)
            .collect(),
        rear_dampers: p
            .dampers
            .iter()
            .filter(|e| !front(e.corner))
            .map(damper)
            .collect(),
        front_tyres: p
            .tyres
            .iter()
            .filter(|e| front(e.corner))
            .map(tyre)
            .collect(),
        rear_tyres: p
            .tyres
            .iter()
            .filter(|e| !front(e.corner))
            .map(tyre)
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn derivation() -> Derivation {
        derive(&VehicleData::skoda_21tr().expect("reference data")).expect("derivation")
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
        assert!((p.cog[0] + 3.650).abs() < 0.005, "x {}", p.cog[0]);
        assert!((p.cog[1] + 0.0095).abs() < 0.005, "y {}", p.cog[1]);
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
        for s in &p.springs {
            let k_sheet = if s.corner == Corner::Rear { 70e3 } else { 80e3 };
            assert!(
                rel(s.coefficient, k_sheet) < 0.05,
                "{} {}",
                s.name,
                s.coefficient
            );
        }
        for t in &p.tyres {
            let k_sheet = if t.corner == Corner::Rear {
                0.955e6
            } else {
                0.977e6
            };
            assert!(
                rel(t.coefficient, k_sheet) < 0.01,
                "{} {}",
                t.name,
                t.coefficient
            );
        }
    }

    #[test]
    fn modes_are_m_orthonormal_and_positive() {
        let p = derivation().params;
        let (f, v) = modes_7(&p).expect("modes");
        let m = DMatrix::from_iterator(N7, N7, mass_matrix(&p).iter().copied());
        let k = DMatrix::from_iterator(N7, N7, stiffness_matrix(&p).iter().copied());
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
}
