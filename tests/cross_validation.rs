//! Cross-validation of the two model routes on the same 7-DOF vehicle: the
//! analytical solution of `linear7` (Laplace transform, partial fractions, exact
//! convolution) against the vehicle rebuilt as a multibody model in `mbs`
//! (`trolleybus::seven::mbs_model`: prismatic and revolute joints, linear
//! elements, bilateral tyres, no gravity) and integrated in time by `mbs::ode`.
//!
//! Neither side shares code with the other beyond the road passage: agreement
//! checks the assembly of M, B, K, the sign conventions, the residues and the
//! convolution of `linear7`, and the joint kinematics, force elements and
//! integrator of `mbs`.

use linear7::{Model, Params};
use mbs::System;
use mbs::ode::{Method, Options};
use road::{Lateral, Motion, Passage, Placed, Shape, Track};
use trolleybus::seven::{MBS_COORDINATES, mbs_model};

/// The ŠKODA VÝZKUM layout (right, both, left; crests at 10, 30, 50 m; chord
/// 0.5 m) with circular segments of the given height.
fn track(height: f64) -> Track {
    let seg = Shape::circular_segment(Some(height), None, Some(0.5)).unwrap();
    let placed = |x: f64, lateral: Lateral| Placed {
        x,
        lateral,
        shape: seg.clone(),
    };
    Track {
        name: format!("test track, obstacles {height} m"),
        obstacles: vec![
            placed(10.0, Lateral::Right),
            placed(30.0, Lateral::Both),
            placed(50.0, Lateral::Left),
        ],
    }
}

struct Histories {
    linear: Vec<[f64; 7]>,
    mbs: Vec<[f64; 7]>,
}

fn run_both(p: &Params, height: f64) -> Histories {
    let model = Model::new(p).unwrap();
    let times: Vec<f64> = (0..=900).map(|k| k as f64 * 0.01).collect();
    let passage = || {
        Passage::new(
            track(height),
            Motion::constant(40.0 / 3.6).unwrap(),
            model.tyres(),
        )
        .unwrap()
    };
    let linear = model.response(&passage(), &times).unwrap().q;

    let mb = mbs_model(p).unwrap();
    let idx: Vec<usize> = MBS_COORDINATES
        .iter()
        .map(|n| mb.coordinate_by_name(n).unwrap())
        .collect();
    let n = mb.dof();
    let mut sys = System::new(mb, passage()).unwrap();
    // rtol 1e-10: the integrator's own error must sit well below the 1e-6 agreement
    // asked of the two routes. atol scales with the obstacle height.
    let opts = Options {
        method: Method::Dopri5,
        rtol: 1e-10,
        atol: 1e-8 * height,
        ..Options::default()
    };
    let run = sys.simulate(0.0, &vec![0.0; 2 * n], &times, &opts).unwrap();
    let mbs = run
        .y
        .iter()
        .map(|y| std::array::from_fn(|j| y[idx[j]]))
        .collect();
    Histories { linear, mbs }
}

/// max_t |q_lin − q_mbs| / max_t |q_lin| for each coordinate.
fn relative_differences(h: &Histories) -> [f64; 7] {
    std::array::from_fn(|j| {
        let peak = h.linear.iter().map(|q| q[j].abs()).fold(0.0, f64::max);
        let diff = h
            .linear
            .iter()
            .zip(&h.mbs)
            .map(|(a, b)| (a[j] - b[j]).abs())
            .fold(0.0, f64::max);
        diff / peak
    })
}

/// With 60 µm obstacles the multibody model's geometric nonlinearity (third order
/// in the angles, ≲ (1e-5 rad)² relative) is far below round-off of the 1e-6
/// goal, so the two routes must agree to 1e-6 of each coordinate's peak.
#[test]
fn linear7_and_mbs_agree_on_the_test_track_layout_at_small_amplitude() {
    let p = linear7::samples::reference();
    let h = run_both(&p, 60e-6);
    let rel = relative_differences(&h);
    for (j, r) in rel.iter().enumerate() {
        assert!(
            *r < 1e-6,
            "{}: linear7 and mbs differ by {r:.3e} of the peak",
            linear7::COORDINATE_NAMES[j]
        );
    }
}

/// At the real 60 mm the multibody kinematics are exact and `linear7` is their
/// first-order approximation: a body point moves by y·sin φ − x·sin θ·cos φ, not
/// y·φ − x·θ. The relative difference is then of the order of the squared peak
/// angle (sin a = a − a³/6, cross terms a·b²/2), so the bound here is
/// 2·a_max² + 1e-6 with a_max the largest peak angle of the linear response.
#[test]
fn linear7_and_mbs_differ_only_by_geometric_nonlinearity_at_60_mm() {
    let p = linear7::samples::reference();
    let h = run_both(&p, 0.060);
    let a_max = [0usize, 1, 6]
        .iter()
        .map(|&j| h.linear.iter().map(|q| q[j].abs()).fold(0.0, f64::max))
        .fold(0.0, f64::max);
    let bound = 2.0 * a_max * a_max + 1e-6;
    let rel = relative_differences(&h);
    for (j, r) in rel.iter().enumerate() {
        assert!(
            *r < bound,
            "{}: linear7 and mbs differ by {r:.3e} of the peak (bound {bound:.3e}, a_max {a_max:.3e} rad)",
            linear7::COORDINATE_NAMES[j]
        );
    }
}

