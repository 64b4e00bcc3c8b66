//! The linearised 29-body model in the frequency domain (`trolleybus::frf`)
//! against independent references: the modes computed by the real Schur form
//! of the state matrix, the low-frequency limit, and steady-state time runs
//! of the nonlinear model at small amplitude.

use nalgebra::Complex;
use trolleybus::frf::{FrfInput, log_grid};
use trolleybus::{Trolleybus, Variant, VehicleData};

type C = Complex<f64>;

fn bus(variant: Variant) -> Trolleybus {
    let data = VehicleData::skoda_21tr().expect("data");
    Trolleybus::build(&data, variant).expect("build")
}

/// log10 |det Z(s)| of the dynamic stiffness, as the sum of log10 of its
/// singular values (no overflow).
fn log_det(lin: &mbs::RoadLinearization, s: C) -> f64 {
    let sv = lin.dynamic_stiffness(s).singular_values();
    sv.iter().map(|x| x.log10()).sum()
}

/// Checks that the dynamic stiffness of `lin` is singular at every mode of
/// frequency below 60 Hz (`(frequency Hz, damping ratio)`).
fn assert_poles(lin: &mbs::RoadLinearization, modes: &[(f64, f64)], what: &str) {
    // At a simple eigenvalue det Z(λ) (Z = K + λB + λ²M) vanishes: near it
    // |det Z(s)| ∝ |s − λ|, so with λ known to ≈ 1e-10 relative (Schur form
    // plus the rounding of f and ζ) |det Z| at λ is ≈ 1e-8 of its value 1 %
    // away. Bound: 1e-4 (a determinant that did not vanish at λ would change
    // by a factor near 1 over 1 %). Unlike σ_min/σ_max this is not masked by
    // other nearly singular directions (the softly held coordinates).
    let mut checked = 0;
    for &(f, z) in modes.iter().filter(|m| m.0 > 1e-3 && m.0 < 60.0) {
        let w = std::f64::consts::TAU * f;
        let lambda = C::new(-z * w, w * (1.0 - z * z).max(0.0).sqrt());
        let drop = log_det(lin, lambda) - log_det(lin, lambda * 1.01);
        assert!(
            drop < -4.0,
            "{what}: mode {f:.4} Hz ζ {z:.4}: |det Z| at λ is 10^{drop:.2} of its value 1 % off"
        );
        checked += 1;
    }
    assert!(checked > 20, "{what}: {checked} modes");
}

#[test]
fn poles_of_the_frf_are_the_modes() {
    // Independent route: the modes come from the real Schur form of the
    // 2n×2n state matrix [[0, I], [−M⁻¹K, −M⁻¹B]] (`mbs::modal_analysis`);
    // here the n×n dynamic stiffness of the frequency-domain model is
    // evaluated directly at each such λ.
    let tb = bus(Variant::Nonlinear);
    let lin = tb.linearise().expect("linearise");
    let rl = lin.road_linearization();
    let modes: Vec<(f64, f64)> = mbs::modal_analysis(&rl.lin)
        .expect("modes")
        .iter()
        .map(|m| (m.frequency, m.damping_ratio))
        .collect();
    assert_poles(rl, &modes, "all coordinates");
    // `tbus modes` (`Trolleybus::modes`) holds the unrestrained coordinates
    // (the rule of `Trolleybus::build`: the car body's x, y and yaw, the
    // wheel spins, the drag link's and the tie rod's spins about their own
    // axes): the same check with those held.
    let model = tb.model();
    let n = rl.lin.k.nrows();
    let mut held = vec![
        model.coordinate_index("car_body", 0),
        model.coordinate_index("car_body", 1),
        model.coordinate_index("car_body", 5),
        model.coordinate_index("drag_link", 0),
        model.coordinate_index("tie_rod", 1),
    ];
    for name in model.coordinate_names() {
        if let Some(joint) = name.strip_suffix(".ry")
            && joint.contains("wheel")
        {
            held.push(model.coordinate_index(joint, 0));
        }
    }
    assert!(held.iter().all(Option::is_some), "{held:?}");
    let keep: Vec<usize> = (0..n).filter(|&j| !held.contains(&Some(j))).collect();
    assert_eq!(keep.len(), n - held.len());
    let sq = |a: &nalgebra::DMatrix<f64>| a.select_rows(&keep).select_columns(&keep);
    let mut reduced = rl.clone();
    reduced.lin = mbs::Linearization {
        q: keep.iter().map(|&k| rl.lin.q[k]).collect(),
        m: sq(&rl.lin.m),
        b: sq(&rl.lin.b),
        k: sq(&rl.lin.k),
    };
    let modes: Vec<(f64, f64)> = tb
        .modes()
        .expect("modes")
        .iter()
        .map(|m| (m.frequency, m.damping_ratio))
        .collect();
    assert_poles(&reduced, &modes, "spins held (tbus modes)");
}

