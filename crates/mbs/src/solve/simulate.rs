//! Time integration of a [`System`] with [`crate::ode`]: the [`OdeSystem`]
//! implementation (tyre events, road breakpoints) and [`System::simulate`].

use crate::error::{MbsError, Result};
use crate::jacobian::JacobianKind;
use crate::ode::{self, EventAction, EventRecord, OdeError, OdeSystem, Options, Stats, Summary};
use crate::system::{Channel, ContactMode, System};

impl OdeSystem for System {
    type Error = MbsError;

    fn dim(&self) -> usize {
        System::dim(self)
    }

    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<()> {
        System::rhs(self, t, y, dy)
    }

    fn jacobian(&mut self, t: f64, y: &[f64], jac: &mut nalgebra::DMatrix<f64>) -> Result<()> {
        match self.jacobian_kind() {
            JacobianKind::Elements => self.element_jacobian(t, y, jac),
            JacobianKind::FiniteDifference => ode::finite_difference_jacobian(self, t, y, jac),
        }
    }

    fn jacobian_cost(&self) -> usize {
        match self.jacobian_kind() {
            // Measured on the 29-body, 47-DOF vehicle tree (README,
            // `jacobian_vehicle_tree` vs `rhs_vehicle_tree`): 210 µs vs
            // 14.5 µs, ≈ 15 right-hand sides (one force and mass-matrix
            // evaluation plus 2n sparse solves).
            JacobianKind::Elements => 15,
            JacobianKind::FiniteDifference => System::dim(self) + 1,
        }
    }

    fn n_events(&self) -> usize {
        match self.contact_mode() {
            ContactMode::Events => self.model().tyres.len(),
            ContactMode::State => 0,
        }
    }

    fn events(&mut self, t: f64, y: &[f64], g: &mut [f64]) {
        self.tyre_events(t, y, g);
    }

    fn on_event(&mut self, _t: f64, _y: &mut [f64], i: usize, dir: i8) -> EventAction {
        self.on_tyre_event(i, dir);
        EventAction::Continue
    }
}

/// The result of [`System::simulate`].
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// Output times (s).
    pub t: Vec<f64>,
    /// States `[q, q̇, z]` at the output times (z: the element states).
    pub y: Vec<Vec<f64>>,
    /// Element outputs at the output times (one [`Channel`] per channel of
    /// [`crate::Model::channel_names`]): the forces the integrator applied, with
    /// each tyre in the contact state it had at that time (a tyre in the air
    /// reports its deflection and zero force).
    pub outputs: Vec<Vec<Channel>>,
    /// Contact flag of every tyre (event order, [`crate::Model::tyre_names`]) at
    /// the output times. At an output time equal to an event time the state
    /// before the switch is reported, as the integrator does.
    pub contact: Vec<Vec<bool>>,
    /// Tyre events: index = tyre (event order), direction +1 touchdown, −1 lift-off.
    pub events: Vec<EventRecord>,
    /// Integrator statistics.
    pub stats: Stats,
}

impl Run {
    /// Time history of coordinate `k` (m or rad).
    pub fn coordinate(&self, k: usize) -> Vec<f64> {
        self.y.iter().map(|y| y[k]).collect()
    }

    /// Time history of channel `c`.
    pub fn channel(&self, c: usize) -> Vec<Channel> {
        self.outputs.iter().map(|o| o[c]).collect()
    }
}

/// One output sample of [`System::simulate_into`].
#[derive(Debug, Clone, Copy)]
pub struct Sample<'a> {
    /// Output time (s).
    pub t: f64,
    /// State `[q, q̇, z]` at `t` (z: the element states).
    pub y: &'a [f64],
    /// Its derivative `[q̇, q̈, ż]` (from the dense output).
    pub dy: &'a [f64],
    /// Element outputs at `t` (one [`Channel`] per channel of
    /// [`crate::Model::channel_names`]): the forces the integrator applied, with
    /// each tyre in the contact state it had at `t`.
    pub outputs: &'a [Channel],
    /// Contact flag of every tyre (event order) at `t`; at an output time equal
    /// to an event time, the state before the switch.
    pub contact: &'a [bool],
}

