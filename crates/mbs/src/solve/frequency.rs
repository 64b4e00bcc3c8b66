//! The model linearised about static equilibrium *with its road input*, and
//! its frequency response.
//!
//! About (q, q̇ = 0) on a road at rest (h = ḣ = 0 under every tyre) with every
//! tyre in the contact state its deflection gives ([`ContactMode::State`]):
//!
//! ```text
//! M δq̈ + B δq̇ + K δq = K_r h + B_r ḣ
//! ```
//!
//! M, B, K are [`linearize`](crate::linearize)'s (the same matrices the modes come from); the
//! road-input matrices are `K_r = ∂Q/∂h`, `B_r = ∂Q/∂ḣ` (n × m, one column
//! per road tyre name, [`Model::road_tyre_names`] in order of first
//! appearance), by central differences of the generalised forces with the
//! road height (±1e-6 m) or rate (±1e-6 m/s) under that road tyre alone.
//! Every element output channel ([`Model::channel_names`]: deflection, rate,
//! force) is linearised the same way in q, q̇, h and ḣ, so that for a
//! harmonic road `h = Re(u e^{iωt})` (u: complex amplitude per road tyre)
//!
//! ```text
//! Z(ω) x = (K_r + iω B_r) u,   Z(ω) = K − ω² M + iω B,
//! y = (C_q + iω C_q̇) x + (D_h + iω D_ḣ) u
//! ```
//!
//! gives the complex amplitudes x of δq and y of every output.
//!
//! **Element states** (a Maxwell damper's z, [`Model::n_states`]) enter as in
//! [`linearize_states`]: with ζ the complex amplitude of δz and s = iω,
//!
//! ```text
//! [ Z(ω)               K_z     ] [x]   [ (K_r + s B_r) u ]
//! [ −(R_q + s R_v)   s I − R_z ] [ζ] = [ (S_h + s S_ḣ) u ],
//! y = (C_q + s C_q̇) x + C_z ζ + (D_h + s D_ḣ) u,
//! ```
//!
//! `K_z = −∂Q/∂z`, `R_· = ∂ż/∂·` about z at its equilibrium for q, the
//! road-input rows `S_h = ∂ż/∂h`, `S_ḣ = ∂ż/∂ḣ` and the output rows
//! `C_z = ∂y/∂z` by the same central differences; every other derivative
//! is taken with z held there. The system is solved per frequency (faer's
//! partial-pivoting LU); without element states it is `Z(ω) x = (K_r + iω
//! B_r) u` alone.
//!
//! **Piecewise-linear laws** (damper tables with a node at zero rate, stops
//! at their contact point) linearise by the central difference that straddles
//! the kink: the *mean* of the two one-sided slopes (for a damper table with
//! a node at v = 0, (c_rebound + c_compression)/2). Smooth laws (pchip
//! tables, polynomial tyres) linearise to their tangent, with differencing
//! error O(h²). The step is the one [`linearize`](crate::linearize) uses, so M, B, K and the
//! input and output rows are consistent. A tyre is in contact if it is loaded
//! at q (the linearisation does not represent lift-off).

use faer::Mat;
use faer::linalg::solvers::Solve;
use nalgebra::{Complex, DMatrix, DVector};

use crate::error::{MbsError, Result};
use crate::model::Model;
use crate::road_input::RoadInput;
use crate::solve::linearisation::{Linearization, linearize_states};
use crate::solve::statics::fd_step;
use crate::solve::system::{ContactMode, Evaluation, System};

/// Step (m for h, m/s for ḣ and q̇) of the central differences in the road
/// and the rates: small against any deflection at rest, so the tyres and the
/// stops stay on the side of their kink the equilibrium has.
const RATE_STEP: f64 = 1e-6;

