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
//! M, B, K are [`linearize`]'s (the same matrices the modes come from); the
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
//! **Piecewise-linear laws** (damper tables with a node at zero rate, stops
//! at their contact point) linearise by the central difference that straddles
//! the kink: the *mean* of the two one-sided slopes (for a damper table with
//! a node at v = 0, (c_rebound + c_compression)/2). Smooth laws (pchip
//! tables, polynomial tyres) linearise to their tangent, with differencing
//! error O(h²). The step is the one [`linearize`] uses, so M, B, K and the
//! input and output rows are consistent. A tyre is in contact if it is loaded
//! at q (the linearisation does not represent lift-off).

use nalgebra::{Complex, DMatrix, DVector};

use crate::error::{MbsError, Result};
use crate::model::Model;
use crate::road_input::RoadInput;
use crate::solve::linearisation::{Linearization, linearize};
use crate::solve::statics::fd_step;
use crate::solve::system::{ContactMode, Evaluation, System};

/// Step (m for h, m/s for ḣ and q̇) of the central differences in the road
/// and the rates: small against any deflection at rest, so the tyres and the
/// stops stay on the side of their kink the equilibrium has.
const RATE_STEP: f64 = 1e-6;

/// Linear rows of one output quantity (over all element channels):
/// `y ≈ q·δq + qd·δq̇ + h·h + hd·ḣ`.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputRows {
    /// ∂y/∂q (channels × coordinates).
    pub q: DMatrix<f64>,
    /// ∂y/∂q̇ (channels × coordinates).
    pub qd: DMatrix<f64>,
    /// ∂y/∂h (channels × road tyres).
    pub h: DMatrix<f64>,
    /// ∂y/∂ḣ (channels × road tyres).
    pub hd: DMatrix<f64>,
}

impl OutputRows {
    fn zeros(nc: usize, n: usize, m: usize) -> OutputRows {
        OutputRows {
            q: DMatrix::zeros(nc, n),
            qd: DMatrix::zeros(nc, n),
            h: DMatrix::zeros(nc, m),
            hd: DMatrix::zeros(nc, m),
        }
    }

