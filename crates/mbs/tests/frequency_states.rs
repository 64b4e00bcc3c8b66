//! The road frequency response of a model with element states
//! ([`mbs::linearize_road`] with a Maxwell damper): a mass on a spring k1
//! and a Maxwell element (k, c) above a base that rides on the road on a
//! linear tyre, against the closed form built from the Maxwell element's
//! complex stiffness k·iωc/(k + iωc), and against the first-order state
//! form `(iωI − A) y = b u` of [`mbs::linearize_states`]'s state matrix.
//! And for a model without element states, the response against the
//! second-order solve the response used before (nalgebra's LU of
//! `Z(ω) = K − ω²M + iωB`).

use mbs::samples::{QuarterCar, quarter_car};
use mbs::spec::{BodySpec, ElementSpec, JointSpec, JointType, MarkerRef};
use mbs::{EquilibriumOptions, ModelBuilder, System, linearize_road, linearize_states};
use mbs::{Model, static_equilibrium};
use nalgebra::{Complex, DMatrix, DVector};

type C = Complex<f64>;

const M: f64 = 10.0; // kg, the mass
const MB: f64 = 30.0; // kg, the base
const K1: f64 = 1000.0; // N/m, parallel spring
const K: f64 = 4000.0; // N/m, Maxwell spring
const CM: f64 = 200.0; // N·s/m, Maxwell damper
const KT: f64 = 2.0e5; // N/m, tyre
const CT: f64 = 50.0; // N·s/m, tyre
const R: f64 = 0.5; // m, tyre radius

/// The base (joint "base", absolute height w) on a linear tyre on road
/// tyre "1"; the mass (joint "top", absolute height x) 0.5 m above it,
/// held by the spring k1 and the Maxwell element, both base → mass.
fn model() -> Model {
    ModelBuilder::new("maxwell on a base")
        .gravity([0.0, 0.0, -9.81])
        .body(
            BodySpec::new("base", MB, [0.0, 0.0, R], [1.0, 1.0, 1.0])
                .marker("centre", [0.0, 0.0, R]),
        )
        .body(
            BodySpec::new("mass", M, [0.0, 0.0, R + 0.5], [1.0, 1.0, 1.0])
                .marker("centre", [0.0, 0.0, R + 0.5]),
        )
        .joint(JointSpec::new("base", JointType::Pri3, "ground", "base"))
        .joint(JointSpec::new("top", JointType::Pri3, "ground", "mass"))
        .element(ElementSpec::linear_spring_damper(
            "spring",
            MarkerRef::new("base", "centre"),
            MarkerRef::new("mass", "centre"),
            None,
            K1,
            0.0,
        ))
        .element(ElementSpec::maxwell(
            "maxwell",
            MarkerRef::new("base", "centre"),
            MarkerRef::new("mass", "centre"),
            K,
            CM,
        ))
        .element(ElementSpec::linear_tyre(
            "tyre",
            MarkerRef::new("base", "centre"),
            R,
            KT,
            CT,
            "1",
        ))
        .build()
        .unwrap()
}

/// Closed form per unit road height at ω: (x, w, Maxwell tension, damper
/// elongation u). With D = k1 + k·iωc/(k + iωc) and T = k_t + iω c_t:
/// `(D − ω²m) x − D w = 0`, `−D x + (D + T − ω² m_b) w = T u`; the
/// tension is D's Maxwell part times the elongation x − w, and the damper
/// takes u = k (x − w)/(k + iωc) of it.
fn closed_form(omega: f64) -> (C, C, C, C) {
    let c = |v: f64| C::new(v, 0.0);
    let iw = C::new(0.0, omega);
    let km = c(K) * iw * CM / (c(K) + iw * CM);
    let d = c(K1) + km;
    let t = c(KT) + iw * CT;
    let w2 = omega * omega;
    let det = (d - w2 * M) * (d + t - w2 * MB) - d * d;
    let x = d * t / det;
    let w = (d - w2 * M) * t / det;
    (x, w, km * (x - w), c(K) * (x - w) / (c(K) + iw * CM))
}