/// A quarter car whose suspension damper has rebound slope `c_r` and compression
/// slope `c_c` (N·s/m, a kink at zero velocity), driven over a long sinusoidal
/// waviness; returns (mean suspension extension over whole periods of the steady
/// state minus its static value (m), amplitude of the extension rate (m/s)).
fn rectified_offset(c_r: f64, c_c: f64) -> (f64, f64) {
    let p = mbs::samples::QuarterCar::heavy();
    let mut spec = mbs::samples::quarter_car(&p).unwrap().spec().clone();
    for e in &mut spec.elements {
        if let mbs::ElementSpec::SpringDamper { damper, .. } = e {
            *damper = mbs::Law::table(
                vec![-1.0, 0.0, 1.0],
                vec![-c_c, 0.0, c_r],
                mbs::Interpolation::Linear,
                mbs::Extrapolation::Linear,
            );
        }
    }
    let model = mbs::Model::from_spec(spec).unwrap();
    // Waviness of amplitude 5 mm and wavelength 4 m at 12 m/s: 3 Hz, between the
    // 1.2 Hz body mode and the 10 Hz wheel hop; the tyre stays on the road.
    let (v, wavelength) = (12.0, 4.0);
    let f = v / wavelength;
    let track = Track {
        name: "waviness".into(),
        obstacles: vec![Placed {
            x: 1.0,
            lateral: Lateral::Both,
            shape: Shape::waviness(5e-3, wavelength, 400.0).unwrap(),
        }],
    };
    let passage = Passage::new(
        track,
        Motion::constant(v).unwrap(),
        vec![road::Tyre::new("1", 0.0, 0.0)],
    )
    .unwrap();
    let mut sys = System::new(model, passage).unwrap();
    let (t0, periods, per) = (12.0, 30usize, 200usize);
    let times: Vec<f64> = (0..=periods * per)
        .map(|k| t0 + k as f64 / (f * per as f64))
        .collect();
    let opts = Options {
        method: Method::Dopri5,
        rtol: 1e-10,
        atol: 1e-12,
        ..Options::default()
    };
    let (_, run) = sys.simulate_from_equilibrium(&[], &times, &opts).unwrap();
    let ch = sys.model().channel_index("suspension").unwrap();
    let x: Vec<f64> = run.outputs.iter().map(|o| o[ch].deflection).collect();
    let xd: Vec<f64> = run.outputs.iter().map(|o| o[ch].rate).collect();
    // Mean over whole periods (the rectangle rule on a periodic signal is exact to
    // its spectral tail); the last sample closes the last period and is left out.
    let mean = x[..x.len() - 1].iter().sum::<f64>() / (x.len() - 1) as f64;
    let x_static = -p.m_s * 9.81 / p.k_s;
    let vmax = xd.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let vmin = xd.iter().copied().fold(f64::INFINITY, f64::min);
    (mean - x_static, 0.5 * (vmax - vmin))
}

#[test]
fn an_asymmetric_damper_pulls_the_body_down_by_its_rectified_mean_force() {
    // Over one period the sprung mass's momentum returns: k_s·x̄ + ⟨F_d⟩ = −m_s g, so
    // the mean extension leaves its static value by −⟨F_d⟩/k_s. For a nearly
    // sinusoidal extension rate of amplitude V the bilinear damper's mean force is
    // ⟨F_d⟩ = c_r·V/π − c_c·V/π (each half period averages V/π): the closed form
    // Δx̄ = −(c_r − c_c)·V/(π k_s), linear in the stroke — the rectification that
    // no smooth damper has at small amplitude.
    let k_s = mbs::samples::QuarterCar::heavy().k_s;
    let (c_r, c_c) = (10.0e3, 5.0e3);
    let (offset, v) = rectified_offset(c_r, c_c);
    let want = -(c_r - c_c) * v / (std::f64::consts::PI * k_s);
    eprintln!("rectified offset {offset:.4e} m, closed form {want:.4e} m (V = {v:.4} m/s)");
    assert!(offset < 0.0, "the body is pulled down: offset {offset:e}");
    // The closed form assumes a sinusoidal rate; the bilinear damper distorts it
    // (its second harmonic shifts ⟨F_d⟩ at second order in the asymmetry). Measured:
    // −1.4474e-3 m against −1.4550e-3 m, 0.5 %; 3 % bounds it with margin.
    assert!(
        (offset - want).abs() < 0.03 * want.abs(),
        "{offset:e} vs {want:e}"
    );
    // A symmetric damper with the same mean slope does not rectify: its offset is
    // the integrator's and the waveform's noise, far below the asymmetric one.
    let (sym, _) = rectified_offset(7.5e3, 7.5e3);
    assert!(sym.abs() < 1e-3 * want.abs(), "symmetric offset {sym:e}");
}
