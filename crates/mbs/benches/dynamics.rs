//! Benchmarks of one evaluation of the equations of motion (see the crate
//! README for the figures they back).
//!
//! * `rhs_chain`: full right-hand side (kinematics, RNEA bias, CRBA mass
//!   matrix, sparse LᵀL factorisation and solve) of a chain of n REV2 links:
//!   RNEA is O(n), the chain's mass matrix is dense, so CRBA is O(n²) and the
//!   factorisation O(n³) — the worst case for a tree.
//! * `inverse_dynamics_chain`: RNEA alone, O(n).
//! * `rhs_vehicle_tree`: a 29-body, 47-DOF vehicle-like tree (the topology of
//!   docs' 29-body proposal, generic numbers) with 6 spring-dampers, 16
//!   bushings and 6 tyres: the per-evaluation cost that matters for the trolleybus.
//! * `jacobian_vehicle_tree` / `jacobian_fd_vehicle_tree`: the state Jacobian
//!   for the implicit integrator, element-assembled / by finite differences.

use mbs::ode::OdeSystem;
use mbs::samples;
use mbs::spec::{BodySpec, ElementSpec, JointSpec, JointType, MarkerRef};
use mbs::{ModelBuilder, System, Workspace};

fn main() {
    divan::main();
}

#[divan::bench(args = [10, 100, 1000], sample_count = 20, sample_size = 1)]
fn rhs_chain(bencher: divan::Bencher, n: usize) {
    let model = samples::chain(n, &[JointType::Rev2], 0.1).unwrap();
    let mut sys = System::flat(model);
    let y = sys.model().initial_state();
    let mut dy = vec![0.0; y.len()];
    bencher.bench_local(|| {
        sys.rhs(0.0, divan::black_box(&y), &mut dy).unwrap();
    });
}

#[divan::bench(args = [10, 100, 1000])]
fn inverse_dynamics_chain(bencher: divan::Bencher, n: usize) {
    let model = samples::chain(n, &[JointType::Rev2], 0.1).unwrap();
    let mut ws = Workspace::new(&model);
    let q = model.q0().to_vec();
    let v = model.v0().to_vec();
    let a = vec![0.1; n];
    let mut tau = vec![0.0; n];
    bencher.bench_local(|| {
        ws.inverse_dynamics(&model, divan::black_box(&q), &v, &a, &mut tau);
    });
}