#[test]
fn maxwell_on_a_moving_base_matches_the_complex_stiffness() {
    let mut sys = System::flat(model());
    let q0 = sys.model().q0().to_vec();
    let eq = static_equilibrium(&mut sys, &q0, &EquilibriumOptions::default()).unwrap();
    let rl = linearize_road(&mut sys, &eq.q).unwrap();
    assert_eq!(rl.z.len(), 1);
    assert_eq!(rl.road_tyres, vec!["1".to_string()]);
    let names = sys.model().coordinate_names().to_vec();
    let xi = names.iter().position(|n| n == "top.z").unwrap();
    let wi = names.iter().position(|n| n == "base.z").unwrap();
    let ch = sys.model().channel_index("maxwell").unwrap();
    let mut worst = 0.0f64;
    for omega in [0.5, 3.0, 9.0, 20.0, 60.0, 200.0, 1000.0] {
        let r = rl.response(omega, &[C::new(1.0, 0.0)]).unwrap();
        let (x, w, f, u) = closed_form(omega);
        let scale = x.norm().max(w.norm());
        // Every law is linear, so the only error is the central
        // differences' rounding, ε·|Q|/h ≈ 1e-16·4e3 N / 6e-6 m ≈ 7e-8 N/m
        // on stiffnesses ≥ 1e3 N/m (≈ 1e-10 relative; measured worst
        // 6e-11): bound 1e-9 relative, room for the amplification at the
        // resonances of other parameter values.
        for (got, want, s) in [
            (r.q[xi], x, scale),
            (r.q[wi], w, scale),
            (r.force[ch], f, f.norm().max(K * (x - w).norm())),
            (r.deflection[ch], x - w, scale),
            (r.z[0], u, scale),
        ] {
            let e = (got - want).norm() / s;
            worst = worst.max(e);
            assert!(e < 1e-9, "ω = {omega}: {got} vs {want} ({e:e})");
        }
    }
    eprintln!("Maxwell on a base: worst relative deviation from the closed form {worst:e}");
}

#[test]
fn block_solve_equals_the_first_order_state_form() {
    // (iωI − A) y = b_h u + iω b_ḣ u with A the state matrix of
    // linearize_states over [q, q̇, z] and b = [0; M⁻¹K_r; S_h] (heights),
    // [0; M⁻¹B_r; S_ḣ] (rates): a second method for the same equations.
    let mut sys = System::flat(model());
    let q0 = sys.model().q0().to_vec();
    let eq = static_equilibrium(&mut sys, &q0, &EquilibriumOptions::default()).unwrap();
    let rl = linearize_road(&mut sys, &eq.q).unwrap();
    let sl = linearize_states(&mut sys, &eq.q).unwrap();
    let a = sl.state_matrix().unwrap();
    let n = rl.lin.m.nrows();
    let nz = rl.z.len();
    let minv = rl.lin.m.clone().try_inverse().unwrap();
    let (mkr, mbr) = (&minv * &rl.kr, &minv * &rl.br);
    for omega in [2.0, 25.0, 400.0] {
        let iw = C::new(0.0, omega);
        let mut lhs = a.map(|v| C::new(-v, 0.0));
        for i in 0..lhs.nrows() {
            lhs[(i, i)] += iw;
        }
        let rhs = DVector::from_fn(2 * n + nz, |i, _| {
            if i < n {
                C::new(0.0, 0.0)
            } else if i < 2 * n {
                mkr[(i - n, 0)] + iw * mbr[(i - n, 0)]
            } else {
                rl.sh[(i - 2 * n, 0)] + iw * rl.shd[(i - 2 * n, 0)]
            }
        });
        let y = lhs.lu().solve(&rhs).unwrap();
        let r = rl.response(omega, &[C::new(1.0, 0.0)]).unwrap();
        let scale = y.iter().take(n).map(|c| c.norm()).fold(0.0, f64::max);
        for i in 0..n {
            // Same equations, two solves of condition ≲ 1e4: 1e-10 relative.
            assert!(
                (y[i] - r.q[i]).norm() < 1e-10 * scale,
                "ω = {omega}, q[{i}]"
            );
            assert!((y[n + i] - iw * r.q[i]).norm() < 1e-10 * scale * omega);
        }
        assert!((y[2 * n] - r.z[0]).norm() < 1e-10 * scale);
    }
}

