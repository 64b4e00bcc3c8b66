//! The page's 3D scene, mode shapes and FRF plots, built from the models.

use super::*;

/// Data for the 3D view and the mode animation, computed from the models.
#[derive(Debug, Clone, Default)]
pub struct Extras {
    /// The model at equilibrium (see the module docs).
    pub scene: Option<Value>,
    /// Modes with shapes and the match.
    pub modes: Option<Value>,
    /// Transmissibility plots ([`frf_plots`]).
    pub frf: Option<Vec<FrfPlot>>,
}

/// One FRF plot of the page: |H| of both models per metre of road height.
#[derive(Debug, Clone)]
pub struct FrfPlot {
    /// Plot id (`frf_z`).
    pub id: String,
    /// Title.
    pub title: String,
    /// Unit of |H| (`m/m`, `rad/m`, `(m/s²)/m`).
    pub unit: String,
    /// Frequencies (Hz).
    pub f: Vec<f64>,
    /// Per series: label, model (`linear`, `nonlinear`) and |H| on `f`.
    pub series: Vec<(String, String, Vec<f64>)>,
}

pub(super) fn add_frfs(data: &mut PageData, plots: &[FrfPlot]) {
    for p in plots {
        add_frf_chart(
            data,
            &p.id,
            &p.title,
            &p.unit,
            p.series
                .iter()
                .map(|(l, m, h)| (l.clone(), m.clone(), p.f.clone(), h.clone()))
                .collect(),
        );
    }
}

/// Points of the FRF plots: log-spaced from 0.5 to 50 Hz.
pub const FRF_POINTS: usize = 200;

/// The page's FRF plots at `speed` (m/s): the transmissibility |H| per metre of
/// road height of φ (anti-phase road), θ and z (in-phase road) and the seat's
/// vertical acceleration (in-phase), for the 7-DOF model (`linear7`, exact) and
/// the 29-body model linearised about static equilibrium (`trolleybus::frf`).
/// The 29-body model has no φ, θ, z channel: its φ, θ, z transmissibilities are
/// those of the car-body roll and pitch accelerations and of the sprung CoG's
/// vertical acceleration divided by −ω² (exact for a linear model, whose
/// acceleration is −ω² times its displacement at every frequency).
///
/// # Errors
/// The linearisation and transmissibility errors of both models.
pub fn frf_plots(
    tb: &trolleybus::Trolleybus,
    lin: &linear7::Model,
    speed: f64,
) -> Result<Vec<FrfPlot>> {
    let f = trolleybus::frf::log_grid(0.5, 50.0, FRF_POINTS);
    let nl = tb
        .linearise()
        .map_err(CliError::model("linearised 29-body model"))?;
    let layout = tb.layout();
    let seat = layout.points.iter().find(|p| p.name == "seat");
    let mut out = Vec::new();
    // The 29-body responses: one solve per frequency and input for all channels.
    let in_phase = ["body_pitch_acc", "body_az", "seat_az"];
    let h_in = nl
        .transmissibility(&in_phase, trolleybus::frf::FrfInput::InPhase, speed, &f)
        .map_err(CliError::model("29-body transmissibility"))?;
    let h_anti = nl
        .transmissibility(
            &["body_roll_acc"],
            trolleybus::frf::FrfInput::AntiPhase,
            speed,
            &f,
        )
        .map_err(CliError::model("29-body transmissibility"))?;
    let plots: [(&str, &str, &str, usize, &str, bool); 4] = [
        (
            "phi",
            "roll φ, anti-phase road",
            "rad/m",
            0,
            "body_roll_acc",
            true,
        ),
        (
            "theta",
            "pitch θ, in-phase road",
            "rad/m",
            1,
            "body_pitch_acc",
            false,
        ),
        (
            "z",
            "bounce z (sprung CoG), in-phase road",
            "m/m",
            2,
            "body_az",
            false,
        ),
        (
            "seat_az",
            "seat vertical acceleration, in-phase road",
            "(m/s²)/m",
            99,
            "seat_az",
            false,
        ),
    ];
    for (id, title, unit, coord, channel, anti) in plots {
        let li = if anti {
            linear7::RoadInput::AntiPhase
        } else {
            linear7::RoadInput::InPhase
        };
        let output = if coord < 7 {
            linear7::Output::Coordinate(coord)
        } else {
            let Some(p) = seat else { continue };
            linear7::Output::Point {
                x: p.position[0] - lin.params.cog_x,
                y: p.position[1] - lin.params.cog_y,
            }
        };
        let mut hl = Vec::with_capacity(f.len());
        for &fk in &f {
            let v = lin
                .transmissibility(output, li, speed, fk)
                .map_err(CliError::model(format!("7-DOF transmissibility of {id}")))?;
            let w2 = (std::f64::consts::TAU * fk).powi(2);
            // A point output is its displacement: the acceleration is −ω² times it.
            hl.push(if coord < 7 { v.norm() } else { v.norm() * w2 });
        }
        let h = if anti {
            &h_anti.h[0]
        } else {
            match in_phase.iter().position(|c| *c == channel) {
                Some(i) => &h_in.h[i],
                None => continue,
            }
        };
        let hn: Vec<f64> = h
            .iter()
            .zip(&f)
            .map(|(v, fk)| {
                let w2 = (std::f64::consts::TAU * fk).powi(2);
                if coord < 7 { v.norm() / w2 } else { v.norm() }
            })
            .collect();
        out.push(FrfPlot {
            id: format!("frf_{id}"),
            title: format!("|H| of {title}"),
            unit: unit.into(),
            f: f.clone(),
            series: vec![
                ("7-DOF".into(), "linear".into(), hl),
                ("29-body (linearised)".into(), "nonlinear".into(), hn),
            ],
        });
    }
    Ok(out)
}

