//! Runs the ŠKODA VÝZKUM test track at 40 km/h for 9 s and prints extremes.
//! Arguments: `[dopri5|esdirk|bdf] [atol]` (default DOPRI5 at the engine default atol 1e-9).
use std::time::Instant;
fn main() -> Result<(), trolleybus::TrolleybusError> {
    let data = trolleybus::VehicleData::skoda_21tr()?;
    let method = std::env::args().nth(1).unwrap_or_default();
    for v in [trolleybus::Variant::Nonlinear, trolleybus::Variant::Linear] {
        let tb = trolleybus::Trolleybus::build(&data, v)?;
        let passage = road::Passage::new(
            road::Track::skoda_vyzkum(),
            road::Motion::constant(40.0 / 3.6)?,
            tb.road_tyres(),
        )?;
        let times: Vec<f64> = (0..=900).map(|k| k as f64 * 0.01).collect();
        let mut opts = mbs::ode::Options::default();
        match method.as_str() {
            "esdirk" => opts.method = mbs::ode::Method::Esdirk,
            "bdf" => opts.method = mbs::ode::Method::Bdf,
            _ => {}
        }
        if let Some(a) = std::env::args().nth(2) {
            opts.atol = a.parse().expect("atol");
        }
        let t0 = Instant::now();
        let h = tb.simulate_with(&passage, &times, &opts)?;
        let dt = t0.elapsed();
        println!("{v}: {:?} stats {:?}", dt, h.stats);
        for name in [
            "phi",
            "theta",
            "z",
            "z1",
            "z2",
            "z3",
            "phi3",
            "seat_acc",
            "tyre_force.1",
            "tyre_force.42",
            "air_spring_compression.front_left",
            "damper_force.front_left",
        ] {
            let c = h.column(name).unwrap();
            let (mn, mx) = c
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                    (a.min(x), b.max(x))
                });
            println!(
                "  {name:36} min {mn:10.5} max {mx:10.5} end {:10.6}",
                c[c.len() - 1]
            );
        }
        println!("  events {}", h.events.len());
    }
    Ok(())
}
