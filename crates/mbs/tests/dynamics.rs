//! Mass matrix, inverse and forward dynamics of random trees against
//! independent computations.

use mbs::spec::{BodySpec, JointSpec, JointType, ModelSpec};
use mbs::{Model, Workspace};
use nalgebra::DMatrix;
use proptest::prelude::*;

const KINDS: [JointType; 11] = [
    JointType::Bunc,
    JointType::Bsph,
    JointType::Uni12,
    JointType::Uni23,
    JointType::Pri1,
    JointType::Pri2,
    JointType::Pri3,
    JointType::Rev1,
    JointType::Rev2,
    JointType::Rev3,
    JointType::Fixed,
];

/// A random tree: body k hangs from a random earlier body (or the ground),
/// with random joint type, frames, mass, centre of mass and a random SPD
/// inertia with products (built as R·diag·Rᵀ with a triangle-valid diagonal).
fn random_tree(seed: &[f64], parents: &[usize], kinds: &[usize]) -> Model {
    let mut spec = ModelSpec::default();
    let mut s = seed.iter().cycle();
    let mut next = move || *s.next().unwrap_or(&0.3);
    for (k, (&p, &kind)) in parents.iter().zip(kinds).enumerate() {
        let a = 1.0 + next();
        let b = 1.0 + next();
        // Strictly inside the triangle inequality whatever a and b: |a − b| < c < a + b
        // (c = (a + b)·u alone let a exceed b + c, e.g. a 1.97, b 1.01, c 0.94).
        let c = (a - b).abs() + 2.0 * a.min(b) * (0.1 + 0.8 * next());
        let r = mbs::spatial::bryant(&[next() * 3.0, next() * 3.0, next() * 3.0]);
        let i =
            r * nalgebra::Matrix3::from_diagonal(&nalgebra::Vector3::new(a, b, c)) * r.transpose();
        let mut inertia = [[0.0; 3]; 3];
        for (row, ir) in inertia.iter_mut().enumerate() {
            for (col, v) in ir.iter_mut().enumerate() {
                *v = 0.5 * (i[(row, col)] + i[(col, row)]);
            }
        }
        let name = format!("b{k}");
        let body = BodySpec::new(
            &name,
            0.5 + 3.0 * next(),
            [next() - 0.5, next() - 0.5, next() - 0.5],
            [1.0; 3],
        )
        .inertia(inertia)
        .marker_frame(
            "m",
            [next() - 0.5, next() - 0.5, next() - 0.5],
            [next(), next(), next()],
        );
        spec.bodies.push(body);
        let parent = if k == 0 {
            "ground".to_string()
        } else {
            format!("b{}", p % k)
        };
        let mut j = JointSpec::new(&format!("j{k}"), KINDS[kind % KINDS.len()], &parent, &name);
        if k > 0 {
            j = j.frames(Some("m"), Some("m"));
        }
        spec.joints.push(j);
    }
    Model::from_spec(spec).expect("random tree is valid")
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    #[test]
    fn mass_matrix_is_spd_and_matches_kinetic_energy_and_rnea(
        seed in prop::collection::vec(0.0f64..1.0, 40),
        parents in prop::collection::vec(0usize..100, 1..9),
        kinds in prop::collection::vec(0usize..11, 9),
        qs in prop::collection::vec(-1.2f64..1.2, 60),
        vs in prop::collection::vec(-2.0f64..2.0, 60),
    ) {
        let model = random_tree(&seed, &parents, &kinds);
        let n = model.dof();
        prop_assume!(n > 0);
        let q: Vec<f64> = qs[..n].to_vec();
        let v: Vec<f64> = vs[..n].to_vec();
        let mut ws = Workspace::new(&model);
        let h = ws.mass_matrix(&model, &q);
        let scale = h.amax();
        // Symmetric to rounding (it is filled symmetrically, so exactly).
        prop_assert!((&h - h.transpose()).amax() <= 1e-14 * scale);
        // Positive definite: nalgebra's dense Cholesky must succeed.
        prop_assert!(h.clone().cholesky().is_some());
        // ½ vᵀ H v equals the kinetic energy summed body by body from the
        // recursive velocities (different code path: SpatialInertia·v per body).
        let zero = vec![0.0; n];
        let mut tau = vec![0.0; n];
        ws.inverse_dynamics(&model, &q, &v, &zero, &mut tau);
        let ke = ws.kinetic_energy();
        let vv = nalgebra::DVector::from_vec(v.clone());
        let ke_h = 0.5 * (vv.transpose() * &h * &vv)[(0, 0)];
        // Tolerance 1e-11 relative: O(n) roundings of O(10) quantities.
        prop_assert!((ke - ke_h).abs() <= 1e-11 * (1.0 + ke.abs()), "KE {} vs {}", ke, ke_h);
        // Column j of H from inverse dynamics: τ(q, 0, e_j) − τ(q, 0, 0) (RNEA, not CRBA).
        let mut t0 = vec![0.0; n];
        ws.inverse_dynamics(&model, &q, &zero, &zero, &mut t0);
        let mut hcol = DMatrix::zeros(n, n);
        for j in 0..n {
            let mut e = vec![0.0; n];
            e[j] = 1.0;
            let mut t = vec![0.0; n];
            ws.inverse_dynamics(&model, &q, &zero, &e, &mut t);
            for i in 0..n {
                hcol[(i, j)] = t[i] - t0[i];
            }
        }
        // Tolerance 1e-11 relative to the largest entry: cancellation in τ(e_j) − τ(0) with gravity terms O(100).
        prop_assert!((&hcol - &h).amax() <= 1e-11 * (scale + 100.0));
    }

    #[test]
    fn forward_and_inverse_dynamics_round_trip(
        seed in prop::collection::vec(0.0f64..1.0, 40),
        parents in prop::collection::vec(0usize..100, 1..9),
        kinds in prop::collection::vec(0usize..11, 9),
        qs in prop::collection::vec(-1.2f64..1.2, 60),
        vs in prop::collection::vec(-2.0f64..2.0, 60),
        ts in prop::collection::vec(-5.0f64..5.0, 60),
    ) {
        let model = random_tree(&seed, &parents, &kinds);
        let n = model.dof();
        prop_assume!(n > 0);
        let (q, v, tau) = (&qs[..n], &vs[..n], &ts[..n]);
        let mut ws = Workspace::new(&model);
        let mut qdd = vec![0.0; n];
        ws.forward_dynamics(&model, q, v, tau, &mut qdd).expect("SPD");
        let mut back = vec![0.0; n];
        ws.inverse_dynamics(&model, q, v, &qdd, &mut back);
        // The sparse LᵀL solve against RNEA: residual relative to the forces
        // involved (gravity O(10·m), τ O(5)), 1e-9 allows a condition number ~1e6.
        for k in 0..n {
            prop_assert!((back[k] - tau[k]).abs() <= 1e-9 * (1.0 + 100.0), "{} vs {}", back[k], tau[k]);
        }
        // And the accelerations agree with nalgebra's dense Cholesky solve of H q̈ = τ − C.
        let h = ws.mass_matrix(&model, q);
        let zero = vec![0.0; n];
        let mut c = vec![0.0; n];
        ws.inverse_dynamics(&model, q, v, &zero, &mut c);
        let rhs = nalgebra::DVector::from_iterator(n, (0..n).map(|k| tau[k] - c[k]));
        let dense = h.clone().cholesky().expect("SPD").solve(&rhs);
        let amax = dense.amax().max(1.0);
        for k in 0..n {
            // Tolerance 1e-8 relative: both solves are backward stable, cond(H) up to ~1e6 here.
            prop_assert!((dense[k] - qdd[k]).abs() <= 1e-8 * amax);
        }
    }
}