fn carrier_of(topology: &trolleybus::topology::Topology, body: &str) -> &'static str {
    let mut name = body.to_string();
    loop {
        match name.as_str() {
            "front_half_axle_left" => return "fl",
            "front_half_axle_right" => return "fr",
            "rear_axle" => return "rear",
            "car_body" => return "body",
            _ => {}
        }
        match topology.joint_of(&name).and_then(|j| j.parent.clone()) {
            Some(p) => name = p,
            None => return "ground",
        }
    }
}

/// Edges (m) of the uniform box of mass `m` (kg) with the principal moments
/// `i` = [I_xx, I_yy, I_zz] (kg·m², about its centre): from I_xx = m (b² + c²)/12
/// and its two companions, a = √(6 (I_yy + I_zz − I_xx) / m) and so on; at least
/// 2 cm, so that thin rods stay visible.
pub fn box_edges(m: f64, i: [f64; 3]) -> [f64; 3] {
    let edge = |a: f64, b: f64, c: f64| (6.0 * (b + c - a) / m).max(0.0).sqrt().max(0.02);
    [
        edge(i[0], i[1], i[2]),
        edge(i[1], i[0], i[2]),
        edge(i[2], i[0], i[1]),
    ]
}

/// The 29-body model at static equilibrium and the road under each tyre track
/// at `frames` (s), as the page's `scene` block.
pub fn scene(
    tb: &trolleybus::Trolleybus,
    passage: &road::Passage,
    frames: &[f64],
) -> Result<Value> {
    let model = tb.model();
    let spec = model.spec();
    let mut sys = mbs::System::flat(model.clone());
    let y0 = tb.equilibrium_state();
    let com = sys.body_positions(&y0);
    let names = model.body_names();
    let topo = tb.topology();
    // Body frames at equilibrium: every drawn point is fixed in a body by its
    // body coordinates R0ᵀ (p − o0), which the page moves with the body's pose.
    let frames0 = sys.body_frames(&y0).map_err(CliError::model("3D scene"))?;
    let frame_of = |body: &str| names.iter().position(|n| *n == body).map(|b| frames0[b]);
    let local = |body: &str, p: [f64; 3]| -> [f64; 3] {
        match frame_of(body) {
            Some(f) => std::array::from_fn(|j| {
                (0..3)
                    .map(|i| f.rotation[i][j] * (p[i] - f.origin[i]))
                    .sum()
            }),
            None => p,
        }
    };
    let mut bodies = Vec::new();
    for (b, name) in names.iter().enumerate() {
        let Some(bs) = spec.bodies.iter().find(|s| s.name == *name) else {
            continue;
        };
        let i = [bs.inertia[0][0], bs.inertia[1][1], bs.inertia[2][2]];
        let f = frames0[b];
        bodies.push(json!({
            "name": name,
            "carrier": carrier_of(topo, name),
            "o0": f.origin,
            "r0": trolleybus::channels::bryant_angles(&f.rotation),
            "com_local": local(name, com[b]),
            "p": com[b],
            "size": box_edges(bs.mass, i),
            "mass": bs.mass,
        }));
    }
    let carrier = |body: &str| {
        if body == "ground" {
            "ground"
        } else {
            carrier_of(topo, body)
        }
    };
    let mut elements = Vec::new();
    let mut tyres = Vec::new();
    for e in &spec.elements {
        match e {
            mbs::ElementSpec::SpringDamper { name, a, b, .. }
            | mbs::ElementSpec::Bushing { name, a, b, .. } => {
                let p = sys
                    .marker_positions(
                        &[
                            (&a.body, a.marker.as_deref()),
                            (&b.body, b.marker.as_deref()),
                        ],
                        &y0,
                    )
                    .map_err(CliError::model("3D scene"))?;
                let kind = name.split('.').next().unwrap_or("element");
                elements.push(json!({
                    "name": name, "kind": kind,
                    "a": { "carrier": carrier(&a.body), "p": p[0], "body": a.body, "local": local(&a.body, p[0]) },
                    "b": { "carrier": carrier(&b.body), "p": p[1], "body": b.body, "local": local(&b.body, p[1]) },
                }));
            }
            mbs::ElementSpec::Tyre {
                name,
                wheel,
                radius,
                road_tyre,
                ..
            } => {
                let p = sys
                    .marker_position(&wheel.body, wheel.marker.as_deref(), &y0)
                    .map_err(CliError::model("3D scene"))?;
                let short = name.strip_prefix("tyre.").unwrap_or(name);
                // Drawn on the body the wheel spins on (a cylinder shows no spin).
                let hub = topo
                    .joint_of(&wheel.body)
                    .and_then(|j| j.parent.clone())
                    .unwrap_or_else(|| wheel.body.clone());
                tyres.push(json!({
                    "name": short, "road_tyre": road_tyre, "radius": radius,
                    "carrier": carrier(&wheel.body), "p": p,
                    "body": hub, "local": local(&hub, p),
                }));
            }
            _ => {}
        }
    }
    let mut roads = Vec::new();
    for (i, t) in passage.tyres().iter().enumerate() {
        let h: Vec<f64> = frames.iter().map(|&s| passage.excitation(i, s).h).collect();
        roads.push(json!({ "name": t.name, "offset": t.offset, "y": t.y, "h": h }));
    }
    // Joints at their points (vehicle frame, design position), on the child's carrier.
    let joints: Vec<Value> = topo
        .joints
        .iter()
        .map(|j| {
            let p = [j.point.x, j.point.y, j.point.z];
            json!({
                "child": j.child, "kind": j.kind.name(),
                "carrier": carrier_of(topo, &j.child),
                "p": p, "body": j.child, "local": local(&j.child, p),
            })
        })
        .collect();
    let sprung = tb.sprung_cog();
    let mut pivot = |body: &str, m: &str| sys.marker_position(body, Some(m), &y0).ok();
    Ok(json!({
        "bodies": bodies,
        "elements": elements,
        "joints": joints,
        "tyres": tyres,
        "roads": roads,
        "speed": passage.motion().state(0.0).1,
        "pivots": {
            "body": sprung,
            "fl": pivot("front_wheel_left", "centre"),
            "fr": pivot("front_wheel_right", "centre"),
            "rear": pivot("rear_axle", "centre"),
        },
    }))
}

