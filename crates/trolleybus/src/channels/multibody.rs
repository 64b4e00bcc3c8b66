//! The 29-body model's channels ([`Trolleybus::simulate_channels`] and its
//! streaming forms): the forces and contact states the integrator applied, and
//! exact point accelerations from the tree's kinematics ([`PointKinematics`]).

use mbs::spatial::{Spatial, V3};
use mbs::{System, Workspace};

use super::{Channel, Layout, Models, POSE_COMPONENTS, Quantity, bryant_angles, histories, select};
use crate::error::TrolleybusError;
use crate::model::{Histories, Trolleybus};

/// Exact vertical accelerations of body points of the 29-body tree from
/// (q, q̇, q̈): the spatial acceleration of each body from the axes of the
/// freedoms on its path to the ground (read from `mbs`'s kinematics with a
/// unit rate on one freedom at a time), without any differencing.
pub(crate) struct PointKinematics {
    ws: Workspace,
    /// Freedoms on the paths of all targets, ascending (parents first).
    coords: Vec<usize>,
    /// Per freedom of `coords`: a target body downstream of it.
    carrier: Vec<usize>,
    /// Per target: body, its freedoms (positions in `coords`, ascending),
    /// position in the body frame (m).
    targets: Vec<(usize, Vec<usize>, V3)>,
    axes: Vec<Spatial>,
    unit: Vec<f64>,
}

impl PointKinematics {
    /// Targets: (body name, position in the design position, vehicle frame =
    /// body frame of this model).
    pub(crate) fn new(
        tb: &Trolleybus,
        points: &[(&str, [f64; 3])],
    ) -> Result<PointKinematics, TrolleybusError> {
        let model = &tb.model;
        let mut paths = Vec::new();
        for (body, p) in points {
            let b = model
                .body_index(body)
                .ok_or_else(|| TrolleybusError::MissingBody {
                    item: "output channels".to_string(),
                    body: (*body).to_string(),
                })?;
            let mut path = Vec::new();
            let mut name = Some(body.to_string());
            while let Some(n) = name {
                let j = tb
                    .topology
                    .joint_of(&n)
                    .ok_or_else(|| TrolleybusError::MissingBody {
                        item: "output channels".to_string(),
                        body: n.clone(),
                    })?;
                path.extend((0..j.kind.dof()).filter_map(|i| model.coordinate_index(&j.child, i)));
                name = j.parent.clone();
            }
            path.sort_unstable();
            paths.push((b, path, V3::from(*p)));
        }
        let mut coords: Vec<usize> = paths.iter().flat_map(|p| p.1.iter().copied()).collect();
        coords.sort_unstable();
        coords.dedup();
        let carrier = coords
            .iter()
            .map(|k| paths.iter().find(|p| p.1.contains(k)).map_or(0, |p| p.0))
            .collect();
        let targets = paths
            .into_iter()
            .map(|(b, path, p)| {
                let pos = path
                    .iter()
                    .filter_map(|k| coords.iter().position(|c| c == k))
                    .collect();
                (b, pos, p)
            })
            .collect();
        Ok(PointKinematics {
            ws: Workspace::new(model),
            axes: vec![Spatial::ZERO; coords.len()],
            unit: vec![0.0; model.dof()],
            coords,
            carrier,
            targets,
        })
    }

    /// Absolute vertical acceleration (m/s², up +) of every target into `out`.
    pub(crate) fn vertical(
        &mut self,
        model: &mbs::Model,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        out: &mut [f64],
    ) {
        // S_k: the spatial velocity of a body downstream of freedom k when only
        // k moves at unit rate (world frame, about O).
        for (i, &k) in self.coords.iter().enumerate() {
            self.unit[k] = 1.0;
            self.ws.kinematics(model, q, &self.unit);
            self.unit[k] = 0.0;
            self.axes[i] = self.ws.body_spatial_velocity(self.carrier[i]);
        }
        for ((b, path, local), o) in self.targets.iter().zip(out.iter_mut()) {
            // a = Σ S_k q̈_k + v_{k−1} × S_k q̇_k along the path (parents first).
            let mut v = Spatial::ZERO;
            let mut a = Spatial::ZERO;
            for &i in path {
                let k = self.coords[i];
                let vk = self.axes[i].scale(qd[k]);
                a += self.axes[i].scale(qdd[k]) + v.cross_motion(&vk);
                v += vk;
            }
            let r = self.ws.body_rotation(*b);
            let p = V3::from(self.ws.body_origin(*b)) + r * local;
            let vp = v.velocity_at(&p);
            // Body point: a_p = a_O + α × p + ω × v_p.
            let ap = a.lin + a.ang.cross(&p) + v.ang.cross(&vp);
            *o = ap.z;
        }
    }
}