    /// Complex amplitudes of the outputs for state amplitude `x` and road `u` at ω.
    fn apply(
        &self,
        omega: f64,
        x: &DVector<Complex<f64>>,
        u: &DVector<Complex<f64>>,
    ) -> Vec<Complex<f64>> {
        let iw = Complex::new(0.0, omega);
        let cx = self.q.map(|v| Complex::new(v, 0.0)) + self.qd.map(|v| iw * v);
        let du = self.h.map(|v| Complex::new(v, 0.0)) + self.hd.map(|v| iw * v);
        (cx * x + du * u).iter().copied().collect()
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

/// Forces and outputs of `sys` at (q, q̇) with its road: (Q, [deflection, rate, force] per channel).
fn probe(
    sys: &mut System,
    q: &[f64],
    qd: &[f64],
    gf: &mut [f64],
    out: &mut [[f64; 3]],
) -> Result<()> {
    sys.generalized_forces_with(0.0, q, qd, gf, PROBE)?;
    for (o, c) in out.iter_mut().zip(sys.outputs()) {
        *o = [c.deflection, c.rate, c.force];
    }
    Ok(())
}

/// Linearises `sys`'s model about (q, q̇ = 0) with its road input and outputs
/// (see the module docs). `sys` supplies the model; its own road and
/// contact state are not used.
///
/// # Errors
/// [`MbsError::Dimension`] for a q of the wrong length; force-element errors.
pub fn linearize_road(sys: &mut System, q: &[f64]) -> Result<RoadLinearization> {
    if sys.model().n_states() > 0 {
        // The harmonic response below is second order in q alone.
        return Err(crate::error::invalid(
            "linearize_road",
            "the model has element states (Maxwell dampers), which the road linearisation does not handle yet; use mbs::linearize_states",
        ));
    }
    let lin = linearize(sys, q)?;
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
        OutputRows::zeros(nc, n, m),
        OutputRows::zeros(nc, n, m),
        OutputRows::zeros(nc, n, m),
    ];
    let zero = vec![0.0; n];
    let mut gp = vec![0.0; n];
    let mut gm = vec![0.0; n];
    let mut op = vec![[0.0; 3]; nc];
    let mut om = vec![[0.0; 3]; nc];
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
    // Outputs in q and q̇ (flat road: the probe road with no active slot).
    let mut qt = q.to_vec();
    let mut v = zero.clone();
    for j in 0..n {
        let h = fd_step(q[j]);
        qt[j] = q[j] + h;
        probe(&mut probe_sys, &qt, &zero, &mut gp, &mut op)?;
        qt[j] = q[j] - h;
        probe(&mut probe_sys, &qt, &zero, &mut gm, &mut om)?;
        qt[j] = q[j];
        store(&mut rows, |r| &mut r.q, j, &op, &om, h);
        v[j] = RATE_STEP;
        probe(&mut probe_sys, q, &v, &mut gp, &mut op)?;
        v[j] = -RATE_STEP;
        probe(&mut probe_sys, q, &v, &mut gm, &mut om)?;
        v[j] = 0.0;
        store(&mut rows, |r| &mut r.qd, j, &op, &om, RATE_STEP);
    }
    // Road inputs: height and rate under one road tyre at a time.
    let mut kr = DMatrix::zeros(n, m);
    let mut br = DMatrix::zeros(n, m);
    for s in 0..m {
        for (rate, mat) in [(false, &mut kr), (true, &mut br)] {
            let set = |sign: f64, sys: &mut System, gf: &mut [f64], out: &mut [[f64; 3]]| {
                let road = ProbeRoad {
                    names: names.clone(),
                    slot: s,
                    h: if rate { 0.0 } else { sign * RATE_STEP },
                    hd: if rate { sign * RATE_STEP } else { 0.0 },
                };
                *sys = System::shared(model.clone(), Box::new(road))?;
                probe(sys, q, &zero, gf, out)
            };
            set(1.0, &mut probe_sys, &mut gp, &mut op)?;
            set(-1.0, &mut probe_sys, &mut gm, &mut om)?;
            for i in 0..n {
                mat[(i, s)] = (gp[i] - gm[i]) / (2.0 * RATE_STEP);
            }
            let pick: fn(&mut OutputRows) -> &mut DMatrix<f64> =
                if rate { |r| &mut r.hd } else { |r| &mut r.h };
            store(&mut rows, pick, s, &op, &om, RATE_STEP);
        }
    }
    let [deflection, rate, force] = rows;
    Ok(RoadLinearization {
        lin,
        road_tyres: names,
        kr,
        br,
        deflection,
        rate,
        force,
    })
}

impl RoadLinearization {
    /// Dynamic stiffness `Z(s) = K + s B + s² M` at complex frequency s (1/s).
    pub fn dynamic_stiffness(&self, s: Complex<f64>) -> DMatrix<Complex<f64>> {
        let l = &self.lin;
        DMatrix::from_fn(l.m.nrows(), l.m.ncols(), |i, j| {
            Complex::new(l.k[(i, j)], 0.0) + s * l.b[(i, j)] + s * s * l.m[(i, j)]
        })
    }

    /// Harmonic response at angular frequency `omega` (rad/s, ≥ 0) to the road
    /// `h = Re(u e^{iωt})`, `u[k]` the complex amplitude (m) under road tyre k
    /// ([`Self::road_tyres`]).
    ///
    /// # Errors
    /// [`MbsError::Dimension`] for a `u` of the wrong length;
    /// [`MbsError::SingularLinearization`] when Z(ω) is singular (ω at an undamped
    /// natural frequency, or 0 with a free coordinate such as a wheel spin).
    pub fn response(&self, omega: f64, u: &[Complex<f64>]) -> Result<Response> {
        let m = self.road_tyres.len();
        if u.len() != m {
            return Err(MbsError::Dimension {
                what: "road input amplitudes".into(),
                expected: m,
                got: u.len(),
            });
        }
        let iw = Complex::new(0.0, omega);
        let uv = DVector::from_column_slice(u);
        let rhs = (self.kr.map(|v| Complex::new(v, 0.0)) + self.br.map(|v| iw * v)) * &uv;
        let z = self.dynamic_stiffness(iw);
        let x = z
            .lu()
            .solve(&rhs)
            .filter(|x| x.iter().all(|c| c.re.is_finite() && c.im.is_finite()))
            .ok_or(MbsError::SingularLinearization { omega })?;
        Ok(Response {
            q: x.iter().copied().collect(),
            qdd: x.iter().map(|c| -c * omega * omega).collect(),
            deflection: self.deflection.apply(omega, &x, &uv),
            rate: self.rate.apply(omega, &x, &uv),
            force: self.force.apply(omega, &x, &uv),
        })
    }
}
