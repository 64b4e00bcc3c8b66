//! Prints the lowest natural modes of the linearised model (both variants) and
//! the coordinates that dominate each.
fn main() -> Result<(), trolleybus::TrolleybusError> {
    let data = trolleybus::VehicleData::skoda_21tr()?;
    for v in [trolleybus::Variant::Linear, trolleybus::Variant::Nonlinear] {
        let tb = trolleybus::Trolleybus::build(&data, v)?;
        let mut sys = mbs::System::flat(tb.model().clone());
        let lin = mbs::linearize(&mut sys, &tb.equilibrium().q)?;
        let modes = mbs::modal_analysis(&lin)?;
        let names = tb.coordinate_names();
        println!("{v}");
        for m in modes.iter().filter(|m| m.frequency > 0.1).take(14) {
            let mut idx: Vec<usize> = (0..m.shape.len()).collect();
            idx.sort_by(|&a, &b| m.shape[b].norm().total_cmp(&m.shape[a].norm()));
            println!(
                "{:9.3} Hz ζ {:.3}: {}",
                m.frequency,
                m.damping_ratio,
                idx[..5]
                    .iter()
                    .map(|&k| format!("{}={:.2}", names[k], m.shape[k].norm()))
                    .collect::<Vec<_>>()
                    .join(" ")
            );
        }
    }
    Ok(())
}