/// A mode with its shape over the seven coordinates (rad, m; complex as
/// `[re, im]`, largest weighted component 1).
#[derive(Debug, Clone)]
pub struct SevenShape {
    /// Frequency, damping and dominant coordinate.
    pub row: study::ModeRow,
    /// A pair of real roots.
    pub overdamped: bool,
    /// Shape over [φ, θ, z, z1, z2, z3, φ3].
    pub shape: [[f64; 2]; 7],
    /// Share of the mode's kinetic energy in the joint coordinates the seven
    /// describe (car body z, roll, pitch; front half-axle travels; rear axle z,
    /// roll): near 1 for a mode of the car body or an axle, small for a local
    /// mode (a rod, the steering, a seat, lateral axle motion).
    pub visibility: f64,
    /// The 29-body shape over all joint coordinates (`[re, im]` per coordinate
    /// of the model, the left-out spins 0; same scale as `shape`); `None` for a
    /// 7-DOF mode.
    pub full: Option<Vec<[f64; 2]>>,
}

/// Phases per cycle at which a 29-body mode's body poses are computed for the
/// page (the animation interpolates between them).
pub const MODE_PHASES: usize = 12;

/// Body poses of a 29-body mode at [`MODE_PHASES`] phases φ: the state
/// q0 + Re(c·v·e^{iφ}) (v the full shape, c the complex display factor, at most
/// `cap` m or rad in any coordinate) through the forward kinematics; per phase
/// the bodies' [x, y, z, rx, ry, rz] (m, rad) in body order, rounded to 1e-7.
pub(super) fn mode_poses(
    sys: &mut mbs::System,
    y0: &[f64],
    full: &[[f64; 2]],
    c: [f64; 2],
    cap: f64,
) -> Option<Vec<Vec<f64>>> {
    let amp: Vec<[f64; 2]> = full
        .iter()
        .map(|v| [c[0] * v[0] - c[1] * v[1], c[0] * v[1] + c[1] * v[0]])
        .collect();
    let big = amp.iter().map(|a| a[0].hypot(a[1])).fold(0.0, f64::max);
    if big == 0.0 {
        return None;
    }
    let k = if big > cap { cap / big } else { 1.0 };
    let round = |x: f64| (x * 1e7).round() / 1e7;
    let mut out = Vec::with_capacity(MODE_PHASES);
    for p in 0..MODE_PHASES {
        let ph = std::f64::consts::TAU * p as f64 / MODE_PHASES as f64;
        let (sn, cs) = ph.sin_cos();
        let mut y = y0.to_vec();
        for (i, a) in amp.iter().enumerate() {
            y[i] += k * (a[0] * cs - a[1] * sn);
        }
        let frames = sys.body_frames(&y).ok()?;
        let mut row = Vec::with_capacity(6 * frames.len());
        for f in frames {
            let r = trolleybus::channels::bryant_angles(&f.rotation);
            row.extend(f.origin.iter().chain(&r).map(|&x| round(x)));
        }
        out.push(row);
    }
    Some(out)
}