#[test]
fn without_element_states_the_response_is_the_second_order_solve() {
    // The quarter car (no element states): x = Z(ω)⁻¹ (K_r + iωB_r) u by
    // nalgebra's LU, y = (C_q + iωC_q̇) x + (D_h + iωD_ḣ) u, as the response
    // was computed before the element states were added, against the
    // response (faer's LU of the same matrix).
    let p = QuarterCar::heavy();
    let mut sys = System::flat(quarter_car(&p).unwrap());
    let q0 = sys.model().q0().to_vec();
    let eq = static_equilibrium(&mut sys, &q0, &EquilibriumOptions::default()).unwrap();
    let rl = linearize_road(&mut sys, &eq.q).unwrap();
    assert!(rl.z.is_empty() && rl.kz.ncols() == 0 && rl.deflection.z.ncols() == 0);
    let mut worst = 0.0f64;
    for k in 0..60 {
        let omega = std::f64::consts::TAU * 0.1 * 1000f64.powf(f64::from(k) / 59.0);
        let iw = C::new(0.0, omega);
        let u = DVector::from_element(1, C::new(1.0, 0.0));
        let rhs = (rl.kr.map(|v| C::new(v, 0.0)) + rl.br.map(|v| iw * v)) * &u;
        let x = rl.dynamic_stiffness(iw).lu().solve(&rhs).unwrap();
        // Without states the system matrix is Z(ω) itself (same entries;
        // 1e-15 of the largest leaves room for nothing but round-off).
        let (zs, zd) = (rl.system_matrix(iw), rl.dynamic_stiffness(iw));
        assert_eq!(zs.shape(), zd.shape());
        let zmax = zd.iter().map(|c| c.norm()).fold(0.0, f64::max);
        assert!(
            zs.iter()
                .zip(zd.iter())
                .all(|(a, b)| (a - b).norm() <= 1e-15 * zmax)
        );
        let r = rl.response(omega, &[C::new(1.0, 0.0)]).unwrap();
        let out = |rows: &mbs::analysis::OutputRows| -> DVector<C> {
            let c: DMatrix<C> = rows.q.map(|v| C::new(v, 0.0)) + rows.qd.map(|v| iw * v);
            let d: DMatrix<C> = rows.h.map(|v| C::new(v, 0.0)) + rows.hd.map(|v| iw * v);
            c * &x + d * &u
        };
        let scale = x.iter().map(|c| c.norm()).fold(0.0, f64::max);
        for i in 0..x.len() {
            let e = (x[i] - r.q[i]).norm() / scale;
            worst = worst.max(e);
            // Two partial-pivoting LUs of the same 2×2 matrix (condition
            // ≲ 1e3 at the wheel hop): a few ε·κ; bound 1e-12 relative.
            assert!(e < 1e-12, "ω = {omega}: {} vs {}", x[i], r.q[i]);
        }
        for (rows, got) in [
            (&rl.deflection, &r.deflection),
            (&rl.rate, &r.rate),
            (&rl.force, &r.force),
        ] {
            let want = out(rows);
            let s = want.iter().map(|c| c.norm()).fold(0.0, f64::max);
            for (w, g) in want.iter().zip(got) {
                assert!((w - g).norm() <= 1e-12 * s, "ω = {omega}: {g} vs {w}");
            }
        }
    }
    eprintln!("without states: worst relative difference old vs new solve {worst:e}");
}

#[test]
fn the_state_modes_are_the_poles_of_the_system_matrix() {
    // Every eigenvalue λ of linearize_states' state matrix (modes with the
    // element states) makes the response's system matrix singular: its
    // smallest singular value at s = λ is at round-off relative to the
    // largest (measured ≤ 4e-15), while 10 % off λ it is not (measured
    // ≥ 1.3e-6).
    let mut sys = System::flat(model());
    let q0 = sys.model().q0().to_vec();
    let eq = static_equilibrium(&mut sys, &q0, &EquilibriumOptions::default()).unwrap();
    let rl = linearize_road(&mut sys, &eq.q).unwrap();
    let modes = linearize_states(&mut sys, &eq.q).unwrap().modes().unwrap();
    // Two coordinates and one state: five eigenvalues, one real (the
    // Maxwell's relaxation, pulled off −k/c by the coupling) and two pairs.
    assert_eq!(modes.len(), 3, "{modes:?}");
    assert_eq!(modes.iter().filter(|m| m.eigenvalue.im == 0.0).count(), 1);
    let ratio = |s: C| {
        let sv = rl.system_matrix(s).singular_values();
        sv.min() / sv.max()
    };
    for m in &modes {
        // 1e-11 at the pole: the eigenvalue's error (≈ ε·‖A‖/|λ|) times the
        // matrix's sensitivity; 1e-7 off it, 10× below the measured minimum.
        assert!(
            ratio(m.eigenvalue) < 1e-11,
            "{m:?}: {:e}",
            ratio(m.eigenvalue)
        );
        assert!(ratio(m.eigenvalue * 1.1) > 1e-7, "{m:?}");
    }
}
