//! [`Model`]: assembly and the whole route of the paper, done once; then responses.

use crate::Linear7Error;
use crate::assemble::{self, COORDINATE_NAMES, Matrices, N};
use crate::convolution::{self, Kernel, Response, Route};
use crate::determinant::{self, Determinants, SMatrix};
use crate::modes::{self, Mode};
use crate::outputs::{self, Output};
use crate::params::Params;
use crate::residues::{self, Residues};
use crate::roots::{self, Quadratic};
use num_complex::Complex64 as C;
use road::Passage;

/// Numerical health of the setup (all relative, dimensionless).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Diagnostics {
    /// ρ = (det K/det M)^(1/14) (rad/s), the scale of σ = s/ρ.
    pub rho: f64,
    /// Interpolation residual of D̃ and adj S̃ (coefficients that must vanish).
    pub interpolation_residual: f64,
    /// max |coefficient of D̂(σ) − ∏(σ − σ_k)| over the faer eigenvalues σ_k = λ_k/ρ,
    /// relative to the largest coefficient: D(s) against the characteristic polynomial
    /// of the 14×14 state matrix.
    pub charpoly_difference: f64,
    /// Largest remainder of the divisions of eq. (11).
    pub division_remainder: f64,
    /// 1-norm condition number of the matrix of eq. (13) in σ.
    pub residue_condition: f64,
    /// Largest difference of the residues between the analytic solution of (13) and the
    /// modal route (see [`residues::difference`]).
    pub routes_difference: f64,
    /// The same for the one-LU monomial solution of (13) against the modal route: limited
    /// by the conditioning of (13) (`residue_condition`).
    pub coefficient_route_difference: f64,
    /// How far the residue matrices are from rank one.
    pub rank1_residual: f64,
    /// Smallest relative separation of two roots ([`roots::min_separation`]). Below
    /// [`roots::MODAL_SWITCH`] the residues (all three sets) are the modal route's, and
    /// the route differences are 0 by construction.
    pub root_separation: f64,
}

/// The 7-DOF model with everything the paper's route computes, ready for responses.
#[derive(Debug, Clone)]
pub struct Model {
    /// The parameters it was built from.
    pub params: Params,
    /// M, B, K and the excitation maps.
    pub matrices: Matrices,
    /// S(s) of eq. (2).
    pub s: SMatrix,
    /// D̃(σ) and all adjugate polynomials.
    pub determinants: Determinants,
    /// Quadratic factors of D(s), sorted by undamped frequency.
    pub quadratics: Vec<Quadratic>,
    /// K_ji,r, L_ji,r from the analytic solution of (13) (used for the response).
    pub residues: Residues,
    /// The same from the one-LU monomial solution of (13) (paper's literal route).
    pub coefficient_residues: Residues,
    /// The same from the modal route (cross-check).
    pub modal_residues: Residues,
    /// Channels of the convolution (19).
    pub kernel: Kernel,
    /// Health figures.
    pub diagnostics: Diagnostics,
    modes: Vec<Mode>,
}

/// LDLᵀ of the symmetric positive semi-definite K without pivoting: a pivot below 1e-11
/// of its original diagonal means K is singular to working precision.
fn check_stiffness(k: &assemble::Mat7) -> Result<(), Linear7Error> {
    let mut a = *k;
    for p in 0..N {
        let d = a[p][p];
        let orig = k[p][p];
        let rel = if orig > 0.0 { d / orig } else { 0.0 };
        if rel.is_nan() || rel <= 1e-11 {
            return Err(Linear7Error::SingularStiffness {
                coordinate: COORDINATE_NAMES[p],
                pivot: rel,
            });
        }
        for i in p + 1..N {
            let l = a[i][p] / d;
            for j in p + 1..N {
                a[i][j] -= l * a[p][j];
            }
        }
    }
    Ok(())
}

