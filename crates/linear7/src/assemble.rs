//! Assembly of M, B, K and of the excitation of equation (20) from energy.
//!
//! # Derivation
//!
//! With q = [φ, θ, z, z1, z2, z3, φ3] (signed lateral coordinates, y + left; φ, φ3 left
//! side up +; θ nose down +), a point (x, y) of the sprung body moves vertically by
//! `w_b = z − x·θ + y·φ`; a point at lateral position y on the rear axle by
//! `w_3 = z3 + y·φ3`; a front half axle is a point mass, `w_1 = z1` (left), `w_2 = z2` (right).
//!
//! * Kinetic energy, with the body angular velocity (φ̇, θ̇, 0) and the inertia tensor
//!   entry −Dxy (Dxy = ∫x·y dm):
//!   `T = ½m ż² + ½Ix φ̇² + ½Iy θ̇² − Dxy φ̇ θ̇ + ½m1 ż1² + ½m2 ż2² + ½m3 ż3² + ½I3x φ̇3²`,
//!   hence M is diagonal except `M[φ][θ] = M[θ][φ] = −Dxy`, as in the paper.
//! * Potential energy: a suspension element at (x, y) deflects by `Δ = c·q`,
//!   `Δ = (z − x·θ + y·φ) − w_axle(y)` (positive = extension); a tyre by `Δ = a·q − h`,
//!   `a·q = w_axle(y)`. `V = Σ ½k Δ²` over springs and tyres gives
//!   `K = Σ_springs k c cᵀ + Σ_tyres k a aᵀ`.
//! * Rayleigh dissipation `R = Σ ½b Δ̇²` over dampers and tyres gives
//!   `B = Σ_dampers b c cᵀ + Σ_tyres b a aᵀ`.
//! * Lagrange's equations `d/dt ∂T/∂q̇ + ∂R/∂q̇ + ∂V/∂q = 0` give
//!   `M q̈ + B q̇ + K q = f`, `f = Σ_tyres (k h + b ḣ) a`: only the axle rows are excited.
//!
//! # Mapping to the paper's eq. (20)
//! For front tyres `f4 = k10 h1 + b10 ḣ1`, `f5 = k20 h2 + b20 ḣ2` and f6 are identical.
//! With signed y, `f7 = Σ (k h + b ḣ)·y`: positive for the left tyres 31, 32. The paper
//! writes unsigned y with `−` for the left tyres, i.e. its φ3 is the negative of ours
//! (its φ3 is positive with the left side down). `f1 = f2 = f3 = 0` in both.

use crate::params::Params;

/// Number of generalized coordinates.
pub const N: usize = 7;
/// Index of φ (body roll, rad).
pub const PHI: usize = 0;
/// Index of θ (body pitch, rad).
pub const THETA: usize = 1;
/// Index of z (body bounce, m).
pub const Z: usize = 2;
/// Index of z1 (left front half axle, m).
pub const Z1: usize = 3;
/// Index of z2 (right front half axle, m).
pub const Z2: usize = 4;
/// Index of z3 (rear axle bounce, m).
pub const Z3: usize = 5;
/// Index of φ3 (rear axle roll, rad).
pub const PHI3: usize = 6;
/// Coordinate names in order.
pub const COORDINATE_NAMES: [&str; N] = ["phi", "theta", "z", "z1", "z2", "z3", "phi3"];

/// A 7×7 real matrix, row-major.
pub type Mat7 = [[f64; N]; N];

/// The kind of a force element.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ElementKind {
    /// Air spring between body and axle.
    Spring,
    /// Damper between body and axle.
    Damper,
    /// Tyre between axle and road.
    Tyre,
}

/// One force element with its kinematics.
#[derive(Debug, Clone, PartialEq)]
pub struct Element {
    /// Kind of element.
    pub kind: ElementKind,
    /// Field path in [`Params`], e.g. `rear_springs[2]`.
    pub name: String,
    /// Δ = c·q (− h for a tyre): extension of the element (m) from static equilibrium.
    pub c: [f64; N],
    /// Stiffness (N/m), 0 for a damper.
    pub k: f64,
    /// Damping (N·s/m), 0 for a spring.
    pub b: f64,
    /// For a tyre: its index in model tyre order.
    pub tyre: Option<usize>,
}

/// The assembled linear model M q̈ + B q̇ + K q = Σ_w (gk_w h_w + gb_w ḣ_w).
#[derive(Debug, Clone, PartialEq)]
pub struct Matrices {
    /// Mass matrix (kg, kg·m²).
    pub m: Mat7,
    /// Damping matrix (N·s/m, N·m·s/rad, …).
    pub b: Mat7,
    /// Stiffness matrix (N/m, N·m/rad, …).
    pub k: Mat7,
    /// Per tyre, the generalized force per metre of road height: k_w·a_w.
    pub gk: Vec<[f64; N]>,
    /// Per tyre, the generalized force per m/s of road height rate: b_w·a_w.
    pub gb: Vec<[f64; N]>,
    /// All elements (springs, dampers, tyres) with their deflection maps.
    pub elements: Vec<Element>,
}