/// Linear rows of one output quantity (over all element channels):
/// `y ≈ q·δq + qd·δq̇ + z·δz + h·h + hd·ḣ`.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputRows {
    /// ∂y/∂q (channels × coordinates).
    pub q: DMatrix<f64>,
    /// ∂y/∂q̇ (channels × coordinates).
    pub qd: DMatrix<f64>,
    /// ∂y/∂z (channels × element states; no columns without states).
    pub z: DMatrix<f64>,
    /// ∂y/∂h (channels × road tyres).
    pub h: DMatrix<f64>,
    /// ∂y/∂ḣ (channels × road tyres).
    pub hd: DMatrix<f64>,
}

impl OutputRows {
    fn zeros(nc: usize, n: usize, nz: usize, m: usize) -> OutputRows {
        OutputRows {
            q: DMatrix::zeros(nc, n),
            qd: DMatrix::zeros(nc, n),
            z: DMatrix::zeros(nc, nz),
            h: DMatrix::zeros(nc, m),
            hd: DMatrix::zeros(nc, m),
        }
    }

    /// Complex amplitudes of the outputs for coordinate amplitude `x`,
    /// element-state amplitude `zeta` and road `u` at ω.
    fn apply(
        &self,
        omega: f64,
        x: &DVector<Complex<f64>>,
        zeta: &DVector<Complex<f64>>,
        u: &DVector<Complex<f64>>,
    ) -> Vec<Complex<f64>> {
        let iw = Complex::new(0.0, omega);
        let cx = self.q.map(|v| Complex::new(v, 0.0)) + self.qd.map(|v| iw * v);
        let du = self.h.map(|v| Complex::new(v, 0.0)) + self.hd.map(|v| iw * v);
        let mut y = cx * x + du * u;
        if !zeta.is_empty() {
            y += self.z.map(|v| Complex::new(v, 0.0)) * zeta;
        }
        y.iter().copied().collect()
    }
}

/// The model linearised about static equilibrium with its road input and
/// its element outputs (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct RoadLinearization {
    /// M, B, K (the coordinates of the model).
    pub lin: Linearization,
    /// Road tyre names, one per input column.
    pub road_tyres: Vec<String>,
    /// ∂Q/∂h (n × m; N/m or N·m/m).
    pub kr: DMatrix<f64>,
    /// ∂Q/∂ḣ (n × m; N·s/m or N·m·s/m).
    pub br: DMatrix<f64>,
    /// Element states of the operating point (their equilibrium at q;
    /// empty without element states).
    pub z: Vec<f64>,
    /// `K_z = −∂Q/∂z` (n × states).
    pub kz: DMatrix<f64>,
    /// `R_q = ∂ż/∂q` (states × n).
    pub rq: DMatrix<f64>,
    /// `R_v = ∂ż/∂q̇` (states × n).
    pub rv: DMatrix<f64>,
    /// `R_z = ∂ż/∂z` (states × states).
    pub rz: DMatrix<f64>,
    /// `S_h = ∂ż/∂h` (states × m).
    pub sh: DMatrix<f64>,
    /// `S_ḣ = ∂ż/∂ḣ` (states × m).
    pub shd: DMatrix<f64>,
    /// Element channel deflections (m or rad).
    pub deflection: OutputRows,
    /// Element channel rates (m/s or rad/s).
    pub rate: OutputRows,
    /// Element channel forces (N or N·m).
    pub force: OutputRows,
}

/// Complex amplitudes of the linearised model's harmonic response.
#[derive(Debug, Clone, PartialEq)]
pub struct Response {
    /// δq of every coordinate (m or rad per unit road input).
    pub q: Vec<Complex<f64>>,
    /// δq̈ = −ω² δq.
    pub qdd: Vec<Complex<f64>>,
    /// δz of every element state (empty without element states).
    pub z: Vec<Complex<f64>>,
    /// Element channel deflections ([`Model::channel_names`] order).
    pub deflection: Vec<Complex<f64>>,
    /// Element channel rates.
    pub rate: Vec<Complex<f64>>,
    /// Element channel forces.
    pub force: Vec<Complex<f64>>,
}

/// A road that is flat except under one road tyre, where it has a given
/// height and rate: the probe of the central differences.
#[derive(Debug, Clone)]
struct ProbeRoad {
    names: Vec<String>,
    slot: usize,
    h: f64,
    hd: f64,
}