/// The 29-body model's damped modes about static equilibrium (free spins, i.e.
/// coordinates without stiffness or damping, left out; rigid-body modes below
/// 1e-3 Hz left out, as `trolleybus::Trolleybus::modes` does), each projected
/// onto the seven coordinates by the Jacobian of `Trolleybus::paper_outputs` (central
/// differences, step 1e-6 m or rad: truncation ~1e-12, rounding ~1e-10).
pub fn body_modes_on_seven(tb: &trolleybus::Trolleybus) -> Result<Vec<SevenShape>> {
    let err = |e: mbs::MbsError| CliError::Model {
        context: "29-body mode shapes".into(),
        reason: e.to_string(),
    };
    let model = tb.model();
    let n = model.dof();
    let q0 = tb.equilibrium().q.clone();
    let mut sys = mbs::System::flat(model.clone());
    let lin = mbs::linearize(&mut sys, &q0).map_err(err)?;
    // The unrestrained coordinates `trolleybus` leaves out of its modes: the car
    // body's x, y and yaw, the wheels' spins, the ball-jointed rods' own spins.
    let mut spin = Vec::new();
    for j in &tb.topology().joints {
        let ks: &[usize] = match (j.kind, j.child.as_str()) {
            (trolleybus::JointKind::Bunc, "car_body") => &[0, 1, 5],
            (trolleybus::JointKind::Rev2, c) if c.contains("wheel") => &[0],
            (trolleybus::JointKind::Bsph, "drag_link") => &[0],
            (trolleybus::JointKind::Bsph, "tie_rod") => &[1],
            _ => &[],
        };
        spin.extend(
            ks.iter()
                .filter_map(|&k| model.coordinate_index(&j.child, k)),
        );
    }
    let keep: Vec<usize> = (0..n).filter(|i| !spin.contains(i)).collect();
    let reduced = lin.select(&keep);
    let modal = mbs::modal_analysis(&reduced).map_err(err)?;
    let terr = |e: trolleybus::TrolleybusError| CliError::Model {
        context: "29-body mode shapes".into(),
        reason: e.to_string(),
    };
    let mut y = tb.equilibrium_state();
    let h = 1e-6;
    let mut jac = vec![[0.0; 7]; keep.len()];
    for (c, &k) in keep.iter().enumerate() {
        let x = y[k];
        y[k] = x + h;
        let a = tb.paper_outputs(&mut sys, &y).map_err(terr)?;
        y[k] = x - h;
        let b = tb.paper_outputs(&mut sys, &y).map_err(terr)?;
        y[k] = x;
        for i in 0..7 {
            jac[c][i] = (a[i] - b[i]) / (2.0 * h);
        }
    }
    let mut out = Vec::new();
    // Reduced positions of the joint coordinates behind the seven: the car body's
    // z, roll, pitch; each front half axle's travel; the rear axle's z and roll.
    let seen: Vec<usize> = [
        ("car_body", 2),
        ("car_body", 3),
        ("car_body", 4),
        ("front_half_axle_left", 0),
        ("front_half_axle_right", 0),
        ("rear_axle", 2),
        ("rear_axle", 3),
    ]
    .iter()
    .filter_map(|&(j, k)| model.coordinate_index(j, k))
    .filter_map(|c| keep.iter().position(|&k| k == c))
    .collect();
    for m in modal.iter().filter(|m| m.frequency >= 1e-3) {
        // mbs scales the largest component of the shape to 1.
        let v = &m.shape;
        let vmax = v
            .iter()
            .map(|c| c.norm())
            .fold(0.0, f64::max)
            .max(f64::MIN_POSITIVE);
        let mut s = [[0.0; 2]; 7];
        for (c, row) in jac.iter().enumerate() {
            for i in 0..7 {
                s[i][0] += row[i] * v[c].re / vmax;
                s[i][1] += row[i] * v[c].im / vmax;
            }
        }
        // Kinetic-energy parts Re(v̄_i (M v)_i) per reduced coordinate, as
        // `trolleybus` names its modes; the share in the joint coordinates the
        // seven describe is the visibility.
        let nk = keep.len();
        let mut parts = vec![0.0; nk];
        for i in 0..nk {
            let mut mv = nalgebra::Complex::new(0.0, 0.0);
            for j in 0..nk {
                mv += v[j] * reduced.m[(i, j)];
            }
            parts[i] = (v[i].conj() * mv).re;
        }
        let total: f64 = parts.iter().sum();
        let visibility = if total > 0.0 {
            seen.iter().map(|&i| parts[i]).sum::<f64>() / total
        } else {
            0.0
        };
        out.push(SevenShape {
            row: study::ModeRow {
                frequency_hz: m.frequency,
                damped_hz: m.damped_frequency,
                damping_ratio: m.damping_ratio,
                dominant: String::new(),
            },
            overdamped: m.damped_frequency == 0.0,
            shape: s,
            visibility,
            full: Some({
                let mut full = vec![[0.0; 2]; n];
                for (c, &k) in keep.iter().enumerate() {
                    full[k] = [v[c].re / vmax, v[c].im / vmax];
                }
                full
            }),
        });
    }
    Ok(out)
}

