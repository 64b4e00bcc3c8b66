//! The 29-body model linearised about its static equilibrium, in the
//! frequency domain: the transmissibility H(iω) of every output channel per
//! metre of road height.
//!
//! [`Trolleybus::linearise`] takes `mbs`'s linearisation with the road input
//! ([`mbs::linearize_road`]: M, B, K and the road-input matrices K_r, B_r at
//! static equilibrium, every tyre in contact) over all coordinates, the free
//! wheel spins included (Z(ω) is regular for ω > 0; [`Trolleybus::modes`]
//! holds the spins, which adds the wheels' spin inertia to the axles' pitch
//! and moves some responses by up to ≈ 5 % at 8 Hz, see the tests). For a
//! harmonic road of unit amplitude, each tyre delayed by its offset behind the
//! front axle over the speed ([`FrfInput`]), it solves
//! `(K − ω²M + iωB) x = (K_r + iωB_r) u` and maps x to the channels:
//!
//! * `<point>_az` ((m/s²)/m): `−ω² G x` with G the point's vertical
//!   acceleration per unit q̈ at rest (exact rigid-body kinematics, the rows
//!   `simulate_channels` uses; the velocity-product terms are of second order);
//! * `body_roll_acc`, `body_pitch_acc` ((rad/s²)/m): −ω² x of the car body's
//!   rotations;
//! * tyre, spring, damper and stop channels: the linearised element outputs
//!   with the signs of [`Trolleybus::simulate_channels`] (dynamic parts only:
//!   a static load has no harmonic amplitude). `tyre_<n>_contact` is not a
//!   linear quantity and is left out.
//!
//! **Linearisation of the laws** (see [`mbs::solve::frequency`]): smooth laws
//! (pchip air-spring tables, polynomial tyres) to their tangent at
//! equilibrium; the piecewise-linear damper tables, which have a node at zero
//! rate with different rebound and compression slopes, to the **mean** of
//! the two slopes (central difference across the kink: front 12 500 N·s/m,
//! rear 10 000 N·s/m for the reference data). The `LinearDampers` variant
//! uses the data sheet's rule instead ([`crate::elements::DamperLaw::linear_coefficient`]).
//! Phase: output relative to the road under the front axle.

use nalgebra::{Complex, DVector};

use crate::channels::{Channel, PointKinematics, Quantity, select};
use crate::error::TrolleybusError;
use crate::model::Trolleybus;

/// A harmonic road input of unit amplitude (m) for [`Linearised::transmissibility`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrfInput {
    /// Both tracks h = e^{iωt}, each tyre delayed by offset/v.
    InPhase,
    /// Left track (y > 0) +e^{iωt}, right −e^{iωt} (roll), delayed likewise.
    AntiPhase,
    /// Road tyre k alone ([`Linearised::tyres`] order), delayed by its offset/v.
    Tyre(usize),
    /// The left track alone (tyres with y > 0), delayed likewise.
    LeftTrack,
    /// The right track alone (tyres with y ≤ 0), delayed likewise.
    RightTrack,
}

/// Transmissibilities of the selected channels on a frequency grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Frf {
    /// Frequencies (Hz).
    pub f: Vec<f64>,
    /// The channels, in request order (units: the channel's unit per metre).
    pub channels: Vec<Channel>,
    /// `h[c][k]`: complex transmissibility of channel c at `f[k]`.
    pub h: Vec<Vec<Complex<f64>>>,
}

/// The 29-body model linearised about static equilibrium with its road
/// input (see the module docs).
#[derive(Debug, Clone)]
pub struct Linearised {
    lin: mbs::RoadLinearization,
    tyres: Vec<road::Tyre>,
    entries: Vec<(Channel, Quantity)>,
    /// mbs output channel read by each entry (0 where none).
    sources: Vec<usize>,
    /// Per entry: its row of point accelerations per unit q̈.
    points: Vec<Option<DVector<f64>>>,
    /// Coordinates of the car body's roll and pitch.
    roll: Option<usize>,
    pitch: Option<usize>,
}