impl RoadInput for ProbeRoad {
    fn tyre_index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }
    fn height(&self, i: usize, _t: f64) -> (f64, f64) {
        if i == self.slot {
            (self.h, self.hd)
        } else {
            (0.0, 0.0)
        }
    }
    fn breakpoints(&self) -> Vec<f64> {
        Vec::new()
    }
}

/// Unique road tyre names of a model in order of first appearance.
pub fn road_tyres(model: &Model) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    for n in model.road_tyre_names() {
        if !names.iter().any(|m| m == n) {
            names.push(n.to_string());
        }
    }
    names
}

/// The evaluation of the linearisation: contact from the state, road used.
const PROBE: Evaluation = Evaluation {
    contact: ContactMode::State,
    flat_road: false,
};

/// Forces, outputs and element-state rates of `sys` at (q, q̇, z) with its
/// road: (Q, [deflection, rate, force] per channel, ż).
fn probe(
    sys: &mut System,
    (q, qd, z): (&[f64], &[f64], &[f64]),
    gf: &mut [f64],
    out: &mut [[f64; 3]],
    zdot: &mut [f64],
) -> Result<()> {
    sys.generalized_forces_with_states(0.0, q, qd, Some(z), gf, PROBE)?;
    for (o, c) in out.iter_mut().zip(sys.outputs()) {
        *o = [c.deflection, c.rate, c.force];
    }
    zdot.copy_from_slice(sys.state_rates());
    Ok(())
}

