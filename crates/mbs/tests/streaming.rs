//! Streamed runs (`ode::integrate_with`, `System::simulate_into`): the samples a
//! sink receives are those a collected run reports, their contact flags and
//! forces follow the closed-form ballistic flight of a mass thrown off a tyre,
//! and a sink that refuses a sample ends the run with its own error.

use mbs::ode::{self, Method, OdeError, OdeSystem, Options};
use mbs::{BodySpec, ElementSpec, JointSpec, JointType, MarkerRef, Model, ModelBuilder, System};

const M: f64 = 500.0; // kg
const K: f64 = 1.0e6; // N/m
const R: f64 = 0.5; // m
const G: f64 = 9.81;

/// A mass one radius above the flat road, thrown up at `v0` (m/s).
fn thrown_mass(v0: f64) -> Model {
    let mut joint = JointSpec::new("heave", JointType::Pri3, "ground", "wheel");
    joint.v0 = vec![v0];
    ModelBuilder::new("thrown mass")
        .body(
            BodySpec::new("wheel", M, [0.0, 0.0, R], [10.0, 10.0, 10.0])
                .marker("centre", [0.0, 0.0, R]),
        )
        .joint(joint)
        .element(ElementSpec::linear_tyre(
            "tyre",
            MarkerRef::new("wheel", "centre"),
            R,
            K,
            2000.0,
            "1",
        ))
        .build()
        .unwrap()
}

fn tight() -> Options {
    Options {
        method: Method::Dopri5,
        rtol: 1e-11,
        atol: 1e-12,
        ..Options::default()
    }
}

#[test]
fn a_streamed_run_hands_over_the_samples_of_the_collected_run() {
    let model = thrown_mass(0.3);
    let times: Vec<f64> = (0..=400).map(|k| k as f64 * 0.001).collect();
    let y0 = model.initial_state();
    let run = System::flat(model.clone())
        .simulate(0.0, &y0, &times, &tight())
        .unwrap();
    let mut seen = Vec::new();
    let summary = System::flat(model.clone())
        .simulate_into(0.0, &y0, &times, &tight(), |_, s| {
            seen.push((s.t, s.y.to_vec(), s.outputs[0].force, s.contact[0]));
            Ok::<(), mbs::MbsError>(())
        })
        .unwrap();
    assert_eq!(seen.len(), run.t.len());
    assert_eq!(summary.events.len(), run.events.len());
    assert!(run.events.len() >= 2, "the mass must fly and land");
    for (k, (t, y, f, c)) in seen.iter().enumerate() {
        // Both routes run the same arithmetic; 1e-15 relative only allows for
        // nothing at all but states the intent without comparing floats exactly.
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-15 * a.abs().max(b.abs()).max(1e-300);
        assert!(close(*t, run.t[k]));
        assert!(y.iter().zip(&run.y[k]).all(|(a, b)| close(*a, *b)));
        assert!(close(*f, run.outputs[k][0].force));
        assert_eq!(*c, run.contact[k][0]);
    }
}

#[test]
fn streamed_contact_flags_follow_the_ballistic_flight() {
    // Thrown up at v0 from exact contact: in the air from t = 0 to 2 v0 / g.
    let v0 = 0.3;
    let t_land = 2.0 * v0 / G;
    let model = thrown_mass(v0);
    let times: Vec<f64> = (0..=100).map(|k| k as f64 * 0.001).collect();
    let mut checked = 0;
    System::flat(model.clone())
        .simulate_into(0.0, &model.initial_state(), &times, &tight(), |_, s| {
            // 1e-6 s keeps clear of the located event times (1e-12 s accurate).
            if s.t > 1e-6 && s.t < t_land - 1e-6 {
                assert!(!s.contact[0], "t = {}: in contact during the flight", s.t);
                assert!(s.outputs[0].force.abs() < 1e-12, "force in flight");
                // Ballistic height: v0 t − g t²/2, to the run's 1e-11 tolerance
                // (1e-9 m bounds the global error with margin).
                let z = v0 * s.t - 0.5 * G * s.t * s.t;
                assert!(
                    (s.y[0] - z).abs() < 1e-9,
                    "t = {}: z = {}, want {z}",
                    s.t,
                    s.y[0]
                );
                checked += 1;
            } else if s.t > t_land + 1e-6 {
                assert!(s.contact[0], "t = {}: not back on the road", s.t);
            }
            Ok::<(), mbs::MbsError>(())
        })
        .unwrap();
    assert!(checked > 50, "only {checked} samples in flight");
}

#[derive(Debug, PartialEq)]
struct Refused(f64);

impl From<mbs::MbsError> for Refused {
    fn from(_: mbs::MbsError) -> Self {
        Refused(f64::NAN)
    }
}

#[test]
fn a_sink_that_refuses_a_sample_ends_the_run_with_its_own_error() {
    let model = thrown_mass(0.0);
    let times: Vec<f64> = (0..=1000).map(|k| k as f64 * 0.001).collect();
    let mut count = 0;
    let r = System::flat(model.clone()).simulate_into(
        0.0,
        &model.initial_state(),
        &times,
        &tight(),
        |_, s| {
            count += 1;
            if s.t >= 0.1 {
                Err(Refused(s.t))
            } else {
                Ok(())
            }
        },
    );
    match r {
        Err(Refused(t)) => assert!((t - 0.1).abs() < 1e-12, "refused at {t}"),
        Ok(_) => panic!("the run went on after the sink refused"),
    }
    // Samples 0, 0.001, …, 0.1: nothing after the refusal.
    assert_eq!(count, 101);
}

/// y' = −y.
struct Decay;

impl OdeSystem for Decay {
    type Error = String;
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), String> {
        dy[0] = -y[0];
        Ok(())
    }
}

#[test]
fn integrate_with_streams_in_time_order_and_stops_at_a_refusal() {
    let times: Vec<f64> = (0..=50).map(|k| k as f64 * 0.02).collect();
    for method in [Method::Dopri5, Method::Esdirk, Method::Bdf] {
        let opts = Options {
            method,
            rtol: 1e-9,
            atol: 1e-12,
            ..Options::default()
        };
        let mut got = Vec::new();
        ode::integrate_with(&mut Decay, 0.0, &[1.0], &times, &[], &opts, |_, t, y, _| {
            got.push((t, y[0]));
            Ok(())
        })
        .unwrap();
        assert_eq!(got.len(), times.len());
        for ((t, y), want) in got.iter().zip(&times) {
            assert!((t - want).abs() < 1e-15);
            // rtol 1e-9: global error a few times that over one time constant.
            assert!((y - (-t).exp()).abs() < 1e-8, "{method:?} t = {t}");
        }
        let r = ode::integrate_with(&mut Decay, 0.0, &[1.0], &times, &[], &opts, |_, t, _, _| {
            if t > 0.5 {
                Err(format!("full at {t}"))
            } else {
                Ok(())
            }
        });
        match r {
            Err(OdeError::Output { t, source }) => {
                assert!((t - 0.52).abs() < 1e-12, "{method:?}: refused at {t}");
                assert!(source.starts_with("full at"));
            }
            other => panic!("{method:?}: {other:?}"),
        }
    }
}
