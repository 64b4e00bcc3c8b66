//! Derived outputs: coordinates, body points, element deflections and forces, in the time
//! domain (from a [`Response`]) and in the frequency domain (H(iω) per tyre input).
//!
//! * Body point (x, y) relative to the sprung CoG: `w = z − x·θ + y·φ` (m, + up).
//! * Element deflection Δ (m, + extension): `c·q` for a spring or damper (body point minus
//!   axle point), `a·q − h` for a tyre (axle point minus road).
//! * Element force (N, + tension): `k Δ + b Δ̇`, the dynamic part added to the static preload.
//!
//! Frequency response: for a unit harmonic road height `h_w = e^{iωt}` under tyre w alone,
//! `q̂ = (K − ω²M + iωB)⁻¹ (g^k_w + iω g^b_w)` by a direct complex solve (independent of
//! the partial fractions), then the same linear maps.

use crate::Linear7Error;
use crate::assemble::{Element, ElementKind, Matrices, N, body_point};
use crate::convolution::Response;
use crate::linalg::Lu;
use num_complex::Complex64 as C;

/// What to observe.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Output {
    /// Generalized coordinate j of [φ, θ, z, z1, z2, z3, φ3] (rad or m).
    Coordinate(usize),
    /// Vertical displacement (m) of the sprung-body point (x, y) relative to its CoG (m).
    Point {
        /// x relative to the sprung CoG (m, + forward).
        x: f64,
        /// y relative to the sprung CoG (m, + left).
        y: f64,
    },
    /// Deflection (m, + extension) of element e (index into [`Matrices::elements`]).
    Deflection(usize),
    /// Force (N, + tension) of element e.
    Force(usize),
}

impl Output {
    fn name(&self) -> String {
        format!("{self:?}")
    }
}

fn element(mats: &Matrices, e: usize) -> Result<&Element, Linear7Error> {
    mats.elements.get(e).ok_or(Linear7Error::OutOfRange {
        what: "element",
        index: e,
        len: mats.elements.len(),
    })
}

fn dot(c: &[f64; N], q: &[f64; N]) -> f64 {
    c.iter().zip(q).map(|(a, b)| a * b).sum()
}

/// The time history of `output` over a response.
pub fn time_history(
    mats: &Matrices,
    resp: &Response,
    output: Output,
) -> Result<Vec<f64>, Linear7Error> {
    match output {
        Output::Coordinate(j) => {
            if j >= N {
                return Err(Linear7Error::OutOfRange {
                    what: "coordinate",
                    index: j,
                    len: N,
                });
            }
            Ok(resp.q.iter().map(|q| q[j]).collect())
        }
        Output::Point { x, y } => {
            let c = body_point(x, y);
            Ok(resp.q.iter().map(|q| dot(&c, q)).collect())
        }
        Output::Deflection(e) => {
            let el = element(mats, e)?;
            Ok(resp
                .q
                .iter()
                .enumerate()
                .map(|(n, q)| dot(&el.c, q) - el.tyre.map_or(0.0, |w| resp.road(w, n).0))
                .collect())
        }
        Output::Force(e) => {
            let el = element(mats, e)?;
            if el.b != 0.0 && resp.qd.len() != resp.q.len() {
                return Err(Linear7Error::NeedsVelocities {
                    output: output.name(),
                });
            }
            Ok((0..resp.q.len())
                .map(|n| {
                    let road = el.tyre.map_or((0.0, 0.0), |w| resp.road(w, n));
                    let d = dot(&el.c, &resp.q[n]) - road.0;
                    let dd = if el.b != 0.0 {
                        dot(&el.c, &resp.qd[n]) - road.1
                    } else {
                        0.0
                    };
                    el.k * d + el.b * dd
                })
                .collect())
        }
    }
}

/// q̂(iω) for a unit road height under tyre `tyre` (m or rad per m).
pub fn coordinates_at(mats: &Matrices, tyre: usize, omega: f64) -> Result<[C; N], Linear7Error> {
    if tyre >= mats.gk.len() {
        return Err(Linear7Error::OutOfRange {
            what: "tyre",
            index: tyre,
            len: mats.gk.len(),
        });
    }
    let s = C::new(0.0, omega);
    let mut a = Vec::with_capacity(N * N);
    for i in 0..N {
        for j in 0..N {
            a.push(mats.m[i][j] * s * s + mats.b[i][j] * s + mats.k[i][j]);
        }
    }
    let lu = Lu::new(a, N);
    if lu.pivot_ratio == 0.0 {
        return Err(Linear7Error::Singular {
            stage: "frequency response",
        });
    }
    let mut rhs: Vec<C> = (0..N)
        .map(|i| mats.gk[tyre][i] + s * mats.gb[tyre][i])
        .collect();
    lu.solve(&mut rhs);
    Ok(std::array::from_fn(|i| rhs[i]))
}

/// H(iω) of `output` per metre of road height under `tyre`, ω in rad/s.
pub fn frequency_response(
    mats: &Matrices,
    output: Output,
    tyre: usize,
    omega: f64,
) -> Result<C, Linear7Error> {
    let q = coordinates_at(mats, tyre, omega)?;
    let s = C::new(0.0, omega);
    let lin = |c: &[f64; N]| -> C { c.iter().zip(&q).map(|(a, b)| a * b).sum() };
    Ok(match output {
        Output::Coordinate(j) => {
            if j >= N {
                return Err(Linear7Error::OutOfRange {
                    what: "coordinate",
                    index: j,
                    len: N,
                });
            }
            q[j]
        }
        Output::Point { x, y } => lin(&body_point(x, y)),
        Output::Deflection(e) | Output::Force(e) => {
            let el = element(mats, e)?;
            let road = if el.tyre == Some(tyre) { 1.0 } else { 0.0 };
            let d = lin(&el.c) - road;
            if matches!(output, Output::Force(_)) {
                (el.k + el.b * s) * d
            } else {
                d
            }
        }
    })
}

/// The element list's kind and name, for reports.
#[must_use]
pub fn element_names(mats: &Matrices) -> Vec<(ElementKind, String)> {
    mats.elements
        .iter()
        .map(|e| (e.kind, e.name.clone()))
        .collect()
}