#[test]
fn low_frequency_transmissibility_tends_to_one() {
    // At 1 mHz the vehicle follows the road: body points move with it. The
    // deviation is O(ωτ) from the wheelbase delay (τ = 5.7 m / 11.1 m/s ≈
    // 0.5 s, ωτ ≈ 3e-3, which tilts the body slightly) plus O((ω/ω_body)²)
    // ≈ 1e-6; bound 1e-2.
    let tb = bus(Variant::Nonlinear);
    let lin = tb.linearise().expect("linearise");
    let f = 1e-3;
    let w2 = (std::f64::consts::TAU * f).powi(2);
    let names = ["body_az", "seat_az", "floor_front_az", "floor_rear_az"];
    let frf = lin
        .transmissibility(&names, FrfInput::InPhase, 40.0 / 3.6, &[f])
        .expect("frf");
    for (c, h) in frf.channels.iter().zip(&frf.h) {
        let disp = h[0] / -w2;
        assert!(
            (disp - C::new(1.0, 0.0)).norm() < 1e-2,
            "{}: {disp}",
            c.name
        );
    }
    // Tyre forces' dynamic parts vanish with ω (a static road height change
    // only re-levels the vehicle): below 1 % of the tyre's stiffness-scale
    // 1e6 N/m.
    let frf = lin
        .transmissibility(
            &["tyre_1_force", "tyre_31_force"],
            FrfInput::InPhase,
            40.0 / 3.6,
            &[f],
        )
        .expect("frf");
    for (c, h) in frf.channels.iter().zip(&frf.h) {
        assert!(h[0].norm() < 1e4, "{}: {}", c.name, h[0]);
    }
}

#[test]
fn anti_phase_input_rolls_and_in_phase_does_not() {
    // Symmetry (independent of the numbers): the vehicle is left–right
    // symmetric to the data's rounding, so in-phase input gives almost no roll
    // and anti-phase input almost no heave at the centre line.
    let tb = bus(Variant::Nonlinear);
    let lin = tb.linearise().expect("linearise");
    let f = log_grid(0.5, 20.0, 12);
    let v = 40.0 / 3.6;
    let inp = lin
        .transmissibility(&["body_roll_acc", "body_az"], FrfInput::InPhase, v, &f)
        .expect("frf");
    let anti = lin
        .transmissibility(&["body_roll_acc", "body_az"], FrfInput::AntiPhase, v, &f)
        .expect("frf");
    let peak = |h: &[C]| h.iter().map(|c| c.norm()).fold(0.0, f64::max);
    // The seat (driver side) breaks the symmetry a little: a 5 % bound.
    assert!(peak(&inp.h[0]) < 0.05 * peak(&anti.h[0]));
    assert!(peak(&anti.h[1]) < 0.05 * peak(&inp.h[1]));
}

#[test]
fn unknown_channel_and_bad_input_are_errors() {
    let tb = bus(Variant::Nonlinear);
    let lin = tb.linearise().expect("linearise");
    let e = lin
        .transmissibility(&["nope"], FrfInput::InPhase, 10.0, &[1.0])
        .unwrap_err()
        .to_string();
    assert!(e.contains("nope") && e.contains("seat_az"), "{e}");
    let e = lin
        .transmissibility(&["seat_az"], FrfInput::Tyre(99), 10.0, &[1.0])
        .unwrap_err()
        .to_string();
    assert!(e.contains("tyre"), "{e}");
    let e = lin
        .transmissibility(&["seat_az"], FrfInput::InPhase, 0.0, &[1.0])
        .unwrap_err()
        .to_string();
    assert!(e.contains("speed"), "{e}");
}

/// Complex amplitude Y of the fundamental (y ≈ Re(Y e^{iωt})) over samples
/// covering an integer number of periods at uniform spacing (exact for a
/// periodic signal: every harmonic and the mean are orthogonal to it).
fn fundamental(t: &[f64], y: &[f64], w: f64) -> C {
    let n = y.len() as f64;
    t.iter()
        .zip(y)
        .map(|(&t, &y)| C::from_polar(2.0 * y / n, -w * t))
        .sum()
}