impl Trolleybus {
    /// Where this vehicle's channel points are and its 7-DOF static loads (for [`seven()`](super::seven())).
    #[must_use]
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    pub(crate) fn channel_entries(&self) -> Vec<(Channel, Quantity)> {
        let has = |name: String| self.model.channel_index(&name).is_some();
        let mut v: Vec<(Channel, Quantity)> = self
            .layout
            .entries()
            .into_iter()
            .filter(|(c, q)| {
                c.models.nonlinear()
                    && match *q {
                        Quantity::BumpStop(i) => {
                            has(format!("bump_stop.{}", self.layout.springs[i].name))
                        }
                        Quantity::ReboundStop(i) => {
                            has(format!("rebound_stop.{}", self.layout.springs[i].name))
                        }
                        _ => true,
                    }
            })
            .collect();
        for (b, body) in self.model.body_names().iter().enumerate() {
            for (k, c) in POSE_COMPONENTS.iter().enumerate() {
                let (unit, meaning) = if k < 3 {
                    ("m", format!("world {c} of the {body} body frame's origin"))
                } else {
                    (
                        "rad",
                        format!(
                            "Bryant angle {c} of the {body} body frame (R = Rx(rx)·Ry(ry)·Rz(rz), body → world)"
                        ),
                    )
                };
                v.push((
                    Channel {
                        name: format!("body_{body}_{c}"),
                        unit,
                        meaning,
                        models: Models::Nonlinear,
                    },
                    Quantity::Pose(b, k),
                ));
            }
        }
        v
    }

    /// The channels this vehicle and variant compute (the stops only with
    /// nonlinear air springs), without the body poses ([`pose_channels`](super::pose_channels),
    /// which [`Self::simulate_channels`] also computes).
    #[must_use]
    pub fn channels(&self) -> Vec<Channel> {
        self.channel_entries()
            .into_iter()
            .filter(|(_, q)| !matches!(q, Quantity::Pose(..)))
            .map(|(c, _)| c)
            .collect()
    }

    /// Simulates a passage from static equilibrium at t = 0 with the integrator
    /// `opts` and reports at `times` the paper's columns ([`PAPER_OUTPUTS`](crate::model::PAPER_OUTPUTS))
    /// followed by the channels `names` (any of [`Self::channels`], or `all`),
    /// collected from [`Self::simulate_channel_rows`].
    ///
    /// # Errors
    /// [`TrolleybusError::UnknownChannel`] for a name this model does not
    /// compute (the message lists the valid ones), before any integration; the
    /// errors of [`Self::simulate_with`].
    pub fn simulate_channels(
        &self,
        passage: &road::Passage,
        times: &[f64],
        opts: &mbs::ode::Options,
        names: &[&str],
    ) -> Result<Histories, TrolleybusError> {
        let (cols, units) = self.channel_columns(names)?;
        crate::run::collect_rows(cols, units, times.len(), |sink| {
            self.simulate_channel_rows(passage, times, opts, names, sink)
        })
    }

    /// Names and units of the columns of [`Self::simulate_channels`] and
    /// [`Self::simulate_channel_rows`] for the channels `names`.
    ///
    /// # Errors
    /// [`TrolleybusError::UnknownChannel`] as [`Self::simulate_channels`].
    pub fn channel_columns(
        &self,
        names: &[&str],
    ) -> Result<(Vec<String>, Vec<String>), TrolleybusError> {
        let sel = select(self.channel_entries(), names, "29-body model")?;
        let h = histories(
            Vec::new(),
            Vec::new(),
            &sel,
            Vec::new(),
            Default::default(),
            Vec::new(),
        );
        Ok((h.names, h.units))
    }