/// Linearises `sys`'s model about (q, q̇ = 0) with its road input and outputs
/// (see the module docs). `sys` supplies the model; its own road and
/// contact state are not used.
///
/// # Errors
/// [`MbsError::Dimension`] for a q of the wrong length; force-element errors.
pub fn linearize_road(sys: &mut System, q: &[f64]) -> Result<RoadLinearization> {
    let sl = linearize_states(sys, q)?;
    let z = sl.z.clone();
    let nz = z.len();
    let n = sys.dof();
    let model = sys.shared_model().clone();
    let names = road_tyres(&model);
    let m = names.len();
    let nc = model.channel_names().len();
    let mut probe_sys = System::shared(
        model.clone(),
        Box::new(ProbeRoad {
            names: names.clone(),
            slot: usize::MAX,
            h: 0.0,
            hd: 0.0,
        }),
    )?;
    let mut rows = [
        OutputRows::zeros(nc, n, nz, m),
        OutputRows::zeros(nc, n, nz, m),
        OutputRows::zeros(nc, n, nz, m),
    ];
    let zero = vec![0.0; n];
    let mut gp = vec![0.0; n];
    let mut gm = vec![0.0; n];
    let mut op = vec![[0.0; 3]; nc];
    let mut om = vec![[0.0; 3]; nc];
    let mut sp = vec![0.0; nz];
    let mut sm = vec![0.0; nz];
    let store = |rows: &mut [OutputRows; 3],
                 pick: fn(&mut OutputRows) -> &mut DMatrix<f64>,
                 j: usize,
                 op: &[[f64; 3]],
                 om: &[[f64; 3]],
                 h: f64| {
        for (k, r) in rows.iter_mut().enumerate() {
            let mat = pick(r);
            for c in 0..nc {
                mat[(c, j)] = (op[c][k] - om[c][k]) / (2.0 * h);
            }
        }
    };
    // Outputs in q, q̇ and z (flat road: the probe road with no active slot).
    let mut qt = q.to_vec();
    let mut v = zero.clone();
    for j in 0..n {
        let h = fd_step(q[j]);
        qt[j] = q[j] + h;
        probe(&mut probe_sys, (&qt, &zero, &z), &mut gp, &mut op, &mut sp)?;
        qt[j] = q[j] - h;
        probe(&mut probe_sys, (&qt, &zero, &z), &mut gm, &mut om, &mut sm)?;
        qt[j] = q[j];
        store(&mut rows, |r| &mut r.q, j, &op, &om, h);
        v[j] = RATE_STEP;
        probe(&mut probe_sys, (q, &v, &z), &mut gp, &mut op, &mut sp)?;
        v[j] = -RATE_STEP;
        probe(&mut probe_sys, (q, &v, &z), &mut gm, &mut om, &mut sm)?;
        v[j] = 0.0;
        store(&mut rows, |r| &mut r.qd, j, &op, &om, RATE_STEP);
    }
    let mut zt = z.clone();
    for j in 0..nz {
        // The step linearize_states takes in z, so C_z and K_z are consistent.
        let h = fd_step(z[j]);
        zt[j] = z[j] + h;
        probe(&mut probe_sys, (q, &zero, &zt), &mut gp, &mut op, &mut sp)?;
        zt[j] = z[j] - h;
        probe(&mut probe_sys, (q, &zero, &zt), &mut gm, &mut om, &mut sm)?;
        zt[j] = z[j];
        store(&mut rows, |r| &mut r.z, j, &op, &om, h);
    }
    // Road inputs: height and rate under one road tyre at a time.
    let mut kr = DMatrix::zeros(n, m);
    let mut br = DMatrix::zeros(n, m);
    let mut sh = DMatrix::zeros(nz, m);
    let mut shd = DMatrix::zeros(nz, m);
    for s in 0..m {
        for (rate, mat, smat) in [(false, &mut kr, &mut sh), (true, &mut br, &mut shd)] {
            let set = |sign: f64,
                       sys: &mut System,
                       gf: &mut [f64],
                       out: &mut [[f64; 3]],
                       zdot: &mut [f64]| {
                let road = ProbeRoad {
                    names: names.clone(),
                    slot: s,
                    h: if rate { 0.0 } else { sign * RATE_STEP },
                    hd: if rate { sign * RATE_STEP } else { 0.0 },
                };
                *sys = System::shared(model.clone(), Box::new(road))?;
                probe(sys, (q, &zero, &z), gf, out, zdot)
            };
            set(1.0, &mut probe_sys, &mut gp, &mut op, &mut sp)?;
            set(-1.0, &mut probe_sys, &mut gm, &mut om, &mut sm)?;
            for i in 0..n {
                mat[(i, s)] = (gp[i] - gm[i]) / (2.0 * RATE_STEP);
            }
            for i in 0..nz {
                smat[(i, s)] = (sp[i] - sm[i]) / (2.0 * RATE_STEP);
            }
            let pick: fn(&mut OutputRows) -> &mut DMatrix<f64> =
                if rate { |r| &mut r.hd } else { |r| &mut r.h };
            store(&mut rows, pick, s, &op, &om, RATE_STEP);
        }
    }
    let [deflection, rate, force] = rows;
    Ok(RoadLinearization {
        lin: sl.lin,
        road_tyres: names,
        kr,
        br,
        z,
        kz: sl.kz,
        rq: sl.rq,
        rv: sl.rv,
        rz: sl.rz,
        sh,
        shd,
        deflection,
        rate,
        force,
    })
}

impl RoadLinearization {
    /// Dynamic stiffness `Z(s) = K + s B + s² M` at complex frequency s (1/s),
    /// with the element states held (see [`Self::system_matrix`]).
    pub fn dynamic_stiffness(&self, s: Complex<f64>) -> DMatrix<Complex<f64>> {
        let l = &self.lin;
        DMatrix::from_fn(l.m.nrows(), l.m.ncols(), |i, j| {
            Complex::new(l.k[(i, j)], 0.0) + s * l.b[(i, j)] + s * s * l.m[(i, j)]
        })
    }

    /// The matrix of the harmonic response at complex frequency s (1/s),
    /// `[[Z(s), K_z], [−(R_q + s R_v), s I − R_z]]` over `[δq, δz]` (see the
    /// module docs); [`Self::dynamic_stiffness`] without element states.
    pub fn system_matrix(&self, s: Complex<f64>) -> DMatrix<Complex<f64>> {
        let n = self.lin.m.nrows();
        let nz = self.z.len();
        let mut a = DMatrix::zeros(n + nz, n + nz);
        self.fill_system_matrix(s, |i, j, v| a[(i, j)] = v);
        a
    }

