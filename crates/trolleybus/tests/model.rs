//! The assembled 47-DOF model: counts, static equilibrium, variants, modes
//! against the derived 7-DOF set.

use trolleybus::seven;
use trolleybus::{Trolleybus, Variant, VehicleData};

fn data() -> VehicleData {
    VehicleData::skoda_21tr().expect("reference data")
}

fn nonlinear() -> Trolleybus {
    Trolleybus::build(&data(), Variant::Nonlinear).expect("build")
}

#[test]
fn model_has_29_bodies_29_joints_47_dof_and_the_paper_joint_types() {
    let tb = nonlinear();
    let m = tb.model();
    assert_eq!(m.n_bodies(), 29);
    assert_eq!(m.joints().len(), 29);
    assert_eq!(m.dof(), 47);
    let count = |t: mbs::JointType| m.joints().iter().filter(|(_, k)| *k == t).count();
    use mbs::JointType::*;
    assert_eq!(
        [
            count(Bunc),
            count(Bsph),
            count(Uni23),
            count(Pri3),
            count(Rev1),
            count(Rev2),
            count(Rev3)
        ],
        [2, 2, 4, 10, 1, 7, 3]
    );
}

#[test]
fn static_equilibrium_tyres_carry_the_weight_and_axle_loads_meet_the_targets() {
    let d = data();
    let tb = nonlinear();
    let eq = tb.equilibrium();
    let w = d.total_mass() * d.gravity;
    // The residual is ≤ 1e-11·W on every generalised force, the car body's
    // vertical one being exactly ΣF_tyre − W: 1e-9 relative is the bound.
    assert!(
        (eq.tyre_force_sum() - w).abs() < 1e-9 * w,
        "{} vs {w}",
        eq.tyre_force_sum()
    );
    // The sheet's targets 4 000 / 6 950 kg within the 2 %.
    assert!(
        (eq.front_axle_load - 4000.0).abs() < 0.02 * 4000.0,
        "{}",
        eq.front_axle_load
    );
    assert!(
        (eq.rear_axle_load - 6950.0).abs() < 0.02 * 6950.0,
        "{}",
        eq.rear_axle_load
    );
    // Every tyre is loaded and every spring within its stops.
    for (n, delta, f) in &eq.tyres {
        assert!(*delta > 0.0 && *f > 0.0, "tyre {n}");
    }
    for (n, x, _) in &eq.air_springs {
        assert!(x.abs() < 0.02, "air spring {n} at {x} m");
    }
}

#[test]
fn lumped_statics_agree_with_the_multibody_statics() {
    // Two different models of the same vehicle: the 4-body lumped statics of
    // `seven` and the 29-body tree on `mbs`. The tree's rods, bushings and
    // mounts carry little vertical load, so tyre loads should agree to 1 %
    // (rod halves sit at their ends in the lumping, which shifts load by
    // a few tens of newtons per tyre).
    let d = data();
    let tb = nonlinear();
    let lumped = seven::derive(&d).expect("derive");
    for ((n, _, f), (_, _, f7, _)) in tb.equilibrium().tyres.iter().zip(&lumped.statics.tyres) {
        assert!((f - f7).abs() < 0.01 * f7, "tyre {n}: {f} vs {f7}");
    }
}

#[test]
fn linear_variant_keeps_the_nonlinear_equilibrium() {
    let d = data();
    let nl = nonlinear();
    let lin = Trolleybus::build(&d, Variant::Linear).expect("linear");
    // Tangent laws pass through the equilibrium forces, so the linear model's
    // equilibrium is the same; 1e-6 relative allows for the Newton tolerance
    // (1e-11 W) divided by the smallest stiffness.
    for ((n, _, f), (_, _, fl)) in nl.equilibrium().tyres.iter().zip(&lin.equilibrium().tyres) {
        assert!((f - fl).abs() < 1e-6 * f, "tyre {n}: {f} vs {fl}");
    }
}

