//! `System::body_frames` against closed-form poses of a small chain.

use mbs::spec::{BodySpec, JointSpec, JointType, MarkerSpec, ModelSpec};
use mbs::{Model, System};

/// ground —Pri3→ a —Rev1→ b (at a's marker `hinge`) —Rev2→ c (at b's origin).
fn chain() -> Model {
    let mut spec = ModelSpec::default();
    let mut a = BodySpec::new("a", 2.0, [0.1, 0.0, 0.0], [1.0; 3]);
    a.markers.push(MarkerSpec::new("hinge", [0.5, -0.2, 0.3]));
    spec.bodies.push(a);
    let mut b = BodySpec::new("b", 1.0, [0.0, 0.2, 0.0], [1.0; 3]);
    b.markers.push(MarkerSpec::new("tip", [0.0, 0.4, 0.1]));
    spec.bodies.push(b);
    spec.bodies
        .push(BodySpec::new("c", 1.0, [0.0, 0.0, -0.1], [1.0; 3]));
    spec.joints
        .push(JointSpec::new("ja", JointType::Pri3, "ground", "a"));
    spec.joints
        .push(JointSpec::new("jb", JointType::Rev1, "a", "b").frames(Some("hinge"), None));
    spec.joints
        .push(JointSpec::new("jc", JointType::Rev2, "b", "c"));
    Model::from_spec(spec).expect("valid chain")
}

fn rx(a: f64) -> [[f64; 3]; 3] {
    let (s, c) = a.sin_cos();
    [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]
}

fn ry(a: f64) -> [[f64; 3]; 3] {
    let (s, c) = a.sin_cos();
    [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]
}

fn mul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum()))
}

#[test]
fn body_frames_are_the_chains_closed_form_poses() {
    let model = chain();
    assert_eq!(model.dof(), 3);
    let mut sys = System::flat(model);
    let (z, qb, qc) = (0.37, 0.8, -1.3);
    let y = [z, qb, qc, 0.0, 0.0, 0.0];
    let f = sys.body_frames(&y).unwrap();
    let names = sys
        .model()
        .body_names()
        .iter()
        .map(|s| s.to_string())
        .collect::<Vec<_>>();
    let at = |n: &str| &f[names.iter().position(|m| m == n).unwrap()];
    // a: translated by z along the world z axis, not rotated; b: at a's hinge,
    // rotated by qb about x; c: at b's origin, rotated by Rx(qb)·Ry(qc).
    let want = [
        ("a", [0.0, 0.0, z], rx(0.0)),
        ("b", [0.5, -0.2, 0.3 + z], rx(qb)),
        ("c", [0.5, -0.2, 0.3 + z], mul(&rx(qb), &ry(qc))),
    ];
    // Closed forms of a few sines and products: rounding only.
    let tol = 1e-14;
    for (n, o, r) in want {
        let (go, gr) = (at(n).origin, at(n).rotation);
        for i in 0..3 {
            assert!((go[i] - o[i]).abs() < tol, "{n} origin {go:?} vs {o:?}");
            for j in 0..3 {
                assert!((gr[i][j] - r[i][j]).abs() < tol, "{n} R {gr:?} vs {r:?}");
            }
        }
    }
    // A marker is at origin + R·p (the marker API's own kinematics).
    let tip = sys.marker_position("b", Some("tip"), &y).unwrap();
    let (o, r) = (at("b").origin, at("b").rotation);
    for i in 0..3 {
        let p = o[i] + r[i][1] * 0.4 + r[i][2] * 0.1;
        assert!((p - tip[i]).abs() < tol, "{p} vs {}", tip[i]);
    }
    assert!(sys.body_frames(&y[..4]).is_err());
}
