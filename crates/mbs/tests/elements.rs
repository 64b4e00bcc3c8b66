//! Statics of single force elements against closed forms: bushing
//! (translation and rotation), one-sided stop with a progressive law, and a
//! gear coupling between two coordinates.

use mbs::spec::{
    BodySpec, CoordinateRef, ElementSpec, JointSpec, JointType, MarkerRef, StopTarget,
};
use mbs::{EquilibriumOptions, Law, ModelBuilder, System, static_equilibrium};

const G: f64 = 9.81;

#[test]
fn body_hanging_on_a_bushing_sags_and_tilts_as_closed_form() {
    // A free body whose bushing point is 0.3 m behind its centre of mass
    // (along −x), hung from a ground marker: it sinks by m g / k_z and pitches
    // until k_ry θ = m g d cos θ (moment of gravity about the bushing point).
    let (m, d, kz, kr) = (50.0, 0.3, 2.0e5, 4.0e3);
    let model = ModelBuilder::new("bushing")
        .ground_marker("hook", [0.0, 0.0, 1.0])
        .body(BodySpec::new("b", m, [0.0, 0.0, 1.0], [2.0, 3.0, 4.0]).marker("eye", [-d, 0.0, 1.0]))
        .joint(JointSpec::new("free", JointType::Bunc, "ground", "b").frames(None, None))
        .element(ElementSpec::Bushing {
            name: "mount".into(),
            a: MarkerRef::new("ground", "hook"),
            b: MarkerRef::new("b", "eye"),
            stiffness: [1.0e6, 1.0e6, kz],
            damping: [0.0; 3],
            rotational_stiffness: [kr, kr, kr],
            rotational_damping: [0.0; 3],
        })
        .build();
    // The marker "eye" sits at x = −d but the hook at x = 0: shift the body so they coincide.
    let model = model.unwrap();
    let mut spec = model.spec().clone();
    spec.joints[0].q0 = vec![d, 0.0, 0.0, 0.0, 0.0, 0.0];
    let model = mbs::Model::from_spec(spec).unwrap();
    let mut sys = System::flat(model);
    let q0 = sys.model().q0().to_vec();
    let eq = static_equilibrium(&mut sys, &q0, &EquilibriumOptions::default()).unwrap();
    // Pitch: solve kr θ = m g d cos θ by Newton (θ > 0: nose down about +y).
    let mut th: f64 = 0.0;
    for _ in 0..50 {
        th -= (kr * th - m * G * d * th.cos()) / (kr + m * G * d * th.sin());
    }
    let ry = eq.q[4];
    // Tolerance 1e-8 rad: equilibrium residual 1e-9·weight over k_r ≈ 1e-10.
    assert!((ry - th).abs() < 1e-8, "pitch {ry} vs {th}");
    // The eye's sag: the bushing's vertical force carries the weight.
    sys.set_contact_mode(mbs::ContactMode::State);
    let out = sys.evaluate(0.0, &eq.state()).unwrap().to_vec();
    let c = sys.model().channel_index("mount").unwrap();
    // Deflection along the hook frame's z (world z): −m g / k_z; force component m g.
    // Tolerance 1e-9 m / 1e-6 N: residual-limited.
    assert!(
        (out[c + 2].deflection + m * G / kz).abs() < 1e-9,
        "{:?}",
        out[c + 2]
    );
    assert!((out[c + 2].force + m * G).abs() < 1e-6, "{:?}", out[c + 2]);
    assert!((out[c + 4].deflection - th).abs() < 1e-8);
}

#[test]
fn mass_resting_on_a_progressive_stop_compresses_it_to_the_law() {
    let (m, k1, k2) = (200.0, 1.0e5, 5.0e7);
    let model = ModelBuilder::new("stop")
        .body(BodySpec::new("b", m, [0.0; 3], [1.0; 3]))
        .joint(JointSpec::new("slide", JointType::Pri3, "ground", "b"))
        .element(ElementSpec::Stop {
            name: "bump".into(),
            target: StopTarget::Coordinate {
                coordinate: CoordinateRef::new("slide", 0),
            },
            lower: Some(0.0),
            upper: None,
            law: Law::Polynomial {
                coefficients: vec![k1, k2],
            },
            damping: 1.0e3,
        })
        .build()
        .unwrap();
    let mut sys = System::flat(model);
    let eq = static_equilibrium(&mut sys, &[0.0], &EquilibriumOptions::default()).unwrap();
    // k1 u + k2 u² = m g, positive root.
    let u = (-k1 + (k1 * k1 + 4.0 * k2 * m * G).sqrt()) / (2.0 * k2);
    // Tolerance 1e-10 m: residual 1e-9·m g over the stop's slope ≥ 1e5 N/m.
    assert!((eq.q[0] + u).abs() < 1e-10, "{} vs {}", eq.q[0], -u);
}

#[test]
fn steering_gear_coupling_balances_as_closed_form() {
    // Column (b) held by a torsion spring k_b; a constant torque P on the drop
    // arm (a); gear δ = q_a − r q_b with stiffness k: F = −P, q_b = −r P / k_b,
    // q_a = −P / k + r q_b.
    let (p, r, k, kb) = (30.0, 0.05, 5.0e4, 200.0);
    let model = ModelBuilder::new("gear")
        .gravity([0.0; 3])
        .body(BodySpec::new("column", 5.0, [0.0; 3], [0.3, 0.3, 0.1]))
        .body(BodySpec::new("arm", 3.0, [0.0; 3], [0.05, 0.02, 0.05]))
        .joint(JointSpec::new("col", JointType::Rev3, "ground", "column"))
        .joint(JointSpec::new("arm", JointType::Rev2, "ground", "arm"))
        .element(ElementSpec::Coupling {
            name: "gear".into(),
            a: CoordinateRef::new("arm", 0),
            b: CoordinateRef::new("col", 0),
            ratio: r,
            stiffness: k,
            damping: 0.0,
        })
        .element(ElementSpec::JointSpringDamper {
            name: "hands".into(),
            coordinate: CoordinateRef::new("col", 0),
            reference: 0.0,
            preload: 0.0,
            spring: Law::linear(kb),
            damper: Law::Zero,
        })
        .element(ElementSpec::JointSpringDamper {
            name: "torque".into(),
            coordinate: CoordinateRef::new("arm", 0),
            reference: 0.0,
            preload: p,
            spring: Law::Zero,
            damper: Law::Zero,
        })
        .build()
        .unwrap();
    let mut sys = System::flat(model);
    let a = sys.model().coordinate_by_name("arm.ry").unwrap();
    let b = sys.model().coordinate_by_name("col.rz").unwrap();
    let eq = static_equilibrium(
        &mut sys,
        &[0.0, 0.0],
        &EquilibriumOptions {
            tolerance: Some(1e-10),
            ..EquilibriumOptions::default()
        },
    )
    .unwrap();
    let qb = -r * p / kb;
    let qa = -p / k + r * qb;
    // Tolerance 1e-10 rad: residual 1e-10 N·m over stiffnesses ≥ 200 N·m/rad, linear problem.
    assert!((eq.q[b] - qb).abs() < 1e-10, "{} vs {qb}", eq.q[b]);
    assert!((eq.q[a] - qa).abs() < 1e-10, "{} vs {qa}", eq.q[a]);
}
