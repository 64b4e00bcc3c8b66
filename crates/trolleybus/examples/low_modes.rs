//! Prints the lowest damped modes (`Trolleybus::modes`) of both variants: natural
//! frequency, damping ratio, sprung-body share [z, θ, φ] and dominant coordinate.
fn main() -> Result<(), trolleybus::TrolleybusError> {
    let data = trolleybus::VehicleData::skoda_21tr()?;
    for v in [trolleybus::Variant::Linear, trolleybus::Variant::Nonlinear] {
        let tb = trolleybus::Trolleybus::build(&data, v)?;
        println!("{v}");
        for m in tb.modes()?.iter().take(14) {
            let [z, th, ph] = m.body_share;
            println!(
                "{:9.3} Hz ζ {:.3}  body [{z:.2}, {th:.2}, {ph:.2}]  {}",
                m.frequency, m.damping_ratio, m.dominant
            );
        }
    }
    Ok(())
}