    /// [`Self::simulate_channels`] without storing the run: each output time's
    /// row (the values of [`Self::channel_columns`], in that order) goes to
    /// `sink` as soon as the integrator has passed it, so memory does not grow
    /// with the number of output times.
    ///
    /// # Errors
    /// The sink's error; the errors of [`Self::simulate_channels`].
    pub fn simulate_channel_rows<'t, E: From<TrolleybusError>>(
        &self,
        passage: &road::Passage,
        times: impl Into<road::Times<'t>>,
        opts: &mbs::ode::Options,
        names: &[&str],
        sink: impl FnMut(f64, &[f64]) -> Result<(), E>,
    ) -> Result<crate::RunSummary, E> {
        self.simulate_channel_rows_posed(passage, times, opts, names, 1, sink)
    }

    /// [`Self::simulate_channel_rows`] with the pose channels
    /// ([`pose_channels`](super::pose_channels)) computed only at rows 0, `pose_every`, 2·`pose_every`,
    /// … (the frames of an animation) and NaN in the rows between: the forward
    /// kinematics of every body is then paid per frame, not per row.
    ///
    /// # Errors
    /// As [`Self::simulate_channel_rows`].
    pub fn simulate_channel_rows_posed<'t, E: From<TrolleybusError>>(
        &self,
        passage: &road::Passage,
        times: impl Into<road::Times<'t>>,
        opts: &mbs::ode::Options,
        names: &[&str],
        pose_every: usize,
        sink: impl FnMut(f64, &[f64]) -> Result<(), E>,
    ) -> Result<crate::RunSummary, E> {
        let pose_every = pose_every.max(1);
        let mut row_index = 0usize;
        let sel = select(self.channel_entries(), names, "29-body model")?;
        let model = &self.model;
        let missing = |name: String| TrolleybusError::MissingItem {
            item: "model outputs".to_string(),
            name,
        };
        let ch = |name: String| model.channel_index(&name).ok_or_else(|| missing(name));
        let tyre_slots = model.tyre_names();
        // Per selected channel, the mbs output channel (and tyre slot) it reads.
        let mut sources = Vec::with_capacity(sel.len());
        for (_, q) in &sel {
            let l = &self.layout;
            sources.push(match (*q, l.mbs_element(*q)) {
                // The contact flag is the tyre's slot in the contact state.
                (Quantity::TyreContact(_), Some(name)) => tyre_slots
                    .iter()
                    .position(|n| *n == name)
                    .ok_or_else(|| missing(name))?,
                (_, Some(name)) => ch(name)?,
                (_, None) => 0,
            });
        }
        let point_sel: Vec<usize> = sel
            .iter()
            .filter_map(|(_, q)| match q {
                Quantity::PointAz(i) => Some(*i),
                _ => None,
            })
            .collect();
        let targets: Vec<(&str, [f64; 3])> = point_sel
            .iter()
            .map(|&i| {
                let p = &self.layout.points[i];
                (p.body.as_str(), p.position)
            })
            .collect();
        let mut kin = PointKinematics::new(self, &targets)?;
        let need_qdd = sel.iter().any(|(_, q)| q.needs_accelerations());
        let need_poses = sel.iter().any(|(_, q)| matches!(q, Quantity::Pose(..)));
        let mut poses: Vec<[f64; 6]> = Vec::new();
        let rx = model.coordinate_index("car_body", 3).unwrap_or(0);
        let ry = model.coordinate_index("car_body", 4).unwrap_or(0);

        let mut sys = System::shared(model.clone(), Box::new(passage.clone()))
            .map_err(TrolleybusError::from)?;
        let y0 = self.equilibrium_state();
        let paper0 = self.paper_outputs(&mut sys, &y0)?;
        // Air-spring deflections at static equilibrium, for the travel.
        let eq_out = System::flat_shared(model.clone())
            .evaluate(0.0, &y0)
            .map_err(TrolleybusError::from)?
            .to_vec();
        let n = model.dof();
        let mut qdd = vec![0.0; n];
        let mut az = vec![0.0; point_sel.len()];
        let row = |sys: &mut System, s: &mbs::Sample<'_>, row: &mut Vec<f64>| {
            row.extend(self.paper_row(sys, s.t, s.y, &paper0)?);
            let (q, qd) = s.y.split_at(n);
            if need_qdd {
                // The accelerations the integrator saw: the system's tyres are
                // in their contact state at t.
                sys.accelerations(s.t, q, qd, &mut qdd)?;
            }
            if !point_sel.is_empty() {
                kin.vertical(model, q, qd, &qdd, &mut az);
            }
            if need_poses {
                if row_index.is_multiple_of(pose_every) {
                    poses.clear();
                    for f in sys.body_frames(s.y)? {
                        let (o, a) = (f.origin, bryant_angles(&f.rotation));
                        poses.push([o[0], o[1], o[2], a[0], a[1], a[2]]);
                    }
                } else {
                    poses.iter_mut().for_each(|p| *p = [f64::NAN; 6]);
                }
            }
            row_index += 1;
            let out = s.outputs;
            let mut next_point = 0;
            for ((_, quantity), &src) in sel.iter().zip(&sources) {
                let o = out.get(src).copied().unwrap_or_default();
                row.push(match *quantity {
                    Quantity::PointAz(_) => {
                        next_point += 1;
                        az[next_point - 1]
                    }
                    Quantity::RollAcc => qdd[rx],
                    Quantity::PitchAcc => qdd[ry],
                    // mbs: force up on the wheel.
                    Quantity::TyreForce(_) => o.force,
                    Quantity::TyreContact(_) => {
                        if s.contact.get(src).copied().unwrap_or(true) {
                            1.0
                        } else {
                            0.0
                        }
                    }
                    // mbs spring: deflection = extension L − L_ref, force = tension.
                    Quantity::SpringTravel(_) => {
                        eq_out.get(src).map_or(f64::NAN, |e| e.deflection) - o.deflection
                    }
                    Quantity::SpringForce(_) => -o.force,
                    // mbs joint damper on the rod's slide: rate = extension rate,
                    // force resists extension.
                    Quantity::DamperRate(_) => -o.rate,
                    Quantity::DamperForce(_) => -o.force,
                    // mbs stops: force ≥ 0 pushing back into the range.
                    Quantity::BumpStop(_) => o.force,
                    Quantity::ReboundStop(_) => -o.force,
                    Quantity::Pose(b, k) => poses[b][k],
                });
            }
            Ok(())
        };
        crate::run::stream_rows(self, &mut sys, &y0, times.into(), opts, row, sink)
    }
}