#[test]
fn frf_matches_steady_state_runs_of_the_nonlinear_model() {
    // Second method: time integration of the full nonlinear equations (air
    // spring tables, quadratic tyres) with linear dampers over a 0.5 mm sine
    // road, in phase on both tracks at 40 km/h; the fundamental of the steady
    // state over the last whole periods against H(iω) times the road's
    // fundamental under the front tyre.
    //
    // Error budget: the start-up transient left after 4 s (measured: ≈ 1e-3
    // of the response at 1.3 Hz, where the seat and body modes decay
    // slowest; ≈ 3e-5 at 8 Hz); the integrator (rtol 1e-8, atol 1e-11 m:
    // < 1e-5 of a 0.5 mm response); the laws' curvature, which changes the
    // fundamental only at second order in the amplitude (the errors were the
    // same at 2 mm). Bound: 5e-3 of the channel's response amplitude.
    let tb = bus(Variant::LinearDampers);
    let lin = tb.linearise().expect("linearise");
    let v = 40.0 / 3.6;
    let names = [
        "body_az",
        "seat_az",
        "floor_rear_az",
        "body_pitch_acc",
        "tyre_1_force",
        "tyre_31_force",
        "spring_front_left_travel",
        "damper_front_left_force",
    ];
    let opts = mbs::ode::Options {
        rtol: 1e-8,
        atol: 1e-11,
        ..Trolleybus::integrator_options()
    };
    let mut worst = Vec::new();
    for f in [1.3, 8.0] {
        let w = std::f64::consts::TAU * f;
        let lambda = v / f;
        let amplitude = 0.5e-3;
        let track = road::Track {
            name: "sine".into(),
            obstacles: vec![road::Placed {
                x: 0.5,
                lateral: road::Lateral::Both,
                shape: road::Shape::waviness(amplitude, lambda, 200.0).expect("sine"),
            }],
        };
        let passage = road::Passage::new(
            track,
            road::Motion::constant(v).expect("speed"),
            tb.road_tyres(),
        )
        .expect("passage");
        // Whole periods from the start of the window, 40 samples per period.
        let periods = (6.0 * f).round();
        let t0 = 4.0;
        let n = (40.0 * periods) as usize;
        let times: Vec<f64> = (0..n).map(|k| t0 + k as f64 / (40.0 * f)).collect();
        let mut all = vec![0.0];
        all.extend(&times);
        let hist = tb
            .simulate_channels(&passage, &all, &opts, &names)
            .expect("simulate");
        let front = passage
            .tyres()
            .iter()
            .position(|t| t.offset == 0.0)
            .expect("a front tyre");
        let road_h: Vec<f64> = times
            .iter()
            .map(|&t| passage.excitation(front, t).h)
            .collect();
        let u = fundamental(&times, &road_h, w);
        assert!((u.norm() - amplitude).abs() < 1e-9, "road fundamental {u}");
        let frf = lin
            .transmissibility(&names, FrfInput::InPhase, v, &[f])
            .expect("frf");
        for (c, h) in frf.channels.iter().zip(&frf.h) {
            let col = hist.column(&c.name).expect("column");
            let y = fundamental(&times, &col[1..], w);
            let expect = h[0] * u;
            let err = (y - expect).norm() / expect.norm();
            eprintln!(
                "{f} Hz {}: time {:.5e} ∠{:.2}°, FRF {:.5e} ∠{:.2}°, rel. err {err:.2e}",
                c.name,
                y.norm(),
                y.arg().to_degrees(),
                expect.norm(),
                expect.arg().to_degrees()
            );
            worst.push((err, format!("{f} Hz {}: {y} against {expect}", c.name)));
        }
    }
    for (err, what) in &worst {
        assert!(*err < 5e-3, "{what}");
    }
}

#[test]
fn random_road_psd_obeys_the_parallelogram_law_of_the_phased_inputs() {
    // Independent route: with H_in = H_L + H_R (in-phase) and H_anti = H_L − H_R
    // (anti-phase), |H_in|² + |H_anti|² = 2(|H_L|² + |H_R|²); the spectra come
    // from the single-track inputs. Round-off only: 1e-9 relative.
    let tb = bus(Variant::Nonlinear);
    let lin = tb.linearise().expect("linearise");
    let f = log_grid(0.2, 30.0, 25);
    let g: Vec<f64> = f.iter().map(|f| 1e-6 / (f * f)).collect();
    let v = 60.0 / 3.6;
    let names = ["seat_az", "tyre_41_force", "body_roll_acc"];
    let (chans, psd) = lin.road_spectra(&names, v, &f, &g).expect("spectra");
    let inp = lin
        .transmissibility(&names, FrfInput::InPhase, v, &f)
        .expect("frf");
    let anti = lin
        .transmissibility(&names, FrfInput::AntiPhase, v, &f)
        .expect("frf");
    for c in 0..chans.len() {
        for k in 0..f.len() {
            let want = g[k] * (inp.h[c][k].norm_sqr() + anti.h[c][k].norm_sqr()) / 2.0;
            assert!(
                (psd[c][k] - want).abs() <= 1e-9 * want,
                "{} at {} Hz: {} against {want}",
                chans[c].name,
                f[k],
                psd[c][k]
            );
        }
    }
    let e = lin
        .road_spectra(&names, v, &f, &g[1..])
        .unwrap_err()
        .to_string();
    assert!(e.contains("road PSD"), "{e}");
}