/// In the 47-DOF model: the lowest mode (above 0.05 Hz) whose largest body share,
/// over 0.3, is bounce, pitch, roll respectively.
fn body_modes(modes: &[trolleybus::BodyMode]) -> [trolleybus::BodyMode; 3] {
    let mut out: [Option<trolleybus::BodyMode>; 3] = [None, None, None];
    for m in modes.iter().filter(|m| m.frequency >= 0.05) {
        let (k, v) = m
            .body_share
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .map(|(k, v)| (k, *v))
            .expect("three shares");
        if v > 0.3 && out[k].is_none() {
            out[k] = Some(m.clone());
        }
    }
    out.map(|m| m.expect("a bounce, a pitch and a roll mode"))
}

#[test]
fn three_lowest_body_modes_match_the_7dof_model_within_5_percent() {
    let d = data();
    let lin = Trolleybus::build(&d, Variant::Linear).expect("linear");
    let modes = lin.undamped_modes().expect("modes");
    let p = seven::derive(&d).expect("derive").params;
    let (f7, v7) = seven::modes_7(&p).expect("7-DOF modes");
    // In the 7-DOF model the body modes are the three lowest; classify each by
    // its dominant body coordinate (q = [φ, θ, z, …]).
    let m7 = linear7::assemble::assemble(&p).m;
    let mut seven_body = [f64::NAN; 3]; // [bounce, pitch, roll]
    for c in 0..3 {
        let v = v7.column(c);
        let e = |i: usize| (0..7).map(|j| v[i] * m7[i][j] * v[j]).sum::<f64>();
        let (ez, et, ep) = (e(2), e(1), e(0));
        let k = if ez >= et && ez >= ep {
            0
        } else if et >= ep {
            1
        } else {
            2
        };
        seven_body[k] = f7[c];
    }
    let mbs_body = body_modes(&modes).map(|m| m.frequency);
    eprintln!("body modes (Hz) [bounce, pitch, roll]: 47-DOF {mbs_body:?}, 7-DOF {seven_body:?}");
    // The bound: 5 %. The models differ by the rods, bushings, mounts
    // and seat, which the lumping makes rigid, and by the lateral motion the
    // tree's unsprung bodies make when the body rolls (≈ 15 % more roll inertia).
    let bounds = [0.05, 0.05, 0.05];
    for k in 0..3 {
        assert!(
            (mbs_body[k] - seven_body[k]).abs() < bounds[k] * seven_body[k],
            "mode {k}: {} vs {}",
            mbs_body[k],
            seven_body[k]
        );
    }
}

#[test]
fn derived_linear7_params_validate() {
    let p = trolleybus::derive_7dof(&data()).expect("derive");
    p.validate().expect("valid linear7 params");
    assert_eq!(p.front_tyres.len(), 2);
    assert_eq!(p.rear_tyres.len(), 4);
    let names: Vec<&str> = p.all_tyres().map(|t| t.name.as_str()).collect();
    assert_eq!(names, ["1", "2", "31", "32", "41", "42"]);
}

