//! Prints the derived 7-DOF set.
fn main() -> Result<(), trolleybus::TrolleybusError> {
    let data = trolleybus::VehicleData::skoda_21tr()?;
    let d = trolleybus::seven::derive(&data)?;
    for g in &d.lumping.groups {
        println!(
            "{} m {:.2} cog {:.4} {:.4} {:.4} ix {:.1} iy {:.1} dxy {:.2}",
            g.root,
            g.mass,
            g.cog.x,
            g.cog.y,
            g.cog.z,
            g.ix(),
            g.iy(),
            g.dxy()
        );
    }
    println!(
        "q {:?} it {} res {:e}",
        d.statics.q, d.statics.iterations, d.statics.residual
    );
    for s in &d.statics.springs {
        println!("spring {} x {:.5} f {:.1} k {:.1}", s.0, s.1, s.2, s.3);
    }
    for s in &d.statics.tyres {
        println!("tyre {} d {:.5} f {:.1} k {:.1}", s.0, s.1, s.2, s.3);
    }
    let (f, _) = trolleybus::seven::modes_7(&d.params)?;
    println!("freqs {f:.3?}");
    Ok(())
}
