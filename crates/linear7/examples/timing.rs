//! Timing probe: minimum over many runs (robust to machine load).
fn min_time(f: &mut dyn FnMut()) -> std::time::Duration {
    let mut best = std::time::Duration::MAX;
    for _ in 0..200 {
        let t0 = std::time::Instant::now();
        f();
        best = best.min(t0.elapsed());
    }
    best
}
fn main() {
    let model = linear7::Model::new(&linear7::samples::reference()).unwrap();
    let pass = road::Passage::new(
        road::Track::skoda_vyzkum(),
        road::Motion::constant(40.0 / 3.6).unwrap(),
        model.tyres(),
    )
    .unwrap();
    let flat = road::Passage::new(
        road::Track {
            name: "flat".into(),
            obstacles: vec![],
        },
        road::Motion::constant(40.0 / 3.6).unwrap(),
        model.tyres(),
    )
    .unwrap();
    let t: Vec<f64> = (0..=9000).map(|k| k as f64 * 1e-3).collect();
    println!(
        "track q    {:?}",
        min_time(&mut || {
            std::hint::black_box(model.displacements(&pass, &t).unwrap());
        })
    );
    println!(
        "track full {:?}",
        min_time(&mut || {
            std::hint::black_box(model.response(&pass, &t).unwrap());
        })
    );
    println!(
        "flat q     {:?}",
        min_time(&mut || {
            std::hint::black_box(model.displacements(&flat, &t).unwrap());
        })
    );
    println!(
        "flat full  {:?}",
        min_time(&mut || {
            std::hint::black_box(model.response(&flat, &t).unwrap());
        })
    );
    let mut n = 0u64;
    println!(
        "54k excitations {:?}",
        min_time(&mut || {
            for k in 0..9000 {
                for w in 0..6 {
                    n += pass.excitation(w, 0.88 + k as f64 * 1e-7).h.to_bits() & 1;
                }
            }
        })
    );
    println!(
        "setup {:?} {n}",
        min_time(&mut || {
            std::hint::black_box(linear7::Model::new(&linear7::samples::reference()).unwrap());
        })
    );
}