impl Model {
    /// Validates the parameters, assembles M, B, K and runs the paper's route:
    /// S(s), D(s) and cofactors, roots and quadratic factors, t coefficients and the
    /// K/L residues, the modal cross-check, and the convolution channels.
    pub fn new(params: &Params) -> Result<Model, Linear7Error> {
        params.validate()?;
        let matrices = assemble::assemble(params);
        check_stiffness(&matrices.k)?;
        let s = SMatrix::new(&matrices);
        let rho = determinant::geometric_mean_scale(&matrices).ok_or(
            Linear7Error::SingularStiffness {
                coordinate: "all",
                pivot: 0.0,
            },
        )?;
        let (vals, vecs) = roots::eigen(&matrices)?;
        let (quadratics, index) = roots::quadratic_factors(&s, rho, &vals)?;
        let determinants = Determinants::new(&s, rho);
        let (root_separation, _, _) = roots::min_separation(&quadratics);
        let modal_residues = residues::modal_route(&matrices, &quadratics, &vals, &vecs, &index)?;
        // Repeated or nearly repeated roots: the paper's formulas divide by the root
        // separation (round-off ε/separation; a singular (13) when exact), the modal
        // route does not. Then the modal residues serve for everything.
        let (coefficient_residues, residues) = if root_separation < roots::MODAL_SWITCH {
            (modal_residues.clone(), modal_residues.clone())
        } else {
            // A_14 = det(δ) = 1 − δ12·δ21 = 1 − Dxy²/(Ix·Iy) exactly (the interpolated
            // leading coefficient carries the interpolation error).
            let lead = 1.0 - s.delta[0][1] * s.delta[1][0];
            (
                residues::paper_route(&determinants, &quadratics)?,
                residues::analytic_route(&s, rho, lead, &quadratics),
            )
        };
        let routes_difference =
            residues::difference(&residues, &modal_residues, &quadratics, &matrices);
        let coefficient_route_difference = residues::difference(
            &coefficient_residues,
            &modal_residues,
            &quadratics,
            &matrices,
        );

        // Convolution channels from the paper's residues.
        let mut lambda = Vec::new();
        let mut weight = Vec::new();
        let mut res = Vec::new();
        let mut owner = Vec::new();
        for (r, q) in quadratics.iter().enumerate() {
            let roots_used: &[usize] = if q.overdamped() { &[0, 1] } else { &[0] };
            for &root in roots_used {
                lambda.push(q.roots[root]);
                weight.push(if q.overdamped() { 1.0 } else { 2.0 });
                owner.push(r);
                let mut m = vec![C::new(0.0, 0.0); N * N];
                for j in 0..N {
                    for i in 0..N {
                        m[j * N + i] =
                            residues.residue(&quadratics, j, i, r, root) / matrices.m[i][i];
                    }
                }
                res.push(m);
            }
        }
        let kernel = Kernel::new(lambda, weight, &res, &matrices.gk, &matrices.gb)?;
        let mut shapes = vec![[C::new(0.0, 0.0); N]; quadratics.len()];
        for (c, &r) in owner.iter().enumerate().rev() {
            // For an overdamped pair keep the first (slower) root's shape.
            shapes[r] = kernel.phi[c];
        }
        let modes = modes::report(&quadratics, &shapes);

        // D̂ against the characteristic polynomial from the raw eigenvalues.
        let mut cp = vec![C::new(1.0, 0.0)];
        for &l in &vals {
            let sig = l / rho;
            let mut next = vec![C::new(0.0, 0.0); cp.len() + 1];
            for (k, &c) in cp.iter().enumerate() {
                next[k + 1] += c;
                next[k] -= c * sig;
            }
            cp = next;
        }
        let lead = determinants.d[14];
        let dscale = determinants
            .d
            .iter()
            .map(|v| (v / lead).abs())
            .fold(0.0, f64::max);
        let charpoly_difference = determinants
            .d
            .iter()
            .zip(&cp)
            .map(|(d, c)| (d / lead - c).norm() / dscale)
            .fold(0.0, f64::max);

        let diagnostics = Diagnostics {
            rho,
            interpolation_residual: determinants.interpolation_residual,
            charpoly_difference,
            division_remainder: coefficient_residues.division_remainder,
            residue_condition: coefficient_residues.condition,
            coefficient_route_difference,
            routes_difference,
            rank1_residual: kernel.rank1_residual,
            root_separation,
        };
        Ok(Model {
            params: params.clone(),
            matrices,
            s,
            determinants,
            quadratics,
            residues,
            coefficient_residues,
            modal_residues,
            kernel,
            diagnostics,
            modes,
        })
    }

    /// The modal report, one entry per quadratic factor, by increasing undamped frequency.
    #[must_use]
    pub fn modes(&self) -> &[Mode] {
        &self.modes
    }