impl Trolleybus {
    /// Linearises the model about its static equilibrium with the road input
    /// and the output channels (see [`crate::frf`]).
    ///
    /// # Errors
    /// `mbs` linearisation errors; [`TrolleybusError::MissingItem`] if a
    /// channel's element or a tyre is missing from the model.
    pub fn linearise(&self) -> Result<Linearised, TrolleybusError> {
        let model = &self.model;
        let mut sys = mbs::System::flat_shared(model.clone());
        let lin = mbs::linearize_road(&mut sys, &self.equilibrium.q)?;
        let n = model.dof();
        let road_tyres = self.road_tyres();
        let tyres = lin
            .road_tyres
            .iter()
            .map(|n| {
                road_tyres
                    .iter()
                    .find(|t| t.name == *n)
                    .cloned()
                    .ok_or_else(|| TrolleybusError::MissingItem {
                        item: "road tyres".into(),
                        name: n.clone(),
                    })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let entries: Vec<(Channel, Quantity)> = self
            .channel_entries()
            .into_iter()
            .filter(|(_, q)| !matches!(q, Quantity::TyreContact(_) | Quantity::Pose(..)))
            .collect();
        let missing = |name: String| TrolleybusError::MissingItem {
            item: "model outputs".to_string(),
            name,
        };
        let ch = |name: String| model.channel_index(&name).ok_or_else(|| missing(name));
        let l = &self.layout;
        let mut sources = Vec::with_capacity(entries.len());
        for (_, q) in &entries {
            sources.push(l.mbs_element(*q).map(ch).transpose()?.unwrap_or(0));
        }
        // Point accelerations per unit q̈ at rest: a_z = Σ_k G_k q̈_k (linear
        // in q̈ at q̇ = 0, so unit q̈ on one coordinate gives G_k exactly).
        let mut points = Vec::with_capacity(entries.len());
        let zero = vec![0.0; n];
        let mut unit = vec![0.0; n];
        for (_, q) in &entries {
            points.push(match *q {
                Quantity::PointAz(i) => {
                    let p = &l.points[i];
                    let mut kin = PointKinematics::new(self, &[(p.body.as_str(), p.position)])?;
                    let mut g = DVector::zeros(n);
                    let mut a = [0.0];
                    for k in 0..n {
                        unit[k] = 1.0;
                        kin.vertical(model, &self.equilibrium.q, &zero, &unit, &mut a);
                        unit[k] = 0.0;
                        g[k] = a[0];
                    }
                    Some(g)
                }
                _ => None,
            });
        }
        Ok(Linearised {
            roll: model.coordinate_index("car_body", 3),
            pitch: model.coordinate_index("car_body", 4),
            lin,
            tyres,
            entries,
            sources,
            points,
        })
    }
}

impl Linearised {
    /// The road tyres (input order of [`FrfInput::Tyre`]): name, offset
    /// behind the front axle (m), lateral position (m).
    #[must_use]
    pub fn tyres(&self) -> &[road::Tyre] {
        &self.tyres
    }

    /// The channels with a transmissibility (every channel of
    /// [`Trolleybus::channels`] but the contact flags).
    #[must_use]
    pub fn channels(&self) -> Vec<Channel> {
        self.entries.iter().map(|(c, _)| c.clone()).collect()
    }

    /// The linearisation itself (M, B, K, K_r, B_r and the element rows).
    #[must_use]
    pub fn road_linearization(&self) -> &mbs::RoadLinearization {
        &self.lin
    }

    /// Complex road amplitudes per tyre for `input` at `speed` (m/s) and ω (rad/s).
    fn inputs(&self, input: FrfInput, speed: f64, omega: f64) -> Vec<Complex<f64>> {
        self.tyres
            .iter()
            .enumerate()
            .map(|(k, t)| {
                let a = match input {
                    FrfInput::InPhase => 1.0,
                    FrfInput::AntiPhase => {
                        if t.y > 0.0 {
                            1.0
                        } else {
                            -1.0
                        }
                    }
                    FrfInput::Tyre(j) => {
                        if j == k {
                            1.0
                        } else {
                            0.0
                        }
                    }
                    FrfInput::LeftTrack => {
                        if t.y > 0.0 {
                            1.0
                        } else {
                            0.0
                        }
                    }
                    FrfInput::RightTrack => {
                        if t.y > 0.0 {
                            0.0
                        } else {
                            1.0
                        }
                    }
                };
                Complex::from_polar(a, -omega * t.offset / speed)
            })
            .collect()
    }

    /// Transmissibility of the channels `names` (any of [`Self::channels`],
    /// or `all`) per metre of road height for `input` at `speed` (m/s) on the
    /// frequencies `f` (Hz, > 0).
    ///
    /// # Errors
    /// [`TrolleybusError::UnknownChannel`] (listing the valid names);
    /// [`TrolleybusError::OutOfRange`] for a non-positive speed or frequency
    /// or a tyre index out of range; `mbs` errors (a singular Z(ω)).
    pub fn transmissibility(
        &self,
        names: &[&str],
        input: FrfInput,
        speed: f64,
        f: &[f64],
    ) -> Result<Frf, TrolleybusError> {
        let sel = select(self.entries.clone(), names, "linearised 29-body model")?;
        if !(speed.is_finite() && speed > 0.0) {
            return Err(TrolleybusError::OutOfRange {
                field: "speed".into(),
                value: speed,
                reason: "must be finite and positive (m/s)".into(),
            });
        }
        if let FrfInput::Tyre(j) = input
            && j >= self.tyres.len()
        {
            return Err(TrolleybusError::OutOfRange {
                field: "input tyre".into(),
                value: j as f64,
                reason: format!("{} road tyres", self.tyres.len()),
            });
        }
        if let Some(&bad) = f.iter().find(|x| !(x.is_finite() && **x > 0.0)) {
            return Err(TrolleybusError::OutOfRange {
                field: "frequency".into(),
                value: bad,
                reason: "must be finite and positive (Hz)".into(),
            });
        }
        let idx: Vec<usize> = sel
            .iter()
            .map(|(c, _)| {
                self.entries
                    .iter()
                    .position(|(e, _)| e.name == c.name)
                    .unwrap_or(0)
            })
            .collect();
        let mut h = vec![Vec::with_capacity(f.len()); sel.len()];
        for &fk in f {
            let w = std::f64::consts::TAU * fk;
            let u = self.inputs(input, speed, w);
            let r = self.lin.response(w, &u)?;
            let qdd = DVector::from_column_slice(&r.qdd);
            for (col, &e) in h.iter_mut().zip(&idx) {
                col.push(self.value(e, &r, &qdd));
            }
        }
        Ok(Frf {
            f: f.to_vec(),
            channels: sel.into_iter().map(|(c, _)| c).collect(),
            h,
        })
    }

    /// One-sided PSDs (unit²/Hz) of the channels `names` for a stationary
    /// random road whose left and right tracks are independent with the same
    /// height PSD `g[k]` (m²/Hz) at `f[k]` (Hz) under every tyre, each tyre
    /// seeing its track delayed by offset/v: the tyres of one track add as
    /// complex amplitudes, the tracks as powers,
    /// `S_y = g · (|H_left|² + |H_right|²)`.
    ///
    /// # Errors
    /// As [`Self::transmissibility`]; [`TrolleybusError::OutOfRange`] if `g`
    /// and `f` differ in length.
    pub fn road_spectra(
        &self,
        names: &[&str],
        speed: f64,
        f: &[f64],
        g: &[f64],
    ) -> Result<(Vec<Channel>, Vec<Vec<f64>>), TrolleybusError> {
        if g.len() != f.len() {
            return Err(TrolleybusError::OutOfRange {
                field: "road PSD".into(),
                value: g.len() as f64,
                reason: format!("one value per frequency ({})", f.len()),
            });
        }
        let left = self.transmissibility(names, FrfInput::LeftTrack, speed, f)?;
        let right = self.transmissibility(names, FrfInput::RightTrack, speed, f)?;
        let psd = left
            .h
            .iter()
            .zip(&right.h)
            .map(|(l, r)| {
                l.iter()
                    .zip(r)
                    .zip(g)
                    .map(|((l, r), g)| g * (l.norm_sqr() + r.norm_sqr()))
                    .collect()
            })
            .collect();
        Ok((left.channels, psd))
    }

    /// Entry `e`'s complex amplitude in the response `r`.
    fn value(
        &self,
        e: usize,
        r: &mbs::analysis::Response,
        qdd: &DVector<Complex<f64>>,
    ) -> Complex<f64> {
        let src = self.sources[e];
        let at = |v: &[Complex<f64>]| v.get(src).copied().unwrap_or_default();
        let acc = |p: Option<usize>| p.map_or(Complex::default(), |p| r.qdd[p]);
        // Signs as in `Trolleybus::simulate_channels`.
        match self.entries[e].1 {
            Quantity::PointAz(_) => self.points[e].as_ref().map_or(Complex::default(), |g| {
                g.map(|x| Complex::new(x, 0.0)).dot(qdd)
            }),
            Quantity::RollAcc => acc(self.roll),
            Quantity::PitchAcc => acc(self.pitch),
            Quantity::TyreForce(_) | Quantity::BumpStop(_) => at(&r.force),
            Quantity::SpringTravel(_) => -at(&r.deflection),
            Quantity::SpringForce(_) | Quantity::DamperForce(_) | Quantity::ReboundStop(_) => {
                -at(&r.force)
            }
            Quantity::DamperRate(_) => -at(&r.rate),
            // Filtered out of the entries (no linear response of a contact flag; poses are absolute).
            Quantity::TyreContact(_) | Quantity::Pose(..) => Complex::default(),
        }
    }
}

/// Logarithmic frequency grid: `n` (≥ 2) points from `f0` to `f1` (Hz).
#[must_use]
pub fn log_grid(f0: f64, f1: f64, n: usize) -> Vec<f64> {
    let n = n.max(2);
    (0..n)
        .map(|i| f0 * (f1 / f0).powf(i as f64 / (n - 1) as f64))
        .collect()
}
