//! Stationary response to an ISO 8608 random road in the frequency domain, and the
//! transmissibility for in-phase, anti-phase (roll) and single-tyre road inputs.
//!
//! # Model of the road
//! Two wheel tracks, left (tyres with y ≥ 0) and right (y < 0), independent stationary
//! processes with the same one-sided displacement PSD `Gd(n) = Gd(n0)(n/n0)^−w` (m³,
//! n in cycles/m, n0 = 0.1, [`road::iso8608`]) on [n_min, n_max], zero outside. At a
//! constant speed v (m/s) a tyre sees its track at the temporal frequency f = v n (Hz)
//! with the one-sided PSD `G(f) = Gd(f/v)/v` (m²/Hz), delayed by `τ_w = offset_w / v`
//! (offset behind the front axle: the wheelbase for a rear tyre).
//!
//! # Output spectra
//! For an output y with transfer H_w(iω) per metre of road under tyre w (the direct
//! complex solve of [`crate::outputs`]: `q̂ = (K − ω²M + iωB)⁻¹ Σ_w (g^k_w + iω g^b_w)
//! e^{−iωτ_w}` per track, then the output's linear map), the tyres on one track are
//! fully correlated (the same profile, delayed), so their contributions add as complex
//! amplitudes, and the two tracks add as powers:
//!
//! ```text
//! S_y(f) = G(f) · Σ_tracks |Σ_{w on track} H_w(i2πf) e^{−i2πf τ_w}|²     (units²/Hz)
//! ```
//!
//! The RMS is `√∫ S_y df` over [v n_min, v n_max], by the trapezoidal rule in ln f on
//! the logarithmic grid (integrand S_y·f; with 2 000 points, Δ ln f = 2.8e-3, far
//! below the relative half-width ζ ≥ 0.05 of any resonance of a road vehicle).
//! Velocities and accelerations are iω and −ω² times the coordinates.

use crate::Linear7Error;
use crate::assemble::{Matrices, N, body_point};
use crate::outputs::Output;
use num_complex::Complex64 as C;
use road::iso8608::{Iso8608Class, N0, RandomIso8608Params};

/// The road's displacement PSD in space: `Gd(n) = gd_n0 · (n/n0)^−waviness` on
/// [n_min, n_max] (cycles/m), n0 = 0.1 cycles/m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoadPsd {
    /// Gd(n0) (m³).
    pub gd_n0: f64,
    /// w (–), 2 in ISO 8608.
    pub waviness: f64,
    /// Lowest spatial frequency (cycles/m).
    pub n_min: f64,
    /// Highest spatial frequency (cycles/m).
    pub n_max: f64,
}

impl RoadPsd {
    /// The class centre with ISO 8608's defaults: w = 2, n in [0.011, 2.83] cycles/m.
    #[must_use]
    pub fn class(class: Iso8608Class) -> RoadPsd {
        RoadPsd {
            gd_n0: class.gd_n0(),
            waviness: 2.0,
            n_min: 0.011,
            n_max: 2.83,
        }
    }

    /// The PSD a generated random road targets (its Gd(n0), w and band).
    #[must_use]
    pub fn of(params: &RandomIso8608Params) -> RoadPsd {
        RoadPsd {
            gd_n0: params.gd_n0,
            waviness: params.waviness,
            n_min: params.n_min,
            n_max: params.n_max,
        }
    }

    /// Gd(n) (m³) at n (cycles/m), zero outside [n_min, n_max].
    #[must_use]
    pub fn gd(&self, n: f64) -> f64 {
        if n < self.n_min || n > self.n_max {
            0.0
        } else {
            self.gd_n0 * (n / N0).powf(-self.waviness)
        }
    }

    fn validate(&self) -> Result<(), Linear7Error> {
        let bad = |field: &'static str, value: f64, reason: &'static str| {
            Err(Linear7Error::BadSpectrum {
                field,
                value,
                reason,
            })
        };
        for (field, value) in [
            ("gd_n0", self.gd_n0),
            ("waviness", self.waviness),
            ("n_min", self.n_min),
            ("n_max", self.n_max),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return bad(field, value, "must be finite and positive");
            }
        }
        if self.n_min >= self.n_max {
            return bad("n_min", self.n_min, "must be below n_max");
        }
        Ok(())
    }
}

/// What a spectral channel measures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Quantity {
    /// The output itself (m, rad, N).
    Value,
    /// Its time derivative (m/s, rad/s).
    Rate,
    /// Its second time derivative (m/s², rad/s²).
    Acceleration,
}