/// Deflection map of a point (x, y) on the sprung body: w_b = z − x·θ + y·φ.
#[must_use]
pub fn body_point(x: f64, y: f64) -> [f64; N] {
    let mut c = [0.0; N];
    c[PHI] = y;
    c[THETA] = -x;
    c[Z] = 1.0;
    c
}

fn front_axle(y: f64) -> [f64; N] {
    let mut c = [0.0; N];
    if y > 0.0 {
        c[Z1] = 1.0;
    } else {
        c[Z2] = 1.0;
    }
    c
}

fn rear_axle(y: f64) -> [f64; N] {
    let mut c = [0.0; N];
    c[Z3] = 1.0;
    c[PHI3] = y;
    c
}

fn sub(a: [f64; N], b: [f64; N]) -> [f64; N] {
    std::array::from_fn(|i| a[i] - b[i])
}

fn add_outer(mat: &mut Mat7, w: f64, c: &[f64; N]) {
    for i in 0..N {
        for j in 0..N {
            mat[i][j] += w * c[i] * c[j];
        }
    }
}

/// Assembles M, B, K, the excitation maps and the element list. Does not validate
/// (call [`Params::validate`] first).
#[must_use]
pub fn assemble(p: &Params) -> Matrices {
    let mut m = [[0.0; N]; N];
    m[PHI][PHI] = p.ix;
    m[THETA][THETA] = p.iy;
    m[PHI][THETA] = -p.dxy;
    m[THETA][PHI] = -p.dxy;
    m[Z][Z] = p.m;
    m[Z1][Z1] = p.m1;
    m[Z2][Z2] = p.m2;
    m[Z3][Z3] = p.m3;
    m[PHI3][PHI3] = p.i3x;
    let mut k = [[0.0; N]; N];
    let mut b = [[0.0; N]; N];
    let mut elements = Vec::new();
    for (list, v, front) in [
        ("front_springs", &p.front_springs, true),
        ("rear_springs", &p.rear_springs, false),
    ] {
        for (i, e) in v.iter().enumerate() {
            let axle = if front {
                front_axle(e.y)
            } else {
                rear_axle(e.y)
            };
            let c = sub(body_point(e.x, e.y), axle);
            add_outer(&mut k, e.k, &c);
            elements.push(Element {
                kind: ElementKind::Spring,
                name: format!("{list}[{i}]"),
                c,
                k: e.k,
                b: 0.0,
                tyre: None,
            });
        }
    }
    for (list, v, front) in [
        ("front_dampers", &p.front_dampers, true),
        ("rear_dampers", &p.rear_dampers, false),
    ] {
        for (i, e) in v.iter().enumerate() {
            let axle = if front {
                front_axle(e.y)
            } else {
                rear_axle(e.y)
            };
            let c = sub(body_point(e.x, e.y), axle);
            add_outer(&mut b, e.b, &c);
            elements.push(Element {
                kind: ElementKind::Damper,
                name: format!("{list}[{i}]"),
                c,
                k: 0.0,
                b: e.b,
                tyre: None,
            });
        }
    }
    let mut gk = Vec::new();
    let mut gb = Vec::new();
    let n_front = p.front_tyres.len();
    for (w, t) in p.all_tyres().enumerate() {
        let front = w < n_front;
        let a = if front {
            front_axle(t.y)
        } else {
            rear_axle(t.y)
        };
        add_outer(&mut k, t.k, &a);
        add_outer(&mut b, t.b, &a);
        gk.push(a.map(|v| v * t.k));
        gb.push(a.map(|v| v * t.b));
        let name = if front {
            format!("front_tyres[{w}]")
        } else {
            format!("rear_tyres[{}]", w - n_front)
        };
        elements.push(Element {
            kind: ElementKind::Tyre,
            name,
            c: a,
            k: t.k,
            b: t.b,
            tyre: Some(w),
        });
    }
    Matrices {
        m,
        b,
        k,
        gk,
        gb,
        elements,
    }
}

impl Matrices {
    /// The excitation vector f(t) of eq. (20) (N, N·m) for the tyre heights `h` (m) and
    /// rates `hd` (m/s), in model tyre order.
    #[must_use]
    pub fn excitation(&self, h: &[f64], hd: &[f64]) -> [f64; N] {
        let mut f = [0.0; N];
        for w in 0..self.gk.len().min(h.len()).min(hd.len()) {
            for i in 0..N {
                f[i] += self.gk[w][i] * h[w] + self.gb[w][i] * hd[w];
            }
        }
        f
    }
}