/// A vehicle-like tree with the joint counts of the 29-body proposal.
fn vehicle_tree() -> System {
    let mut b = ModelBuilder::new("vehicle-like tree");
    let body = |name: &str, m: f64, c: [f64; 3]| {
        BodySpec::new(name, m, c, [m * 0.1 + 0.01, m * 0.1 + 0.01, m * 0.1 + 0.01])
    };
    let mut car = body("car", 8000.0, [-3.6, 0.0, 1.05]);
    let mut rear = body("rear_axle", 700.0, [-5.7, 0.0, 0.47]).marker("c", [-5.7, 0.0, 0.47]);
    b = b.joint(JointSpec::new("car", JointType::Bunc, "ground", "car"));
    b = b.joint(JointSpec::new("rear", JointType::Bunc, "car", "rear_axle"));
    let mut elements = Vec::new();
    let mut bodies = Vec::new();
    for (side, y) in [("l", 0.8), ("r", -0.8)] {
        car = car
            .marker(&format!("spring_{side}"), [0.0, y, 0.95])
            .marker(&format!("rod_{side}"), [0.15, y, 0.95]);
        let axle = body(&format!("axle_{side}"), 250.0, [0.0, y, 0.47])
            .marker("spring", [0.0, y, 0.55])
            .marker("damper", [0.15, y, 0.45]);
        b = b.joint(JointSpec::new(
            &format!("axle_{side}"),
            JointType::Pri3,
            "car",
            &format!("axle_{side}"),
        ));
        bodies.push(axle);
        bodies.push(body(&format!("knuckle_{side}"), 50.0, [0.0, y * 1.1, 0.47]));
        b = b.joint(JointSpec::new(
            &format!("knuckle_{side}"),
            JointType::Rev3,
            &format!("axle_{side}"),
            &format!("knuckle_{side}"),
        ));
        bodies.push(
            body(&format!("wheel_{side}"), 60.0, [0.0, y * 1.2, 0.47])
                .marker("c", [0.0, y * 1.2, 0.47]),
        );
        b = b.joint(JointSpec::new(
            &format!("wheel_{side}"),
            JointType::Rev2,
            &format!("knuckle_{side}"),
            &format!("wheel_{side}"),
        ));
        bodies
            .push(body(&format!("rod_{side}"), 3.0, [0.15, y, 0.7]).marker("eye", [0.15, y, 0.95]));
        b = b.joint(JointSpec::new(
            &format!("rod_{side}"),
            JointType::Pri3,
            &format!("axle_{side}"),
            &format!("rod_{side}"),
        ));
        elements.push(ElementSpec::linear_spring_damper(
            &format!("spring_{side}"),
            MarkerRef::new("car", &format!("spring_{side}")),
            MarkerRef::new(&format!("axle_{side}"), "spring"),
            None,
            3.0e5,
            1.0e4,
        ));
        elements.push(bushing(
            &format!("eye_{side}"),
            MarkerRef::new("car", &format!("rod_{side}")),
            MarkerRef::new(&format!("rod_{side}"), "eye"),
        ));
        elements.push(ElementSpec::linear_tyre(
            &format!("tyre_{side}"),
            MarkerRef::new(&format!("wheel_{side}"), "c"),
            0.47,
            1.0e6,
            500.0,
            "1",
        ));
    }
    for (name, kind) in [("column", JointType::Rev3), ("drop_arm", JointType::Rev2)] {
        bodies.push(body(name, 10.0, [1.0, 0.6, 1.0]));
        b = b.joint(JointSpec::new(name, kind, "car", name));
    }
    bodies.push(body("drag_link", 12.0, [0.35, 0.75, 0.4]));
    b = b.joint(JointSpec::new(
        "drag_link",
        JointType::Bsph,
        "drop_arm",
        "drag_link",
    ));
    bodies.push(body("tie_rod", 15.0, [-0.25, 0.0, 0.4]));
    b = b.joint(JointSpec::new(
        "tie_rod",
        JointType::Bsph,
        "knuckle_l",
        "tie_rod",
    ));
    for (i, y) in [1.06, 0.74, -0.74, -1.06].iter().enumerate() {
        bodies.push(body(&format!("rw{i}"), 100.0, [-5.7, *y, 0.47]).marker("c", [-5.7, *y, 0.47]));
        b = b.joint(JointSpec::new(
            &format!("rw{i}"),
            JointType::Rev2,
            "rear_axle",
            &format!("rw{i}"),
        ));
        elements.push(ElementSpec::linear_tyre(
            &format!("rtyre{i}"),
            MarkerRef::new(&format!("rw{i}"), "c"),
            0.47,
            1.0e6,
            500.0,
            "1",
        ));
    }
    for i in 0..4 {
        let y = [0.55, -0.55, 0.3, -0.3][i];
        car = car.marker(&format!("rod{i}"), [-5.0, y, 0.35]);
        rear = rear.marker(&format!("rod{i}"), [-5.7, y, 0.3]);
        bodies.push(
            body(&format!("radius{i}"), 20.0, [-5.35, y, 0.32]).marker("end", [-5.7, y, 0.3]),
        );
        b = b.joint(JointSpec::new(
            &format!("radius{i}"),
            JointType::Uni23,
            "car",
            &format!("radius{i}"),
        ));
        elements.push(bushing(
            &format!("rodb{i}"),
            MarkerRef::new("rear_axle", &format!("rod{i}")),
            MarkerRef::new(&format!("radius{i}"), "end"),
        ));
    }
    bodies.push(body("panhard", 25.0, [-5.75, 0.0, 0.75]).marker("end", [-5.75, -0.6, 0.75]));
    b = b.joint(JointSpec::new("panhard", JointType::Rev1, "car", "panhard"));
    rear = rear.marker("panhard", [-5.75, -0.6, 0.75]);
    elements.push(bushing(
        "panhard_b",
        MarkerRef::new("rear_axle", "panhard"),
        MarkerRef::new("panhard", "end"),
    ));
    for i in 0..4 {
        let (x, y) = [(-5.58, 0.66), (-5.82, 0.66), (-5.58, -0.66), (-5.82, -0.66)][i];
        car = car
            .marker(&format!("rs{i}"), [x, y, 0.95])
            .marker(&format!("rd{i}"), [x, y, 0.95]);
        rear = rear.marker(&format!("rs{i}"), [x, y, 0.55]);
        bodies.push(body(&format!("rdamper{i}"), 3.0, [x, y, 0.7]).marker("eye", [x, y, 0.95]));
        b = b.joint(JointSpec::new(
            &format!("rdamper{i}"),
            JointType::Pri3,
            "rear_axle",
            &format!("rdamper{i}"),
        ));
        elements.push(bushing(
            &format!("reye{i}"),
            MarkerRef::new("car", &format!("rd{i}")),
            MarkerRef::new(&format!("rdamper{i}"), "eye"),
        ));
        elements.push(ElementSpec::linear_spring_damper(
            &format!("rspring{i}"),
            MarkerRef::new("car", &format!("rs{i}")),
            MarkerRef::new("rear_axle", &format!("rs{i}")),
            None,
            2.5e5,
            8.0e3,
        ));
    }
    for (name, m) in [("motor", 600.0), ("seat", 110.0)] {
        bodies.push(body(name, m, [-4.8, 0.0, 0.75]));
        b = b.joint(JointSpec::new(name, JointType::Pri3, "car", name));
    }
    b = b.body(car).body(rear);
    for body in bodies {
        b = b.body(body);
    }
    for e in elements {
        b = b.element(e);
    }
    let model = b.build().unwrap();
    assert_eq!((model.n_bodies(), model.dof()), (29, 47));
    System::flat(model)
}