impl System {
    /// Integrates from `(t0, y0)` and reports at `output_times` (sorted, ≥ t0).
    /// Tyre contact flags are initialised from the sign of the deflections at
    /// t0; the road's breakpoints are passed to the integrator so that no step
    /// crosses a profile edge.
    ///
    /// Collects every sample of [`System::simulate_into`] in a [`Run`].
    pub fn simulate<'t>(
        &mut self,
        t0: f64,
        y0: &[f64],
        output_times: impl Into<road::Times<'t>>,
        opts: &Options,
    ) -> Result<Run> {
        let output_times = output_times.into();
        let n_out = output_times.len();
        let mut t = Vec::with_capacity(n_out);
        let mut y = Vec::with_capacity(n_out);
        let mut outputs = Vec::with_capacity(n_out);
        let mut contact = Vec::with_capacity(n_out);
        let summary = self.simulate_into(t0, y0, output_times, opts, |_, s: &Sample| {
            t.push(s.t);
            y.push(s.y.to_vec());
            outputs.push(s.outputs.to_vec());
            contact.push(s.contact.to_vec());
            Ok::<(), MbsError>(())
        })?;
        Ok(Run {
            t,
            y,
            outputs,
            contact,
            events: summary.events,
            stats: summary.stats,
        })
    }

    /// [`System::simulate`] without storing the samples: each output time's
    /// [`Sample`] goes to `sink` as soon as the integrator has passed it, so
    /// that memory does not grow with the number of output times.
    ///
    /// The outputs are evaluated at the reported state with each tyre in the
    /// contact state the integrator had there, so they show the forces that
    /// were applied, not a recomputation from the geometry alone. Every sample
    /// is checked against [`crate::BRYANT_LIMIT`] before it is evaluated. The
    /// sink gets the system to evaluate more (accelerations, marker
    /// positions); the tyres' contact flags are restored after each call.
    ///
    /// # Errors
    /// The sink's own error, [`MbsError::NearSingularAngle`], and the
    /// integration and evaluation failures of [`System::simulate`].
    pub fn simulate_into<'t, E, F>(
        &mut self,
        t0: f64,
        y0: &[f64],
        output_times: impl Into<road::Times<'t>>,
        opts: &Options,
        mut sink: F,
    ) -> std::result::Result<Summary, E>
    where
        E: From<MbsError>,
        F: FnMut(&mut System, &Sample<'_>) -> std::result::Result<(), E>,
    {
        self.init_contact(t0, y0);
        let bps = self.breakpoints();
        let events_mode = self.contact_mode() == ContactMode::Events;
        let bryant = self.model().bryant_second_angles();
        let mut outputs: Vec<Channel> = Vec::new();
        let mut flags: Vec<bool> = Vec::new();
        let mut refused: Option<E> = None;
        let result =
            ode::integrate_with(self, t0, y0, output_times, &bps, opts, |sys, t, y, dy| {
                sys.check_bryant_angles(&bryant, t, y)?;
                if events_mode {
                    flags.clear();
                    flags.extend_from_slice(sys.contact());
                } else {
                    flags = sys.state_contact(t, y);
                }
                outputs.clear();
                outputs.extend_from_slice(sys.evaluate(t, y)?);
                let sample = Sample {
                    t,
                    y,
                    dy,
                    outputs: &outputs,
                    contact: &flags,
                };
                let saved = sys.contact().to_vec();
                let r = sink(sys, &sample);
                sys.set_contact(&saved);
                r.map_err(|e| {
                    refused = Some(e);
                    // Stands in for the sink's own error, which is returned instead.
                    crate::error::invalid("output sink", "refused a sample")
                })
            });
        match result {
            Ok(summary) => Ok(summary),
            Err(OdeError::Output { source, .. }) => Err(refused.unwrap_or_else(|| source.into())),
            Err(e) => Err(MbsError::from(e).into()),
        }
    }

    /// Refuses a state in which a second Bryant angle has come within
    /// [`crate::BRYANT_LIMIT`] of ±π/2.
    /// `coords`: [`crate::Model::bryant_second_angles`].
    fn check_bryant_angles(&self, coords: &[usize], t: f64, y: &[f64]) -> Result<()> {
        let limit = std::f64::consts::FRAC_PI_2 - crate::BRYANT_LIMIT;
        for &k in coords {
            if y[k].abs() > limit {
                return Err(crate::MbsError::NearSingularAngle {
                    coordinate: self.model().coordinate_names()[k].clone(),
                    angle: y[k],
                    time: t,
                    margin_deg: crate::BRYANT_LIMIT.to_degrees(),
                });
            }
        }
        Ok(())
    }

    /// Static equilibrium from the design position (the joints' `q0`, with
    /// default [`crate::EquilibriumOptions`] but `fixed` coordinates), then
    /// integration from it at rest from t = 0: the usual start of a run.
    /// Returns the equilibrium with the run.
    pub fn simulate_from_equilibrium(
        &mut self,
        fixed: &[usize],
        output_times: &[f64],
        opts: &Options,
    ) -> Result<(crate::Equilibrium, Run)> {
        let q0 = self.model().q0().to_vec();
        let eq_opts = crate::EquilibriumOptions {
            fixed: fixed.to_vec(),
            ..crate::EquilibriumOptions::default()
        };
        let eq = crate::static_equilibrium(self, &q0, &eq_opts)?;
        let run = self.simulate(0.0, &eq.state(), output_times, opts)?;
        Ok((eq, run))
    }
}