/// One output channel of [`Spectra`].
#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    /// The output.
    pub output: Output,
    /// Value, rate or acceleration of it.
    pub quantity: Quantity,
    /// A name for reports, e.g. `z`, `z''`, `rear_springs[2] force`, `point(5.15, 0.56)`.
    pub name: String,
    /// One-sided PSD at [`Spectra::f`] (unit²/Hz).
    pub psd: Vec<f64>,
    /// RMS (unit): √∫ psd df.
    pub rms: f64,
}

/// Output spectra of the stationary random-road response at one speed.
#[derive(Debug, Clone, PartialEq)]
pub struct Spectra {
    /// Speed (m/s).
    pub speed: f64,
    /// Frequencies (Hz), logarithmic over [v n_min, v n_max].
    pub f: Vec<f64>,
    /// Road height PSD under every tyre, G(f) = Gd(f/v)/v (m²/Hz).
    pub road: Vec<f64>,
    /// Channels: the 7 coordinates, their rates and accelerations; every element's
    /// deflection and force (element order, [`Matrices::elements`]); then the
    /// requested body points (displacement and acceleration).
    pub channels: Vec<Channel>,
}

impl Spectra {
    /// The channel called `name`.
    #[must_use]
    pub fn channel(&self, name: &str) -> Option<&Channel> {
        self.channels.iter().find(|c| c.name == name)
    }
}

/// One linear functional of q̂ (and the tyre's own road term): y = c·q̂ − `[tyre]` h.
struct Lin {
    c: [f64; N],
    /// For a tyre element, its tyre (the −h term of its deflection).
    tyre: Option<usize>,
}

/// A channel's PSD from its functional's: × ω^{2·power} (rates, accelerations) or
/// × |k + iωb|² (an element force from its deflection).
#[derive(Clone, Copy)]
enum Gain {
    Power(i32),
    Force(f64, f64),
}

fn speed_check(speed: f64) -> Result<(), Linear7Error> {
    if !(speed.is_finite() && speed > 0.0) {
        return Err(Linear7Error::BadSpectrum {
            field: "speed",
            value: speed,
            reason: "must be finite and positive (m/s)",
        });
    }
    Ok(())
}

/// Solves `A x = b` in place for the two right-hand sides `b` (the two
/// tracks), by Gaussian elimination with partial pivoting on |re| + |im|;
/// false if a pivot is exactly zero. Hand-written for the fixed 7×7 size:
/// stack arrays, no allocation, no square roots and both right-hand sides in
/// one elimination make the per-frequency solve ≈ 3× fewer instructions than
/// the general [`crate::linalg::Lu`] (callgrind, `road_spectra_2000` bench);
/// pivoting on the 1-norm of an entry instead of its modulus changes the
/// growth bound by at most √2.
fn solve_two(a: &mut [[C; N]; N], b: &mut [[C; N]; 2]) -> bool {
    let l1 = |c: C| c.re.abs() + c.im.abs();
    for k in 0..N {
        let mut p = k;
        let mut best = l1(a[k][k]);
        for (i, row) in a.iter().enumerate().skip(k + 1) {
            let v = l1(row[k]);
            if v > best {
                best = v;
                p = i;
            }
        }
        if best == 0.0 {
            return false;
        }
        if p != k {
            a.swap(k, p);
            for r in b.iter_mut() {
                r.swap(k, p);
            }
        }
        let pivot = a[k];
        let inv = C::new(1.0, 0.0) / pivot[k];
        for i in k + 1..N {
            let l = a[i][k] * inv;
            for j in k + 1..N {
                a[i][j] -= l * pivot[j];
            }
            for r in b.iter_mut() {
                let rk = r[k];
                r[i] -= l * rk;
            }
        }
    }
    for r in b.iter_mut() {
        for i in (0..N).rev() {
            let mut acc = r[i];
            for j in i + 1..N {
                acc -= a[i][j] * r[j];
            }
            r[i] = acc / a[i][i];
        }
    }
    true
}

/// Per tyre: its track (0 left, y ≥ 0; 1 right) and its delay (s) at `speed`.
fn tyre_tracks(tyres: &[road::Tyre], speed: f64) -> Vec<(usize, f64)> {
    tyres
        .iter()
        .map(|t| (usize::from(t.y < 0.0), t.offset / speed))
        .collect()
}