/// Rounded figures of the reference vehicle (derived 7-DOF set, equilibrium,
/// body modes), so that a change to the data or the assembly shows up in review.
#[test]
fn reference_figures_snapshot() {
    let d = data();
    let der = seven::derive(&d).expect("derive");
    let p = &der.params;
    let lin = Trolleybus::build(&d, Variant::Linear).expect("linear");
    let eq = lin.equilibrium();
    let r = |x: f64, digits: i32| {
        let s = 10f64.powi(digits);
        (x * s).round() / s
    };
    let mut m = std::collections::BTreeMap::new();
    m.insert("7dof.m", r(p.m, 1));
    m.insert("7dof.m1", r(p.m1, 1));
    m.insert("7dof.m2", r(p.m2, 1));
    m.insert("7dof.m3", r(p.m3, 1));
    m.insert("7dof.ix", r(p.ix, 0));
    m.insert("7dof.iy", r(p.iy, 0));
    m.insert("7dof.i3x", r(p.i3x, 0));
    m.insert("7dof.dxy", r(p.dxy, 0));
    m.insert("7dof.cog_x", r(p.cog_x, 4));
    m.insert("7dof.cog_y", r(p.cog_y, 4));
    m.insert("47dof.front_axle_load_kg", r(eq.front_axle_load, 1));
    m.insert("47dof.rear_axle_load_kg", r(eq.rear_axle_load, 1));
    let (f7, _) = seven::modes_7(p).expect("modes");
    for (i, f) in f7.iter().enumerate() {
        m.insert(
            [
                "7dof.mode0_hz",
                "7dof.mode1_hz",
                "7dof.mode2_hz",
                "7dof.mode3_hz",
                "7dof.mode4_hz",
                "7dof.mode5_hz",
                "7dof.mode6_hz",
            ][i],
            r(*f, 3),
        );
    }
    insta::assert_yaml_snapshot!(m);
}

#[test]
fn every_variant_builds_and_linearises_only_its_element_class() {
    use mbs::{ElementSpec, Law};
    let d = data();
    let nl = nonlinear();
    for v in Variant::ALL {
        let tb = Trolleybus::build(&d, v).expect("build");
        let lin = v.linearity();
        let spec = tb.model().spec();
        let stops = spec
            .elements
            .iter()
            .filter(|e| matches!(e, ElementSpec::Stop { .. }))
            .count();
        assert_eq!(stops, if lin.air_springs { 0 } else { 12 }, "{v}: stops");
        for e in &spec.elements {
            match e {
                ElementSpec::Tyre {
                    lift_off,
                    stiffness,
                    ..
                } => {
                    assert_eq!(*lift_off, !lin.bilateral_tyres, "{v}: lift-off");
                    assert_eq!(
                        matches!(stiffness, Law::Linear { .. }),
                        lin.tyre_stiffness,
                        "{v}: tyre law"
                    );
                }
                ElementSpec::JointSpringDamper { name, damper, .. }
                    if name.starts_with("damper.") =>
                {
                    assert_eq!(
                        matches!(damper, Law::Linear { .. }),
                        lin.dampers,
                        "{v}: {name}"
                    );
                }
                ElementSpec::SpringDamper { name, spring, .. }
                    if name.starts_with("air_spring.") =>
                {
                    assert_eq!(
                        matches!(spring, Law::Linear { .. }),
                        lin.air_springs,
                        "{v}: {name}"
                    );
                }
                _ => {}
            }
        }
        // Same static equilibrium for every variant (tangent laws through the
        // equilibrium forces); 1e-6 relative as in the linear-variant test.
        for ((n, _, f), (_, _, fv)) in nl.equilibrium().tyres.iter().zip(&tb.equilibrium().tyres) {
            assert!((f - fv).abs() < 1e-6 * f, "{v}: tyre {n}");
        }
    }
}