fn bushing(name: &str, a: MarkerRef, b: MarkerRef) -> ElementSpec {
    ElementSpec::Bushing {
        name: name.into(),
        a,
        b,
        stiffness: [1.0e7; 3],
        damping: [1.0e3; 3],
        rotational_stiffness: [1.0e3; 3],
        rotational_damping: [10.0; 3],
    }
}

#[divan::bench]
fn rhs_vehicle_tree(bencher: divan::Bencher) {
    let mut sys = vehicle_tree();
    let mut y = sys.model().initial_state();
    for (k, v) in y.iter_mut().enumerate() {
        *v += 1e-3 * (k as f64).sin();
    }
    let mut dy = vec![0.0; y.len()];
    bencher.bench_local(|| {
        sys.rhs(0.0, divan::black_box(&y), &mut dy).unwrap();
    });
}

#[divan::bench]
fn jacobian_fd_vehicle_tree(bencher: divan::Bencher) {
    let mut sys = vehicle_tree();
    sys.set_jacobian_kind(mbs::JacobianKind::FiniteDifference);
    let y = sys.model().initial_state();
    let n = y.len();
    let mut jac = nalgebra::DMatrix::zeros(n, n);
    bencher.bench_local(|| {
        OdeSystem::jacobian(&mut sys, 0.0, divan::black_box(&y), &mut jac).unwrap();
    });
}

#[divan::bench]
fn jacobian_vehicle_tree(bencher: divan::Bencher) {
    let mut sys = vehicle_tree();
    let y = sys.model().initial_state();
    let n = y.len();
    let mut jac = nalgebra::DMatrix::zeros(n, n);
    bencher.bench_local(|| {
        OdeSystem::jacobian(&mut sys, 0.0, divan::black_box(&y), &mut jac).unwrap();
    });
}
