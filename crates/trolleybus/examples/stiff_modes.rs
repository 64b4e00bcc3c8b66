//! Prints the highest natural frequencies of the linearised model and the
//! coordinates that dominate them (what limits an explicit integrator's step).
fn main() -> Result<(), trolleybus::TrolleybusError> {
    let data = trolleybus::VehicleData::skoda_21tr()?;
    let tb = trolleybus::Trolleybus::build(&data, trolleybus::Variant::Linear)?;
    let mut sys = mbs::System::flat(tb.model().clone());
    let lin = mbs::linearize(&mut sys, &tb.equilibrium().q)?;
    let modes = mbs::modal_analysis(&lin)?;
    let names = tb.coordinate_names();
    for m in modes.iter().rev().take(8) {
        let mut idx: Vec<usize> = (0..m.shape.len()).collect();
        idx.sort_by(|&a, &b| m.shape[b].norm().total_cmp(&m.shape[a].norm()));
        let lam = m.eigenvalue.norm();
        println!(
            "{:9.1} Hz |λ| {:9.0} 1/s ζ {:.3}: {}",
            m.frequency,
            lam,
            m.damping_ratio,
            idx[..3]
                .iter()
                .map(|&k| format!("{}={:.2}", names[k], m.shape[k].norm()))
                .collect::<Vec<_>>()
                .join(" ")
        );
    }
    Ok(())
}
