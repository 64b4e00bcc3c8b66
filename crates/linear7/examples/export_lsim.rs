//! Writes the reference 7-DOF system, its excitation over the ŠKODA VÝZKUM test
//! track at 40 km/h (9 s at 1 kHz) and linear7's exact response as JSON on stdout,
//! for the SciPy `signal.lsim` baseline in `examples/lsim_baseline.py`:
//!
//! ```text
//! cargo run --release -p linear7 --example export_lsim > /tmp/l7.json
//! python3 crates/linear7/examples/lsim_baseline.py /tmp/l7.json
//! ```
use linear7::{Model, samples};
use std::fmt::Write;

fn list(v: impl IntoIterator<Item = f64>) -> String {
    let items: Vec<String> = v.into_iter().map(|x| format!("{x:e}")).collect();
    format!("[{}]", items.join(","))
}

fn main() {
    let model = Model::new(&samples::reference()).expect("reference set is valid");
    let passage = road::Passage::new(
        road::Track::skoda_vyzkum(),
        road::Motion::constant(40.0 / 3.6).expect("positive speed"),
        model.tyres(),
    )
    .expect("valid passage");
    let t: Vec<f64> = (0..=9000).map(|n| f64::from(n) * 1e-3).collect();
    let r = model.displacements(&passage, &t).expect("response");
    let m = &model.matrices;
    let mat = |a: &[[f64; 7]; 7]| {
        let rows: Vec<String> = a.iter().map(|row| list(row.iter().copied())).collect();
        format!("[{}]", rows.join(","))
    };
    let rows = |v: &[[f64; 7]]| {
        let rows: Vec<String> = v.iter().map(|row| list(row.iter().copied())).collect();
        format!("[{}]", rows.join(","))
    };
    let nw = model.tyres().len();
    let mut h = Vec::new();
    let mut hd = Vec::new();
    for w in 0..nw {
        h.push(list(t.iter().map(|&x| passage.excitation(w, x).h)));
        hd.push(list(t.iter().map(|&x| passage.excitation(w, x).hd)));
    }
    let mut s = String::new();
    write!(
        s,
        "{{\"m\":{},\"b\":{},\"k\":{},\"gk\":{},\"gb\":{},\"t\":{},\"h\":[{}],\"hd\":[{}],\"q\":{}}}",
        mat(&m.m),
        mat(&m.b),
        mat(&m.k),
        rows(&m.gk),
        rows(&m.gb),
        list(t.iter().copied()),
        h.join(","),
        hd.join(","),
        rows(&r.q)
    )
    .expect("write to a string");
    println!("{s}");
}