    /// Calls `set(i, j, value)` for every entry of [`Self::system_matrix`]
    /// that may be nonzero.
    fn fill_system_matrix(&self, s: Complex<f64>, mut set: impl FnMut(usize, usize, Complex<f64>)) {
        let l = &self.lin;
        let n = l.m.nrows();
        let nz = self.z.len();
        for j in 0..n {
            for i in 0..n {
                set(
                    i,
                    j,
                    Complex::new(l.k[(i, j)], 0.0) + s * l.b[(i, j)] + s * s * l.m[(i, j)],
                );
            }
        }
        for j in 0..nz {
            for i in 0..n {
                set(i, n + j, Complex::new(self.kz[(i, j)], 0.0));
            }
            for i in 0..nz {
                let eye = if i == j { s } else { Complex::new(0.0, 0.0) };
                set(n + i, n + j, eye - self.rz[(i, j)]);
            }
        }
        for j in 0..n {
            for i in 0..nz {
                set(
                    n + i,
                    j,
                    -(Complex::new(self.rq[(i, j)], 0.0) + s * self.rv[(i, j)]),
                );
            }
        }
    }

    /// Harmonic response at angular frequency `omega` (rad/s, ≥ 0) to the road
    /// `h = Re(u e^{iωt})`, `u[k]` the complex amplitude (m) under road tyre k
    /// ([`Self::road_tyres`]); with the element states, if the model has any
    /// (see the module docs).
    ///
    /// # Errors
    /// [`MbsError::Dimension`] for a `u` of the wrong length;
    /// [`MbsError::SingularLinearization`] when the system matrix is singular
    /// (ω at an undamped natural frequency, or 0 with a free coordinate such
    /// as a wheel spin).
    pub fn response(&self, omega: f64, u: &[Complex<f64>]) -> Result<Response> {
        let m = self.road_tyres.len();
        if u.len() != m {
            return Err(MbsError::Dimension {
                what: "road input amplitudes".into(),
                expected: m,
                got: u.len(),
            });
        }
        let n = self.lin.m.nrows();
        let nz = self.z.len();
        let iw = Complex::new(0.0, omega);
        let uv = DVector::from_column_slice(u);
        let mut a = Mat::<Complex<f64>>::zeros(n + nz, n + nz);
        self.fill_system_matrix(iw, |i, j, v| a[(i, j)] = v);
        let rhs_q = (self.kr.map(|v| Complex::new(v, 0.0)) + self.br.map(|v| iw * v)) * &uv;
        let rhs_z = (self.sh.map(|v| Complex::new(v, 0.0)) + self.shd.map(|v| iw * v)) * &uv;
        let rhs =
            Mat::<Complex<f64>>::from_fn(
                n + nz,
                1,
                |i, _| {
                    if i < n { rhs_q[i] } else { rhs_z[i - n] }
                },
            );
        let sol = a.partial_piv_lu().solve(&rhs);
        let all: Vec<Complex<f64>> = (0..n + nz).map(|i| sol[(i, 0)]).collect();
        if !all.iter().all(|c| c.re.is_finite() && c.im.is_finite()) {
            return Err(MbsError::SingularLinearization { omega });
        }
        let x = DVector::from_column_slice(&all[..n]);
        let zeta = DVector::from_column_slice(&all[n..]);
        Ok(Response {
            q: all[..n].to_vec(),
            qdd: all[..n].iter().map(|c| -c * omega * omega).collect(),
            z: all[n..].to_vec(),
            deflection: self.deflection.apply(omega, &x, &zeta, &uv),
            rate: self.rate.apply(omega, &x, &zeta, &uv),
            force: self.force.apply(omega, &x, &zeta, &uv),
        })
    }
}
