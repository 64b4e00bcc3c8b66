//! Prints the static equilibrium of the 47-DOF model and its body modes.
fn main() -> Result<(), trolleybus::TrolleybusError> {
    let data = trolleybus::VehicleData::skoda_21tr()?;
    for v in [trolleybus::Variant::Nonlinear, trolleybus::Variant::Linear] {
        let tb = trolleybus::Trolleybus::build(&data, v)?;
        let eq = tb.equilibrium();
        println!("{v}: it {} residual {:e} N", eq.iterations, eq.residual);
        println!(
            "axle loads {:.2} / {:.2} kg",
            eq.front_axle_load, eq.rear_axle_load
        );
        for t in &eq.tyres {
            println!("tyre {} deflection {:.5} m force {:.1} N", t.0, t.1, t.2);
        }
        for s in &eq.air_springs {
            println!(
                "air spring {} compression {:.5} m force {:.1} N",
                s.0, s.1, s.2
            );
        }
        for m in tb.modes()?.iter().take(12) {
            println!(
                "mode {:8.3} Hz zeta {:.3} share z/theta/phi {:.2?}",
                m.frequency, m.damping_ratio, m.body_share
            );
        }
    }
    Ok(())
}