/// Output spectra for `road` at `speed` (m/s) on `n_freq` (≥ 2) logarithmic
/// frequencies, with body points `points` (x, y relative to the sprung CoG, m).
pub fn road_spectra(
    mats: &Matrices,
    tyres: &[road::Tyre],
    road: &RoadPsd,
    speed: f64,
    n_freq: usize,
    points: &[(f64, f64)],
) -> Result<Spectra, Linear7Error> {
    road.validate()?;
    speed_check(speed)?;
    if n_freq < 2 {
        return Err(Linear7Error::BadSpectrum {
            field: "n_freq",
            value: n_freq as f64,
            reason: "at least 2 frequencies",
        });
    }
    let tracks = tyre_tracks(tyres, speed);
    // Functionals (one per coordinate, element, point) and the channels built on them.
    let mut lins: Vec<Lin> = Vec::new();
    let mut chans: Vec<(Output, Quantity, String, usize, Gain)> = Vec::new();
    let suffix = ["", "'", "''"];
    for (j, name) in crate::COORDINATE_NAMES.iter().enumerate() {
        lins.push(Lin {
            c: std::array::from_fn(|i| if i == j { 1.0 } else { 0.0 }),
            tyre: None,
        });
        for (power, quantity) in [
            (0, Quantity::Value),
            (1, Quantity::Rate),
            (2, Quantity::Acceleration),
        ] {
            chans.push((
                Output::Coordinate(j),
                quantity,
                format!("{name}{}", suffix[power]),
                j,
                Gain::Power(power as i32),
            ));
        }
    }
    // Coordinate channels first in order value, rate, acceleration (as documented).
    chans.sort_by_key(|c| match c.1 {
        Quantity::Value => 0,
        Quantity::Rate => 1,
        Quantity::Acceleration => 2,
    });
    for (e, el) in mats.elements.iter().enumerate() {
        let base = lins.len();
        lins.push(Lin {
            c: el.c,
            tyre: el.tyre,
        });
        chans.push((
            Output::Deflection(e),
            Quantity::Value,
            format!("{} deflection", el.name),
            base,
            Gain::Power(0),
        ));
        chans.push((
            Output::Force(e),
            Quantity::Value,
            format!("{} force", el.name),
            base,
            Gain::Force(el.k, el.b),
        ));
    }
    for &(x, y) in points {
        let base = lins.len();
        lins.push(Lin {
            c: body_point(x, y),
            tyre: None,
        });
        for (power, quantity) in [(0, Quantity::Value), (2, Quantity::Acceleration)] {
            chans.push((
                Output::Point { x, y },
                quantity,
                format!("point({x}, {y}){}", suffix[power]),
                base,
                Gain::Power(power as i32),
            ));
        }
    }
    let (f0, f1) = (speed * road.n_min, speed * road.n_max);
    let f: Vec<f64> = (0..n_freq)
        .map(|k| f0 * (f1 / f0).powf(k as f64 / (n_freq - 1) as f64))
        .collect();
    let groad: Vec<f64> = f.iter().map(|&f| road.gd(f / speed) / speed).collect();
    // The functionals' non-zero coefficients (most are a few of the 7).
    let sparse: Vec<Vec<(usize, f64)>> = lins
        .iter()
        .map(|l| {
            l.c.iter()
                .enumerate()
                .filter(|(_, c)| **c != 0.0)
                .map(|(i, c)| (i, *c))
                .collect()
        })
        .collect();
    let mut psd = vec![vec![0.0; n_freq]; chans.len()];
    let mut power = vec![0.0; lins.len()];
    let mut delays = vec![C::new(0.0, 0.0); tracks.len()];
    for (k, &fk) in f.iter().enumerate() {
        let w = std::f64::consts::TAU * fk;
        let s = C::new(0.0, w);
        let mut a = [[C::new(0.0, 0.0); N]; N];
        for (i, row) in a.iter_mut().enumerate() {
            for (j, x) in row.iter_mut().enumerate() {
                *x = C::new(mats.k[i][j] - w * w * mats.m[i][j], w * mats.b[i][j]);
            }
        }
        // Per track: q̂ for the track's tyres with their delays.
        let mut qs = [[C::new(0.0, 0.0); N]; 2];
        for (tw, &(track, tau)) in tracks.iter().enumerate() {
            let e = C::from_polar(1.0, -w * tau);
            delays[tw] = e;
            for i in 0..N {
                qs[track][i] += (mats.gk[tw][i] + s * mats.gb[tw][i]) * e;
            }
        }
        if !solve_two(&mut a, &mut qs) {
            return Err(Linear7Error::Singular {
                stage: "road spectra",
            });
        }
        for (b, (lin, nz)) in lins.iter().zip(&sparse).enumerate() {
            let mut acc = 0.0;
            for (track, q) in qs.iter().enumerate() {
                let mut y = C::new(0.0, 0.0);
                for &(i, c) in nz {
                    y += q[i] * c;
                }
                if let Some(tw) = lin.tyre
                    && tracks[tw].0 == track
                {
                    y -= delays[tw];
                }
                acc += y.norm_sqr();
            }
            power[b] = groad[k] * acc;
        }
        for (ch, c) in chans.iter().enumerate() {
            let g = match c.4 {
                Gain::Power(p) => (w * w).powi(p),
                Gain::Force(kk, bb) => kk * kk + w * w * bb * bb,
            };
            psd[ch][k] = power[c.3] * g;
        }
    }
    // Trapezoidal weights in ln f (uniform steps on the logarithmic grid).
    let dl = (f1 / f0).ln() / (n_freq - 1) as f64;
    let weight: Vec<f64> = (0..n_freq)
        .map(|k| {
            let end = if k == 0 || k == n_freq - 1 { 0.5 } else { 1.0 };
            end * dl * f[k]
        })
        .collect();
    let channels = chans
        .into_iter()
        .zip(psd)
        .map(|((output, quantity, name, _, _), p)| {
            let rms = p
                .iter()
                .zip(&weight)
                .map(|(p, w)| p * w)
                .sum::<f64>()
                .sqrt();
            Channel {
                output,
                quantity,
                name,
                psd: p,
                rms,
            }
        })
        .collect();
    Ok(Spectra {
        speed,
        f,
        road: groad,
        channels,
    })
}