    /// q, q̇, q̈ at the sample times (s, finite, ≥ 0, non-decreasing), from rest at t = 0.
    /// The passage's tyres must be the model's ([`Params::tyres`]), in the same order.
    /// `times`: a slice or a [`road::Times`] grid (a uniform grid is never held).
    pub fn response<'t>(
        &self,
        passage: &Passage,
        times: impl Into<road::Times<'t>>,
    ) -> Result<Response, Linear7Error> {
        convolution::response(&self.kernel, passage, times, true)
    }

    /// q only (`qd`, `qdd` left empty): the fastest path.
    pub fn displacements<'t>(
        &self,
        passage: &Passage,
        times: impl Into<road::Times<'t>>,
    ) -> Result<Response, Linear7Error> {
        convolution::response(&self.kernel, passage, times, false)
    }

    /// As [`Self::response`] (`derivatives` true) or [`Self::displacements`] (false),
    /// handed to `sink` in blocks of at most `chunk` samples instead of collected,
    /// so that memory does not grow with the number of times
    /// ([`convolution::response_blocks`]: same values, bit for bit).
    ///
    /// # Errors
    /// As [`Self::response`].
    pub fn response_blocks<'t>(
        &self,
        passage: &Passage,
        times: impl Into<road::Times<'t>>,
        derivatives: bool,
        chunk: usize,
        sink: &mut dyn FnMut(usize, &Response) -> std::ops::ControlFlow<()>,
    ) -> Result<(), Linear7Error> {
        convolution::response_blocks(&self.kernel, passage, times, derivatives, chunk, sink)
    }

    /// As [`Self::response`] (`derivatives` true) or [`Self::displacements`] (false),
    /// written into `out`, whose buffers are reused: a sweep or an optimisation loop
    /// that keeps one [`Response`] allocates nothing once it is large enough.
    /// On error `out` is left unchanged.
    pub fn response_into<'t>(
        &self,
        passage: &Passage,
        times: impl Into<road::Times<'t>>,
        derivatives: bool,
        out: &mut Response,
    ) -> Result<(), Linear7Error> {
        convolution::response_into(&self.kernel, passage, times, derivatives, out)
    }

    /// As [`Self::response_into`] with the route over the road's support chosen
    /// explicitly ([`Route::Auto`] is what the other methods use).
    pub fn response_route<'t>(
        &self,
        passage: &Passage,
        times: impl Into<road::Times<'t>>,
        derivatives: bool,
        route: Route,
        out: &mut Response,
    ) -> Result<(), Linear7Error> {
        convolution::response_into_route(&self.kernel, passage, times, derivatives, route, out)
    }

    /// Time history of a derived output over a response.
    pub fn output(&self, resp: &Response, output: Output) -> Result<Vec<f64>, Linear7Error> {
        outputs::time_history(&self.matrices, resp, output)
    }

    /// H(iω) of `output` per metre of road height under tyre `tyre` (ω in rad/s).
    pub fn frequency_response(
        &self,
        output: Output,
        tyre: usize,
        omega: f64,
    ) -> Result<C, Linear7Error> {
        outputs::frequency_response(&self.matrices, output, tyre, omega)
    }

    /// Stationary response to the random road `road` (both wheel tracks independent,
    /// same PSD, rear tyres delayed by their wheelbase/v) at `speed` (m/s): one-sided
    /// PSDs (per Hz) on `n_freq` logarithmic frequencies over [v·n_min, v·n_max] and
    /// RMS values of every coordinate (and rate, acceleration), every element's
    /// deflection and force, and the body `points` (x, y rel. sprung CoG, m); see
    /// [`crate::spectral`].
    pub fn road_spectra(
        &self,
        road: &crate::spectral::RoadPsd,
        speed: f64,
        n_freq: usize,
        points: &[(f64, f64)],
    ) -> Result<crate::spectral::Spectra, Linear7Error> {
        crate::spectral::road_spectra(&self.matrices, &self.tyres(), road, speed, n_freq, points)
    }

    /// Transmissibility of `output` per metre of road for a harmonic road `input` at
    /// `f_hz` (Hz), every tyre delayed by its offset/`speed` (m/s).
    pub fn transmissibility(
        &self,
        output: Output,
        input: crate::spectral::RoadInput,
        speed: f64,
        f_hz: f64,
    ) -> Result<C, Linear7Error> {
        crate::spectral::transmissibility(&self.matrices, &self.tyres(), output, input, speed, f_hz)
    }

    /// Index of the element called `name` (e.g. `"rear_springs[2]"`, `"front_tyres[0]"`).
    #[must_use]
    pub fn element_index(&self, name: &str) -> Option<usize> {
        self.matrices.elements.iter().position(|e| e.name == name)
    }

    /// The tyres for `road::Passage::new` (see [`Params::tyres`]).
    #[must_use]
    pub fn tyres(&self) -> Vec<road::Tyre> {
        self.params.tyres()
    }
}
