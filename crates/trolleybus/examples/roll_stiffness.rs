//! Condensed roll stiffness and roll inertia of the body in the 47-DOF model
//! (with and without gravity) and in the derived 7-DOF model.
use nalgebra::DMatrix;
fn condensed(k: &DMatrix<f64>, i: usize) -> f64 {
    let inv = k.clone().try_inverse().unwrap();
    1.0 / inv[(i, i)]
}
fn main() -> Result<(), trolleybus::TrolleybusError> {
    let data = trolleybus::VehicleData::skoda_21tr()?;
    let tb = trolleybus::Trolleybus::build(&data, trolleybus::Variant::Linear)?;
    let names: Vec<String> = tb.coordinate_names().to_vec();
    let keep: Vec<usize> = (0..names.len())
        .filter(|&k| {
            let n = &names[k];
            !(n == "car_body.x"
                || n == "car_body.y"
                || n == "car_body.rz"
                || n.contains("wheel")
                || n == "drag_link.rx"
                || n == "tie_rod.ry")
        })
        .collect();
    let rx = keep
        .iter()
        .position(|&k| names[k] == "car_body.rx")
        .unwrap();
    for g in [9.81, 0.0] {
        let mut spec = tb.model().spec().clone();
        spec.gravity = [0.0, 0.0, -g];
        let model = mbs::Model::from_spec(spec)?;
        let mut sys = mbs::System::flat(model);
        let lin = mbs::linearize(&mut sys, &tb.equilibrium().q)?;
        let k = lin.k.select_rows(&keep).select_columns(&keep);
        let k = (&k + k.transpose()) * 0.5;
        println!(
            "g {g}: condensed roll stiffness {:.0} N·m/rad, K[rx,rx] {:.0}",
            condensed(&k, rx),
            k[(rx, rx)]
        );
        let m = lin.m.select_rows(&keep).select_columns(&keep);
        println!("   M[rx,rx] {:.0}", m[(rx, rx)]);
    }
    let p = trolleybus::derive_7dof(&data)?;
    let k7 = linear7::assemble::assemble(&p).k;
    let k7 = DMatrix::from_fn(7, 7, |i, j| k7[i][j]);
    println!(
        "7-DOF condensed roll {:.0}, K[0,0] {:.0}, Ix {:.0}",
        condensed(&k7, 0),
        k7[(0, 0)],
        p.ix
    );
    Ok(())
}
