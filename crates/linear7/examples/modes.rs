//! Prints the modal report and setup diagnostics of the reference set:
//! `cargo run -p linear7 --example modes`.
fn main() -> Result<(), linear7::Linear7Error> {
    let model = linear7::Model::new(&linear7::samples::reference())?;
    println!("{:#?}", model.diagnostics);
    for m in model.modes() {
        println!(
            "{:>8.4} Hz  {:>8.4} Hz  zeta {:.4}  {}",
            m.undamped_hz, m.damped_hz, m.damping_ratio, m.dominant
        );
    }
    Ok(())
}
