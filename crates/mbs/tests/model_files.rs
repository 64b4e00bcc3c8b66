//! Model files: the commented example in docs/ loads and runs; bad input gives
//! typed errors that name the offending field, never a panic.

use std::path::PathBuf;

use mbs::{
    EquilibriumOptions, MbsError, Model, ModelSpec, System, ode::Options, static_equilibrium,
};

fn example_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../docs/mbs-example-model.toml")
}

fn example_spec() -> ModelSpec {
    let text = std::fs::read_to_string(example_path()).unwrap();
    toml::from_str(&text).unwrap()
}

#[test]
fn example_model_file_loads_finds_equilibrium_and_runs_over_an_obstacle() {
    let model = Model::from_file(&example_path()).unwrap();
    assert_eq!(model.n_bodies(), 6);
    assert_eq!(model.dof(), 6);
    let weight = model.total_mass() * 9.81;
    let track = road::Track {
        name: "one obstacle II".into(),
        obstacles: vec![road::Placed {
            x: 3.0,
            lateral: road::Lateral::Both,
            shape: road::Shape::obstacle_ii(),
        }],
    };
    let passage = road::Passage::new(
        track,
        road::Motion::constant(40.0 / 3.6).unwrap(),
        vec![road::Tyre::new("1", 0.0, 0.0)],
    )
    .unwrap();
    let mut sys = System::new(model, passage).unwrap();
    let q0 = sys.model().q0().to_vec();
    let eq = static_equilibrium(&mut sys, &q0, &EquilibriumOptions::default()).unwrap();
    // At equilibrium the tyre carries the whole weight (statics of the free
    // body "vehicle + road"): tolerance = the solver's residual tolerance.
    let tyre = sys.model().channel_index("tyre").unwrap();
    let y_eq = eq.state();
    sys.set_contact_mode(mbs::ContactMode::State);
    let out = sys.evaluate(0.0, &y_eq).unwrap().to_vec();
    sys.set_contact_mode(mbs::ContactMode::Events);
    assert!(
        (out[tyre].force - weight).abs() < 1e-6 * weight,
        "tyre {} vs weight {weight}",
        out[tyre].force
    );
    // The air spring carries what is above it (chassis, column, arm) plus the
    // damper rod, whose weight reaches the chassis through the eye bushing
    // (whose z force on frame a's axes is −(rod weight): tension positive
    // convention of the element's force on b reversed).
    let spring = sys.model().channel_index("air_spring").unwrap();
    let rod = sys.model().channel_index("damper_eye").unwrap();
    let above = (2000.0 + 10.0 + 8.0) * 9.81;
    assert!(
        (out[rod + 2].force + 3.0 * 9.81).abs() < 1e-6 * above,
        "eye {}",
        out[rod + 2].force
    );
    // Tolerance 1e-6 relative: the equilibrium residual tolerance is 1e-9·weight.
    assert!(
        (-out[spring].force - above - 3.0 * 9.81).abs() < 1e-6 * above,
        "spring {}",
        out[spring].force
    );

    let times: Vec<f64> = (0..=200).map(|k| 0.01 * f64::from(k)).collect();
    let opts = Options {
        method: mbs::ode::Method::Esdirk,
        rtol: 1e-6,
        atol: 1e-8,
        ..Options::default()
    };
    let run = sys.simulate(0.0, &y_eq, &times, &opts).unwrap();
    assert_eq!(run.y.len(), times.len());
    let zs = sys.model().coordinate_by_name("heave.z").unwrap();
    let peak = run
        .y
        .iter()
        .map(|y| (y[zs] - y_eq[zs]).abs())
        .fold(0.0, f64::max);
    // Sanity window, not a reference: the chassis is excited (its peak is
    // ≈ 61 mm here: the stiff rebound damping and the bump stop, touched at
    // 72 mm compression, pass the wheel's kick on) but stays well below twice
    // the obstacle height.
    assert!(peak > 1e-3 && peak < 0.12, "chassis peak {peak}");
    let bump = sys.model().channel_index("bump_stop").unwrap();
    assert!(
        run.outputs.iter().any(|o| o[bump].force > 0.0),
        "the bump stop is reached"
    );
    assert!(run.outputs.iter().flatten().all(|c| c.force.is_finite()));
    eprintln!(
        "example: peak {peak} m, events {}, stats {:?}",
        run.events.len(),
        run.stats
    );
}

#[test]
fn json_and_toml_describe_the_same_model() {
    let spec = example_spec();
    let json = serde_json::to_string_pretty(&spec).unwrap();
    let from_json = Model::from_json_str(&json).unwrap();
    let from_toml = Model::from_file(&example_path()).unwrap();
    assert_eq!(from_json.coordinate_names(), from_toml.coordinate_names());
    assert_eq!(from_json.channel_names(), from_toml.channel_names());
    assert_eq!(from_json.spec(), from_toml.spec());
}

fn err_of(spec: ModelSpec) -> String {
    match Model::from_spec(spec) {
        Ok(_) => panic!("expected an error"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_inertia_and_mass_name_the_field() {
    let mut s = example_spec();
    s.bodies[3].inertia = [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]];
    let e = err_of(s);
    assert!(
        e.starts_with("bodies[3].inertia: not positive definite"),
        "{e}"
    );

    let mut s = example_spec();
    s.bodies[1].inertia = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 3.0]];
    let e = err_of(s);
    assert!(
        e.starts_with("bodies[1].inertia") && e.contains("triangle"),
        "{e}"
    );

    let mut s = example_spec();
    s.bodies[0].mass = 0.0;
    assert!(err_of(s).starts_with("bodies[0].mass: must be positive"));
}

