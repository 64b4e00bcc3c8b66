//! Simulation of the 29-body model over a passage: rows of the paper's outputs
//! and the named channels, streamed to a sink ([`Trolleybus::simulate_rows`],
//! [`Trolleybus::simulate_channel_rows`] in [`crate::channels`]) or collected in
//! [`Histories`] ([`Trolleybus::simulate_with`], [`Trolleybus::simulate`]).

use mbs::System;
use mbs::ode::{Options, Stats};
use nalgebra::Vector3;

use crate::error::TrolleybusError;
use crate::model::{
    ENVELOPE_DISPLACEMENT, ENVELOPE_ROTATION, PAPER_OUTPUTS, PAPER_UNITS, Trolleybus,
};
use mbs::ElementSpec;

/// Time histories of a simulation: `t` and named columns.
#[derive(Debug, Clone, PartialEq)]
pub struct Histories {
    /// Output times (s).
    pub t: Vec<f64>,
    /// Column names: [`PAPER_OUTPUTS`], then from [`Trolleybus::simulate`]
    /// `seat_acc` (m/s²), `tyre_force.<n>` (N), `air_spring_compression.<n>` (m,
    /// from static equilibrium, compression positive), `damper_force.<n>` (N,
    /// rebound positive); from [`Trolleybus::simulate_channels`] and
    /// [`crate::channels::seven`] the channels asked for ([`crate::channels`]).
    pub names: Vec<String>,
    /// Unit of each column (`m`, `rad`, `m/s²`, `N`, …; `1` for a 0/1 flag).
    pub units: Vec<String>,
    /// `columns[c][k]`: column c at time `t[k]`. Displacements from static
    /// equilibrium, positive up; φ left side up, θ nose down, φ3 left side up (rad).
    pub columns: Vec<Vec<f64>>,
    /// Integrator statistics.
    pub stats: Stats,
    /// Tyre lift-off (−1) and touchdown (+1) events: (time s, tyre name, direction).
    pub events: Vec<(f64, String, i8)>,
}

impl Histories {
    /// The column called `name`.
    #[must_use]
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.columns[i].as_slice())
    }
}

/// What a streamed run ([`Trolleybus::simulate_rows`],
/// [`Trolleybus::simulate_channel_rows`]) reports besides its rows.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RunSummary {
    /// Integrator statistics.
    pub stats: Stats,
    /// Tyre lift-off (−1) and touchdown (+1) events: (time s, tyre name, direction).
    pub events: Vec<(f64, String, i8)>,
}

/// Collects streamed rows into [`Histories`] with the given names and units.
pub(crate) fn collect_rows(
    names: Vec<String>,
    units: Vec<String>,
    capacity: usize,
    run: impl FnOnce(
        &mut dyn FnMut(f64, &[f64]) -> Result<(), TrolleybusError>,
    ) -> Result<RunSummary, TrolleybusError>,
) -> Result<Histories, TrolleybusError> {
    let mut t = Vec::with_capacity(capacity);
    let mut columns = vec![Vec::with_capacity(capacity); names.len()];
    let summary = run(&mut |ti, row| {
        t.push(ti);
        for (c, &v) in columns.iter_mut().zip(row) {
            c.push(v);
        }
        Ok(())
    })?;
    Ok(Histories {
        t,
        names,
        units,
        columns,
        stats: summary.stats,
        events: summary.events,
    })
}

