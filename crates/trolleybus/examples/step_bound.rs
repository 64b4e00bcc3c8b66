//! How much any integrator-level treatment of the fast parts could gain at
//! most on the nonlinear test-track run (9 s, 40 km/h).
//!
//! The 90 ms goal of the `mbs` and `trolleybus` issues needs ≈ 9 000
//! right-hand sides at ≈ 10 µs each. The DOPRI5 run is stability-bound by
//! the light parts' fast modes (damper rods, steering rods, radius rods,
//! Panhard rod, drop arm: |λ| ≈ 1 100–6 000 s⁻¹). This example removes those
//! modes from the step-size limit the only way that needs no new method: it
//! makes the light parts 10× or 100× heavier (mass and inertia, the kerb mass
//! adjusted) and runs DOPRI5 at the model's settings on the copy. The copies
//! are *not* the vehicle; their run counts the steps an ideal treatment of
//! the fast modes (an exact implicit or multirate one at no extra cost) would
//! still need, because the rest of the motion must be resolved to rtol 1e-6.
//!
//! Arguments: `[atol]` (default the model's 1e-6). Prints one line per case:
//! wall time, steps, rejected steps, right-hand sides and the peak of z.
//!
//! Measured 14 Dec 2026 (2-core VM, articulated-body RHS, DOPRI5 rtol 1e-6):
//!
//! | case | atol 1e-6: steps / RHS | atol 1e-5: steps / RHS |
//! |---|---|---|
//! | reference vehicle | 14 814 / 95 756 | 13 808 / 88 328 |
//! | damper rods ×10 | 8 266 / 54 284 | 7 813 / 51 914 |
//! | + steering rods ×10 | 5 450 / 35 318 | 4 767 / 31 346 |
//! | all light parts ×100 | 3 058 / 19 894 | 2 245 / 15 226 |
//!
//! At the run's 7.6 µs per RHS (0.72 s / 95 756) the last row is ≈ 150 ms
//! (115 ms at atol 1e-5): above 90 ms before any cost of the implicit or
//! multirate treatment itself.
use mbs::ode::Options;
use std::time::Instant;
use trolleybus::{Trolleybus, TrolleybusError, Variant, VehicleData};

/// Groups of light parts, by body name.
const DAMPER_RODS: [&str; 6] = [
    "front_damper_rod_left",
    "front_damper_rod_right",
    "rear_damper_rod_front_left",
    "rear_damper_rod_rear_left",
    "rear_damper_rod_front_right",
    "rear_damper_rod_rear_right",
];
const STEERING_RODS: [&str; 2] = ["drag_link", "tie_rod"];
const AXLE_LINKS: [&str; 6] = [
    "radius_rod_lower_left",
    "radius_rod_lower_right",
    "radius_rod_upper_left",
    "radius_rod_upper_right",
    "panhard_rod",
    "drop_arm",
];

/// The reference data with the named bodies `factor` times heavier.
fn heavier(factor: f64, groups: &[&[&str]]) -> Result<VehicleData, TrolleybusError> {
    let mut data = VehicleData::skoda_21tr()?;
    for name in groups.iter().flat_map(|g| g.iter()) {
        let body = data
            .bodies
            .get_mut(*name)
            .unwrap_or_else(|| panic!("no body {name} in the reference data"));
        data.facts.kerb_mass += (factor - 1.0) * body.mass;
        body.mass *= factor;
        if let Some(i) = body.inertia.as_mut() {
            for v in i.iter_mut() {
                *v *= factor;
            }
        }
    }
    Ok(data)
}

fn main() -> Result<(), TrolleybusError> {
    let atol: f64 = std::env::args()
        .nth(1)
        .map_or(1e-6, |a| a.parse().expect("atol: a number"));
    let opts = Options {
        atol,
        ..Trolleybus::integrator_options()
    };
    let cases: [(&str, f64, &[&[&str]]); 4] = [
        ("reference vehicle", 1.0, &[]),
        ("damper rods x10", 10.0, &[&DAMPER_RODS]),
        (
            "damper and steering rods x10",
            10.0,
            &[&DAMPER_RODS, &STEERING_RODS],
        ),
        (
            "all light parts x100",
            100.0,
            &[&DAMPER_RODS, &STEERING_RODS, &AXLE_LINKS],
        ),
    ];
    let times: Vec<f64> = (0..=900).map(|k| f64::from(k) * 0.01).collect();
    for (label, factor, groups) in cases {
        let data = heavier(factor, groups)?;
        let tb = Trolleybus::build(&data, Variant::Nonlinear)?;
        let passage = road::Passage::new(
            road::Track::skoda_vyzkum(),
            road::Motion::constant(40.0 / 3.6)?,
            tb.road_tyres(),
        )?;
        let t0 = Instant::now();
        let h = tb.simulate_with(&passage, &times, &opts)?;
        let wall = t0.elapsed();
        let z_peak = h
            .column("z")
            .expect("z is an output")
            .iter()
            .fold(f64::NEG_INFINITY, |m, &v| m.max(v));
        println!(
            "{label:30} {wall:>10.1?}  steps {:6} rejected {:5} rhs {:6}  z peak {z_peak:.4} m",
            h.stats.steps, h.stats.rejected, h.stats.rhs_evals
        );
    }
    Ok(())
}