#[test]
fn unknown_names_cycles_and_tables_are_typed_errors() {
    let mut s = example_spec();
    s.joints[1].parent = "chasis".into();
    match Model::from_spec(s) {
        Err(MbsError::UnknownName { path, name, .. }) => {
            assert_eq!(path, "joints[1].parent");
            assert_eq!(name, "chasis");
        }
        other => panic!("{other:?}"),
    }

    let mut s = example_spec();
    if let mbs::ElementSpec::SpringDamper { b, .. } = &mut s.elements[0] {
        b.marker = Some("nowhere".into());
    }
    let e = err_of(s);
    assert!(
        e.contains("elements[0].b.marker") && e.contains("nowhere"),
        "{e}"
    );

    // A cycle: chassis hangs from the axle, which hangs from the chassis.
    let mut s = example_spec();
    s.joints[0].parent = "axle".into();
    match Model::from_spec(s) {
        Err(MbsError::Topology { message }) => assert!(message.contains("cycle"), "{message}"),
        other => panic!("{other:?}"),
    }

    // A body with two joints.
    let mut s = example_spec();
    let mut extra = s.joints[2].clone();
    extra.name = "second".into();
    s.joints.push(extra);
    assert!(matches!(
        Model::from_spec(s),
        Err(MbsError::Topology { .. })
    ));

    // A table with non-increasing x names the element's field.
    let mut s = example_spec();
    if let mbs::ElementSpec::Tyre { stiffness, .. } = &mut s.elements[7] {
        *stiffness = mbs::Law::table(
            vec![0.0, 0.02, 0.01],
            vec![0.0, 1.0, 2.0],
            mbs::Interpolation::Linear,
            mbs::Extrapolation::Linear,
        );
    }
    let e = err_of(s);
    assert!(
        e.starts_with("elements[7].stiffness: x must be strictly increasing"),
        "{e}"
    );
}

#[test]
fn parse_errors_name_the_file_and_field() {
    let text = std::fs::read_to_string(example_path())
        .unwrap()
        .replace("mass = 250.0", "mas = 250.0");
    match Model::from_toml_str(&text) {
        Err(MbsError::Parse { message, .. }) => assert!(message.contains("mas"), "{message}"),
        other => panic!("{other:?}"),
    }
    // A misspelt element field is rejected, not ignored.
    let text = std::fs::read_to_string(example_path())
        .unwrap()
        .replace("damping = 400.0", "dampin = 400.0");
    match Model::from_toml_str(&text) {
        Err(MbsError::Parse { message, .. }) => assert!(message.contains("dampin"), "{message}"),
        other => panic!("{other:?}"),
    }
    let missing = Model::from_file(std::path::Path::new("/nonexistent/model.toml"));
    assert!(matches!(missing, Err(MbsError::Io { .. })));
}

#[test]
fn table_extrapolation_error_names_element_and_time() {
    let mut s = example_spec();
    if let mbs::ElementSpec::Tyre { stiffness, .. } = &mut s.elements[7] {
        *stiffness = mbs::Law::table(
            vec![0.0, 0.001],
            vec![0.0, 1000.0],
            mbs::Interpolation::Linear,
            mbs::Extrapolation::Error,
        );
    }
    let model = Model::from_spec(s).unwrap();
    let mut sys = System::flat(model);
    // Design position sinks under gravity: the tyre deflection leaves the table.
    let y0 = sys.model().initial_state();
    let mut y = y0.clone();
    y[0] = -0.05;
    let mut dy = vec![0.0; y.len()];
    match sys.rhs(1.25, &y, &mut dy) {
        Err(MbsError::Element { element, time, .. }) => {
            assert_eq!(element, "tyre");
            assert!((time - 1.25).abs() < 1e-15);
        }
        other => panic!("{other:?}"),
    }
    // A non-finite state is an error with the time, not a panic.
    y[0] = f64::NAN;
    assert!(matches!(
        sys.rhs(2.0, &y, &mut dy),
        Err(MbsError::NonFinite { .. })
    ));
}

#[test]
fn marker_positions_equal_one_marker_position_each_and_name_bad_markers() {
    // One kinematics pass for many markers against a pass per marker, at a
    // displaced, moving state: the same arithmetic, so equal to round-off
    // (bound 1e-12 m on positions of order 1 m).
    let mut sys = System::flat(Model::from_file(&example_path()).unwrap());
    let n = sys.model().dof();
    let mut y: Vec<f64> = sys.model().q0().to_vec();
    for (k, q) in y.iter_mut().enumerate() {
        *q += 0.01 * (k as f64 + 1.0);
    }
    y.extend((0..n).map(|k| 0.1 * k as f64));
    let markers = [
        ("chassis", Some("spring_top")),
        ("axle", Some("damper_seat")),
        ("wheel", Some("centre")),
        ("wheel", None),
    ];
    let all = sys.marker_positions(&markers, &y).unwrap();
    assert_eq!(all.len(), markers.len());
    for (&(body, marker), p) in markers.iter().zip(&all) {
        let one = sys.marker_position(body, marker, &y).unwrap();
        for i in 0..3 {
            assert!(
                (one[i] - p[i]).abs() <= 1e-12,
                "{body}/{marker:?}: {one:?} vs {p:?}"
            );
        }
    }
    let err = sys
        .marker_positions(
            &[("chassis", Some("spring_top")), ("axle", Some("nope"))],
            &y,
        )
        .unwrap_err();
    assert!(err.to_string().contains("nope"), "{err}");
}