/// The 7-DOF model's modes with their shapes.
pub fn seven_dof_modes(model: &linear7::Model) -> Vec<SevenShape> {
    model
        .modes()
        .iter()
        .map(|m| SevenShape {
            row: study::ModeRow {
                frequency_hz: m.undamped_hz,
                damped_hz: m.damped_hz,
                damping_ratio: m.damping_ratio,
                dominant: m.dominant.to_string(),
            },
            overdamped: m.overdamped,
            shape: std::array::from_fn(|i| [m.shape[i].re, m.shape[i].im]),
            visibility: 1.0,
            full: None,
        })
        .collect()
}

/// Lever arms (m) that weight the rotations in the MAC: half the front track for
/// φ and φ3 (roll moves the wheels by ±y·φ), half the wheelbase for θ.
pub(super) fn lever_arms(tb: &trolleybus::Trolleybus) -> [f64; 7] {
    let t = tb.road_tyres();
    let half_track = t.iter().map(|t| t.y.abs()).fold(0.0, f64::max).max(0.1);
    let half_base = 0.5 * t.iter().map(|t| t.offset).fold(0.0, f64::max).max(0.2);
    [half_track, half_base, 1.0, 1.0, 1.0, 1.0, half_track]
}

/// The page's 3D scene and mode data for a study whose output times are `t`,
/// with the 29-body shapes `body` ([`body_modes_on_seven`]); fills `modes.pairs` with the match by shape when the 29-body shapes line up
/// with `modes.nonlinear` (same modes, same order: frequencies within 1e-6
/// relative), else leaves it empty.
pub fn extras(
    tb: &trolleybus::Trolleybus,
    lin: &linear7::Model,
    passage: &road::Passage,
    t: road::Times<'_>,
    modes: &mut study::Modes,
    body: Vec<SevenShape>,
) -> Result<Extras> {
    let frames: Vec<f64> = frame_indices(t).iter().map(|&i| t.get(i)).collect();
    let speed = passage.motion().state(0.0).1;
    // The FRFs (a linearisation and 400 complex solves) beside the scene.
    let (scene, frf) = rayon::join(|| scene(tb, passage, &frames), || frf_plots(tb, lin, speed));
    let scene = scene?;
    let seven = seven_dof_modes(lin);
    let w = lever_arms(tb);
    let lines_up = body.len() == modes.nonlinear.len()
        && body.iter().zip(&modes.nonlinear).all(|(a, b)| {
            (a.row.frequency_hz - b.frequency_hz).abs() <= 1e-6 * b.frequency_hz.max(1e-9)
        });
    let lin_shapes: Vec<([[f64; 2]; 7], bool)> =
        seven.iter().map(|m| (m.shape, m.overdamped)).collect();
    let non_shapes: Vec<([[f64; 2]; 7], f64, bool)> = body
        .iter()
        .map(|m| (m.shape, m.visibility, m.overdamped))
        .collect();
    let pairs = study::match_modes(&lin_shapes, &non_shapes, &w);
    if lines_up {
        modes.pairs = pairs.clone();
    }
    // Shapes for display: largest weighted component 0.05 m (rotations: 0.05 m
    // at the lever arm), phase of that component zero.
    let display = |s: &[[f64; 2]; 7]| -> [[f64; 2]; 7] {
        let k = (0..7)
            .max_by(|&a, &b| {
                let n = |i: usize| (s[i][0].hypot(s[i][1])) * w[i];
                n(a).total_cmp(&n(b))
            })
            .unwrap_or(2);
        let (re, im) = (s[k][0], s[k][1]);
        let mag = re.hypot(im) * w[k];
        if mag == 0.0 {
            return [[0.0; 2]; 7];
        }
        // s · conj(s_k)/|s_k| · 0.05 / (|s_k| w_k)
        let f = 0.05 / (mag * re.hypot(im));
        std::array::from_fn(|i| {
            let (a, b) = (s[i][0], s[i][1]);
            [f * (a * re + b * im), f * (b * re - a * im)]
        })
    };
    // The complex factor `display` multiplies a shape by.
    let factor = |s: &[[f64; 2]; 7]| -> Option<[f64; 2]> {
        let k = (0..7).max_by(|&a, &b| {
            let n = |i: usize| (s[i][0].hypot(s[i][1])) * w[i];
            n(a).total_cmp(&n(b))
        })?;
        let (re, im) = (s[k][0], s[k][1]);
        let mag = re.hypot(im) * w[k];
        (mag > 0.0).then(|| {
            let f = 0.05 / (mag * re.hypot(im));
            [f * re, -f * im]
        })
    };
    let mut fk = mbs::System::flat(tb.model().clone());
    let y0 = tb.equilibrium_state();
    let mut poses_of = |m: &SevenShape| -> Option<Vec<Vec<f64>>> {
        let full = m.full.as_ref()?;
        mode_poses(&mut fk, &y0, full, factor(&m.shape)?, 0.05)
    };
    let body_poses: Vec<Option<Vec<Vec<f64>>>> = body.iter().map(&mut poses_of).collect();
    let row = |m: &SevenShape, dominant: &str, poses: Option<&Vec<Vec<f64>>>| {
        json!({
            "poses": poses,
            "frequency_hz": m.row.frequency_hz,
            "damped_hz": m.row.damped_hz,
            "damping_ratio": m.row.damping_ratio,
            "overdamped": m.overdamped,
            "dominant": dominant,
            "shape": m.shape,
            "shape_display": display(&m.shape),
            "visibility": m.visibility,
        })
    };
    let pair_rows: Vec<Value> = pairs
        .iter()
        .map(|p| {
            let l = p
                .linear
                .map(|i| row(&seven[i], &seven[i].row.dominant, None));
            let n = p.nonlinear.map(|j| {
                let dom = if lines_up {
                    modes.nonlinear[j].dominant.as_str()
                } else {
                    ""
                };
                row(&body[j], dom, body_poses[j].as_ref())
            });
            json!({ "linear": l, "nonlinear": n, "mac": p.mac })
        })
        .collect();
    Ok(Extras {
        frf: Some(frf?),
        scene: Some(scene),
        modes: Some(json!({
            "pairs": pair_rows,
            "weights": w,
            "bodies": tb.model().body_names(),
            "note": format!(
                "Each 7-DOF mode with the 29-body mode of largest MAC (shapes over φ, θ, z, z1, z2, z3, φ3; \
                 rotations weighted by lever arms {:.2} m (φ, φ3) and {:.2} m (θ)); 29-body modes whose \
                 seven-coordinate part is below {} of the largest are local and listed unmatched. \
                 Click a row to animate it: solid the 29-body mode, ghost the 7-DOF mode (largest \
                 motion 5 cm, 1.5 s per cycle).",
                w[0], w[1], study::VISIBLE_SHARE
            ),
        })),
    })
}