/// A harmonic road input for [`transmissibility`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RoadInput {
    /// Both tracks h = e^{iωt}, each tyre delayed by its offset/v.
    InPhase,
    /// Left track +e^{iωt}, right −e^{iωt} (roll), delayed likewise.
    AntiPhase,
    /// Tyre w alone (model order), h_w = e^{iω(t − τ_w)}.
    Tyre(usize),
}

/// Transmissibility H(i2πf) of `output` per metre of road height (rad/m, m/m, N/m) for
/// `input` at `speed` (m/s) and frequency `f_hz` (Hz): the complex amplitude of the
/// output for the road input of unit amplitude, every tyre delayed by offset/v.
pub fn transmissibility(
    mats: &Matrices,
    tyres: &[road::Tyre],
    output: Output,
    input: RoadInput,
    speed: f64,
    f_hz: f64,
) -> Result<C, Linear7Error> {
    speed_check(speed)?;
    if !f_hz.is_finite() {
        return Err(Linear7Error::BadSpectrum {
            field: "f_hz",
            value: f_hz,
            reason: "must be finite",
        });
    }
    let w = std::f64::consts::TAU * f_hz;
    let mut acc = C::new(0.0, 0.0);
    if let RoadInput::Tyre(t) = input
        && t >= tyres.len()
    {
        return Err(Linear7Error::OutOfRange {
            what: "tyre",
            index: t,
            len: tyres.len(),
        });
    }
    for (tw, &(track, tau)) in tyre_tracks(tyres, speed).iter().enumerate() {
        let sign = match input {
            RoadInput::InPhase => 1.0,
            RoadInput::AntiPhase => {
                if track == 0 {
                    1.0
                } else {
                    -1.0
                }
            }
            RoadInput::Tyre(t) => {
                if t == tw {
                    1.0
                } else {
                    0.0
                }
            }
        };
        if sign != 0.0 {
            let h = crate::outputs::frequency_response(mats, output, tw, w)?;
            acc += sign * h * C::from_polar(1.0, -w * tau);
        }
    }
    Ok(acc)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_size_solve_matches_the_general_lu() {
        // Independent reference: the general LU (modulus pivoting, separate
        // solves) on the reference vehicle's dynamic stiffness at several
        // frequencies, right-hand sides of unit-order entries. Both are
        // backward stable; with condition numbers up to ≈ 1e6 here the two
        // solutions agree to ≈ 1e-10 relative; bound 1e-9.
        let m = crate::Model::new(&crate::samples::reference()).expect("model");
        let mats = &m.matrices;
        for f in [0.05, 1.0, 3.3, 8.4, 40.0] {
            let w = std::f64::consts::TAU * f;
            let mut a = [[C::new(0.0, 0.0); N]; N];
            let mut flat = Vec::with_capacity(N * N);
            for i in 0..N {
                for j in 0..N {
                    a[i][j] = C::new(mats.k[i][j] - w * w * mats.m[i][j], w * mats.b[i][j]);
                    flat.push(a[i][j]);
                }
            }
            let mut b = [[C::new(0.0, 0.0); N]; 2];
            for i in 0..N {
                b[0][i] = C::new(1.0 + i as f64, -0.5);
                b[1][i] = C::new(0.3, (i as f64).sin());
            }
            let lu = crate::linalg::Lu::new(flat, N);
            let mut reference = b;
            for r in &mut reference {
                lu.solve(r);
            }
            assert!(solve_two(&mut a, &mut b));
            for (x, y) in b.iter().zip(&reference) {
                let scale = y.iter().map(|c| c.norm()).fold(0.0, f64::max);
                for (p, q) in x.iter().zip(y) {
                    assert!((p - q).norm() <= 1e-9 * scale, "{f} Hz: {p} against {q}");
                }
            }
        }
    }
}