/// Runs `sys` over `times` from `y0` with `opts`, hands each sample to `row`
/// (which computes a row into its buffer) and each row to `sink`; the first
/// error of either ends the run and is returned.
pub(crate) fn stream_rows<E, R>(
    tb: &Trolleybus,
    sys: &mut System,
    y0: &[f64],
    times: road::Times<'_>,
    opts: &Options,
    mut row: R,
    mut sink: impl FnMut(f64, &[f64]) -> Result<(), E>,
) -> Result<RunSummary, E>
where
    E: From<TrolleybusError>,
    R: FnMut(&mut System, &mbs::Sample<'_>, &mut Vec<f64>) -> Result<(), TrolleybusError>,
{
    let mut buf = Vec::new();
    let mut refused: Option<E> = None;
    let r = sys.simulate_into(0.0, y0, times, opts, |sys, s| {
        buf.clear();
        row(sys, s, &mut buf)?;
        sink(s.t, &buf).map_err(|e| {
            refused = Some(e);
            // Stands in for the sink's own error, which is returned instead.
            TrolleybusError::MissingItem {
                item: "output sink".into(),
                name: "refused a row".into(),
            }
        })
    });
    match r {
        Ok(summary) => Ok(RunSummary {
            stats: summary.stats,
            events: summary
                .events
                .iter()
                .map(|e| {
                    let name = tb.tyre_names.get(e.index).cloned().unwrap_or_default();
                    (e.t, name, e.direction)
                })
                .collect(),
        }),
        Err(e) => Err(refused.take().unwrap_or_else(|| e.into())),
    }
}

impl Trolleybus {
    /// Simulates a passage from static equilibrium at t = 0 and reports at `times`
    /// (sorted, ≥ 0) with the integrator `opts`: the columns of
    /// [`Self::history_columns`], collected from [`Self::simulate_rows`].
    ///
    /// # Errors
    /// `mbs` errors (a tyre unknown to the passage, integration failure).
    pub fn simulate_with(
        &self,
        passage: &road::Passage,
        times: &[f64],
        opts: &Options,
    ) -> Result<Histories, TrolleybusError> {
        let (names, units) = self.history_columns();
        collect_rows(names, units, times.len(), |sink| {
            self.simulate_rows(passage, times, opts, sink)
        })
    }

    /// Simulates a passage with [`Self::integrator_options`].
    ///
    /// # Errors
    /// As [`Self::simulate_with`].
    pub fn simulate(
        &self,
        passage: &road::Passage,
        times: &[f64],
    ) -> Result<Histories, TrolleybusError> {
        self.simulate_with(passage, times, &Self::integrator_options())
    }

    /// The integrator settings of [`Self::simulate`]: Dormand–Prince 5(4) at
    /// rtol 1e-6 and atol 1e-6 (in the state's units: m, rad, m/s, rad/s).
    ///
    /// Chosen by accuracy, measured against a reference run at rtol 1e-10,
    /// atol 1e-13 on the nonlinear test track (`examples/convergence.rs`,
    /// asserted on the first obstacle by `tests/convergence.rs`): the paper's
    /// displacements differ by ≤ 1.1e-6 m (z, z1, z2, z3) and ≤ 7.3e-7 rad
    /// (φ, θ, φ3), an order of magnitude inside the 1e-5 m the study needs,
    /// with 32 % fewer right-hand sides than atol 1e-9 (which resolves
    /// nanometres, ≤ 2.7e-7 m here). The step is bounded by stability (the
    /// damper rods' overdamped mode, |λ| ≈ 6 000 s⁻¹) more than by accuracy,
    /// so tighter settings cost little more.
    #[must_use]
    pub fn integrator_options() -> Options {
        Options {
            method: mbs::ode::Method::Dopri5,
            rtol: 1e-6,
            atol: 1e-6,
            ..Options::default()
        }
    }

    /// Names and units of the columns of [`Self::simulate_with`] and
    /// [`Self::simulate_rows`] (see [`Histories::names`]).
    #[must_use]
    pub fn history_columns(&self) -> (Vec<String>, Vec<String>) {
        let mut names: Vec<String> = PAPER_OUTPUTS.iter().map(|s| s.to_string()).collect();
        names.push("seat_acc".to_string());
        names.extend(self.tyre_names.iter().map(|t| format!("tyre_force.{t}")));
        names.extend(
            self.spring_names
                .iter()
                .map(|t| format!("air_spring_compression.{t}")),
        );
        names.extend(
            self.damper_names
                .iter()
                .map(|t| format!("damper_force.{t}")),
        );
        let mut units: Vec<String> = PAPER_UNITS.iter().map(|s| s.to_string()).collect();
        units.push("m/s²".to_string());
        let groups = [
            (self.tyre_names.len(), "N"),
            (self.spring_names.len(), "m"),
            (self.damper_names.len(), "N"),
        ];
        for (count, unit) in groups {
            units.extend(std::iter::repeat_n(unit.to_string(), count));
        }
        (names, units)
    }

    /// [`Self::simulate_with`] without storing the run: each output time's row
    /// (the values of [`Self::history_columns`], in that order) goes to `sink`
    /// as soon as the integrator has passed it, so memory does not grow with
    /// the number of output times. The first error of the sink ends the run and
    /// is returned.
    ///
    /// # Errors
    /// The sink's error; `mbs` errors (a tyre unknown to the passage,
    /// integration failure); [`TrolleybusError::OutsideEnvelope`].
    pub fn simulate_rows<'t, E: From<TrolleybusError>>(
        &self,
        passage: &road::Passage,
        times: impl Into<road::Times<'t>>,
        opts: &Options,
        sink: impl FnMut(f64, &[f64]) -> Result<(), E>,
    ) -> Result<RunSummary, E> {
        let mut sys = System::shared(self.model.clone(), Box::new(passage.clone()))
            .map_err(|e| E::from(e.into()))?;
        let n = self.model.dof();
        let y0 = self.equilibrium_state();
        let paper0 = self.paper_outputs(&mut sys, &y0)?;
        let spring0 = self.spring_lengths_at(&mut sys, &y0)?;
        let idx = |name: &str| self.model.channel_index(name);
        let tyre_ch: Vec<Option<usize>> = self
            .tyre_names
            .iter()
            .map(|t| idx(&format!("tyre.{t}")))
            .collect();
        let damper_ch: Vec<Option<usize>> = self
            .damper_names
            .iter()
            .map(|t| idx(&format!("damper.{t}")))
            .collect();
        let mut qdd = vec![0.0; n];
        let row = |sys: &mut System, s: &mbs::Sample<'_>, row: &mut Vec<f64>| {
            row.extend(self.paper_row(sys, s.t, s.y, &paper0)?);
            // The accelerations the integrator saw: the system's tyres are in
            // their contact state at t.
            sys.accelerations(s.t, &s.y[..n], &s.y[n..], &mut qdd)?;
            row.push(self.seat_acceleration(sys, s.y, &qdd)?);
            for ch in &tyre_ch {
                row.push(
                    ch.and_then(|i| s.outputs.get(i))
                        .map_or(f64::NAN, |o| o.force),
                );
            }
            let l = self.spring_lengths_at(sys, s.y)?;
            for (li, l0) in l.iter().zip(&spring0) {
                row.push(l0 - li);
            }
            for ch in &damper_ch {
                // Joint damper: generalised force −f on the rod; f is the resisting force.
                row.push(
                    ch.and_then(|i| s.outputs.get(i))
                        .map_or(f64::NAN, |o| o.force),
                );
            }
            Ok(())
        };
        stream_rows(self, &mut sys, &y0, times.into(), opts, row, sink)
    }

    /// The paper's outputs [`PAPER_OUTPUTS`] at state `y` (time `t`), from static
    /// equilibrium (`paper0`: [`Self::paper_outputs`] there), checked against
    /// [`ENVELOPE_DISPLACEMENT`] and [`ENVELOPE_ROTATION`].
    pub(crate) fn paper_row(
        &self,
        sys: &mut System,
        t: f64,
        y: &[f64],
        paper0: &[f64; 7],
    ) -> Result<[f64; 7], TrolleybusError> {
        let p = self.paper_outputs(sys, y)?;
        let mut row = [0.0; 7];
        for i in 0..7 {
            let d = p[i] - paper0[i];
            // φ, θ and φ3 are rotations; z, z1, z2, z3 displacements.
            let (limit, unit) = if matches!(i, 0 | 1 | 6) {
                (ENVELOPE_ROTATION, "rad")
            } else {
                (ENVELOPE_DISPLACEMENT, "m")
            };
            if d.is_nan() || d.abs() > limit {
                return Err(TrolleybusError::OutsideEnvelope {
                    output: PAPER_OUTPUTS[i].to_string(),
                    value: d,
                    unit,
                    time: t,
                    limit,
                });
            }
            row[i] = d;
        }
        Ok(row)
    }

    fn spring_lengths_at(&self, sys: &mut System, y: &[f64]) -> Result<Vec<f64>, TrolleybusError> {
        // Both ends of every air spring, from one kinematics pass.
        let mut ends: Vec<(&str, Option<&str>)> = Vec::new();
        for e in self.model.spec().elements.iter() {
            if let ElementSpec::SpringDamper { name, a, b, .. } = e
                && name.starts_with("air_spring.")
            {
                ends.push((&a.body, a.marker.as_deref()));
                ends.push((&b.body, b.marker.as_deref()));
            }
        }
        let p = sys.marker_positions(&ends, y)?;
        Ok(p.chunks_exact(2)
            .map(|ab| (Vector3::from(ab[0]) - Vector3::from(ab[1])).norm())
            .collect())
    }

    /// The paper's coordinates [φ, θ, z, z1, z2, z3, φ3] of state `y` (rad, m),
    /// absolute (not yet relative to equilibrium): the car body's roll and pitch
    /// joint coordinates, the heights of the sprung CoG, of the front wheel
    /// centres and of the rear axle centre, and the rear axle's roll from its two
    /// roll markers.
    ///
    /// # Errors
    /// The system's, for a state of the wrong length.
    pub fn paper_outputs(&self, sys: &mut System, y: &[f64]) -> Result<[f64; 7], TrolleybusError> {
        let rx = self.model.coordinate_index("car_body", 3).unwrap_or(0);
        let ry = self.model.coordinate_index("car_body", 4).unwrap_or(0);
        let p = sys.marker_positions(
            &[
                ("car_body", Some("sprung_cog")),
                ("front_wheel_left", Some("centre")),
                ("front_wheel_right", Some("centre")),
                ("rear_axle", Some("centre")),
                ("rear_axle", Some("roll.left")),
                ("rear_axle", Some("roll.right")),
            ],
            y,
        )?;
        let (l, r) = (p[4], p[5]);
        let phi3 = (l[2] - r[2]).atan2(l[1] - r[1]);
        Ok([y[rx], y[ry], p[0][2], p[1][2], p[2][2], p[3][2], phi3])
    }

    /// Vertical acceleration (m/s²) of the seat CoG from (q, q̇, q̈): the second
    /// time difference of its height along the trajectory's Taylor expansion
    /// `q(t ± h) ≈ q ± h q̇ + h² q̈ / 2`, exact to O(h²).
    fn seat_acceleration(
        &self,
        sys: &mut System,
        y: &[f64],
        qdd: &[f64],
    ) -> Result<f64, TrolleybusError> {
        let n = self.model.dof();
        // h = 1e-4 s: truncation ~h²·(jerk rate) ≪ 1e-6 m/s², rounding
        // ε·1 m / h² ≈ 2e-8 m/s².
        let h = 1e-4;
        let mut yp = y.to_vec();
        let mut ym = y.to_vec();
        for k in 0..n {
            yp[k] = y[k] + h * y[n + k] + 0.5 * h * h * qdd[k];
            ym[k] = y[k] - h * y[n + k] + 0.5 * h * h * qdd[k];
        }
        let b = self.model.body_index("driver_seat").unwrap_or(0);
        let cp = sys.body_positions(&yp)[b][2];
        let c0 = sys.body_positions(y)[b][2];
        let cm = sys.body_positions(&ym)[b][2];
        Ok((cp - 2.0 * c0 + cm) / (h * h))
    }
}