#[test]
fn free_falling_body_accelerates_at_g() {
    let model = mbs::samples::free_body(2.0, [1.0, 2.0, 2.5], [0.0; 3]).unwrap();
    // free_body has no gravity; build one with gravity from its spec.
    let mut spec = model.spec().clone();
    spec.gravity = [0.0, 0.0, -9.81];
    let model = Model::from_spec(spec).unwrap();
    let mut ws = Workspace::new(&model);
    let mut qdd = vec![0.0; 6];
    ws.forward_dynamics(&model, &[0.0; 6], &[0.0; 6], &[0.0; 6], &mut qdd)
        .unwrap();
    // Exact up to rounding.
    assert!((qdd[2] + 9.81).abs() < 1e-12);
    for k in [0, 1, 3, 4, 5] {
        assert!(qdd[k].abs() < 1e-12);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]
    /// The recursive velocities against central differences of the recursive
    /// positions: an independent check of the freedom axes S.
    #[test]
    fn recursive_velocities_match_differentiated_positions(
        seed in prop::collection::vec(0.0f64..1.0, 40),
        parents in prop::collection::vec(0usize..100, 1..8),
        kinds in prop::collection::vec(0usize..11, 8),
        qs in prop::collection::vec(-1.2f64..1.2, 50),
        vs in prop::collection::vec(-2.0f64..2.0, 50),
    ) {
        let model = random_tree(&seed, &parents, &kinds);
        let n = model.dof();
        prop_assume!(n > 0);
        let (q, v) = (&qs[..n], &vs[..n]);
        let mut ws = Workspace::new(&model);
        let zero = vec![0.0; n];
        let mut tau = vec![0.0; n];
        ws.inverse_dynamics(&model, q, v, &zero, &mut tau);
        let vel: Vec<_> = (0..model.n_bodies()).map(|b| ws.body_spatial_velocity(b)).collect();
        let h = 1e-6;
        let qp: Vec<f64> = q.iter().zip(v).map(|(a, b)| a + h * b).collect();
        let qm: Vec<f64> = q.iter().zip(v).map(|(a, b)| a - h * b).collect();
        ws.inverse_dynamics(&model, &qp, &zero, &zero, &mut tau);
        let (pp, rp): (Vec<_>, Vec<_>) = (0..model.n_bodies()).map(|b| (ws.body_origin(b), ws.body_rotation(b))).unzip();
        ws.inverse_dynamics(&model, &qm, &zero, &zero, &mut tau);
        for b in 0..model.n_bodies() {
            let pm = ws.body_origin(b);
            let rm = ws.body_rotation(b);
            let p0 = nalgebra::Vector3::new(0.5 * (pp[b][0] + pm[0]), 0.5 * (pp[b][1] + pm[1]), 0.5 * (pp[b][2] + pm[2]));
            let dp = nalgebra::Vector3::new(pp[b][0] - pm[0], pp[b][1] - pm[1], pp[b][2] - pm[2]) / (2.0 * h);
            // Ṙ Rᵀ = [ω]×.
            let rr = 0.5 * (rp[b] + rm);
            let w = (rp[b] - rm) / (2.0 * h) * rr.transpose();
            let omega = nalgebra::Vector3::new(w[(2, 1)] - w[(1, 2)], w[(0, 2)] - w[(2, 0)], w[(1, 0)] - w[(0, 1)]) * 0.5;
            // Tolerance 1e-6: central-difference truncation O(h²·|q̈-like terms|) ~ 1e-11 plus rounding ε/h ~ 1e-10, velocities O(10).
            prop_assert!((omega - vel[b].ang).norm() < 1e-6, "ω {omega} vs {}", vel[b].ang);
            let v_origin = vel[b].velocity_at(&p0);
            prop_assert!((dp - v_origin).norm() < 1e-6, "v {dp} vs {v_origin}");
        }
    }
}
