//! Accuracy of the integrator settings on the nonlinear test-track run: each
//! setting against a reference at rtol 1e-10, atol 1e-13 (DOPRI5), as the
//! largest difference over 9 s at 1 kHz of the paper's displacements
//! (z, z1, z2, z3 in m; φ, θ, φ3 in rad) and of the seat acceleration (m/s²).
//! Arguments: none. Prints one line per setting with wall time and statistics.
use mbs::ode::{Method, Options};
use std::time::Instant;

fn main() -> Result<(), trolleybus::TrolleybusError> {
    let data = trolleybus::VehicleData::skoda_21tr()?;
    let tb = trolleybus::Trolleybus::build(&data, trolleybus::Variant::Nonlinear)?;
    let passage = road::Passage::new(
        road::Track::skoda_vyzkum(),
        road::Motion::constant(40.0 / 3.6)?,
        tb.road_tyres(),
    )?;
    let times: Vec<f64> = (0..=9000).map(|k| k as f64 * 1e-3).collect();
    let run = |method, rtol, atol| {
        let opts = Options {
            method,
            rtol,
            atol,
            ..Options::default()
        };
        let t0 = Instant::now();
        let h = tb.simulate_with(&passage, &times, &opts);
        (h, t0.elapsed())
    };
    let (reference, wall) = run(Method::Dopri5, 1e-10, 1e-13);
    let reference = reference?;
    println!(
        "reference DOPRI5 rtol 1e-10 atol 1e-13: {wall:?} {:?}",
        reference.stats
    );
    let names = ["z", "z1", "z2", "z3", "phi", "theta", "phi3", "seat_acc"];
    for (method, rtol, atol) in [
        (Method::Dopri5, 1e-6, 1e-9),
        (Method::Dopri5, 1e-6, 1e-7),
        (Method::Dopri5, 1e-6, 1e-6),
        (Method::Dopri5, 1e-5, 1e-6),
        (Method::Esdirk, 1e-6, 1e-9),
        (Method::Esdirk, 1e-6, 1e-6),
        (Method::Bdf, 1e-6, 1e-6),
    ] {
        let (h, wall) = run(method, rtol, atol);
        let h = h?;
        let mut line = format!(
            "{method:?} rtol {rtol:e} atol {atol:e}: {wall:?} steps {} rhs {}",
            h.stats.steps, h.stats.rhs_evals
        );
        for name in names {
            let a = h.column(name).expect("known output");
            let b = reference.column(name).expect("known output");
            let d = a
                .iter()
                .zip(b)
                .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
            line += &format!(" {name} {d:.1e}");
        }
        println!("{line}");
    }
    Ok(())
}