#[test]
fn damped_body_modes_match_linear7_within_5_percent() {
    // The report's side-by-side table: the damped 47-DOF linear variant (state
    // matrix eigenvalues) against linear7's quadratic factors of D(s) for the
    // derived 7-DOF set, |λ|/2π and ζ = −Re λ/|λ| on both sides.
    let d = data();
    let lin = Trolleybus::build(&d, Variant::Linear).expect("linear");
    let modes = lin.modes().expect("modes");
    let p = trolleybus::derive_7dof(&d).expect("derive");
    let m7 = linear7::Model::new(&p).expect("7-DOF model");
    let mut seven = [f64::NAN; 3];
    let mut seven_zeta = [f64::NAN; 3];
    for m in m7.modes() {
        let k = match m.dominant {
            "z" => 0,
            "theta" => 1,
            "phi" => 2,
            _ => continue,
        };
        if seven[k].is_nan() {
            seven[k] = m.undamped_hz;
            seven_zeta[k] = m.damping_ratio;
        }
    }
    let body = body_modes(&modes);
    let tree = body.clone().map(|m| m.frequency);
    let tree_zeta = body.map(|m| m.damping_ratio);
    eprintln!(
        "damped body modes [bounce, pitch, roll]: 47-DOF {tree:?} ζ {tree_zeta:?}, 7-DOF {seven:?} ζ {seven_zeta:?}"
    );
    for k in 0..3 {
        // Frequencies: the 5 % (measured ≤ 3.7 %, roll). Damping
        // ratios: 5 % (measured ≤ 2.2 %); the tree's dampers act through the
        // rod and top-eye bushing in series, which the lumping does not have.
        assert!(
            (tree[k] - seven[k]).abs() < 0.05 * seven[k],
            "mode {k}: {} vs {}",
            tree[k],
            seven[k]
        );
        assert!(
            (tree_zeta[k] - seven_zeta[k]).abs() < 0.05 * seven_zeta[k],
            "mode {k}: ζ {} vs {}",
            tree_zeta[k],
            seven_zeta[k]
        );
    }
}

/// The right-hand side's accelerations (articulated-body algorithm) solve
/// `H q̈ = Q` with the mass matrix and generalised forces of the same state
/// (CRBA and RNEA), on the 47-DOF model away from equilibrium.
#[test]
fn accelerations_solve_the_mass_matrix_equation() {
    let tb = nonlinear();
    let mut sys = mbs::System::flat(tb.model().clone());
    sys.set_contact_mode(mbs::ContactMode::State);
    let n = sys.dof();
    let mut y = tb.equilibrium_state();
    for (k, v) in y.iter_mut().enumerate() {
        *v += if k < n { 2e-3 } else { 5e-2 } * (1.7 * k as f64).sin();
    }
    let (q, qd) = y.split_at(n);
    let mut qdd = vec![0.0; n];
    sys.accelerations(0.0, q, qd, &mut qdd)
        .expect("accelerations");
    let mut force = vec![0.0; n];
    sys.generalized_forces(0.0, q, qd, &mut force)
        .expect("forces");
    let h = sys.mass_matrix(q);
    for i in 0..n {
        let hq: f64 = (0..n).map(|j| h[(i, j)] * qdd[j]).sum();
        let scale: f64 = (0..n).map(|j| (h[(i, j)] * qdd[j]).abs()).sum::<f64>() + force[i].abs();
        // Tolerance: round-off of two O(n) recursions against a 47-term sum,
        // relative to the magnitudes summed.
        assert!(
            (hq - force[i]).abs() <= 1e-12 * scale,
            "coordinate {i}: H q̈ = {hq}, Q = {}",
            force[i]
        );
    }
}

/// The four rear damper rods are identical and placed symmetrically about the
/// axle's centre, so two overdamped rod modes (about 24.9 and 508 Hz) move all four
/// with equal kinetic energy: which rod is "dominant" would be decided by the
/// eigensolver's rounding (the nalgebra and faer routes named different rods).
/// A tie is named by the first of the rods in the model's coordinate order.
#[test]
fn a_mode_shared_equally_by_symmetric_rods_is_named_by_the_first_rod() {
    let tb = Trolleybus::build(&data(), Variant::Nonlinear).expect("nonlinear");
    let first_rod = tb
        .coordinate_names()
        .iter()
        .find(|n| n.starts_with("rear_damper_rod_"))
        .expect("rear damper rods")
        .clone();
    let modes = tb.modes().expect("modes");
    for f in [24.92, 508.25] {
        let m = modes
            .iter()
            .find(|m| (m.frequency - f).abs() < 0.01 * f)
            .unwrap_or_else(|| panic!("a mode near {f} Hz"));
        assert_eq!(m.dominant, first_rod, "mode at {:.3} Hz", m.frequency);
    }
}
