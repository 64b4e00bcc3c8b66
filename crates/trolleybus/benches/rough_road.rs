//! The 29-body model's cost per simulated second on an ISO 8608 class C road
//! against the paper's obstacle track (issue #13: goal ≤ 2×), both in one run,
//! same integrator settings (`Trolleybus::integrator_options`) and the same
//! 1 kHz output rate:
//!
//! * `test_track_9s`: the ŠKODA VÝZKUM track at 40 km/h, 9 s;
//! * `class_c_12s`: ISO 8608 class C, 200 m, left and right tracks with seeds 11
//!   and 12 (the quintic-Hermite table of `road::iso8608`), 60 km/h, 12 s — the
//!   issue's case.
//!
//! Divide each median by its simulated seconds (9 and 12) for the ratio.

use trolleybus::{Trolleybus, Variant, VehicleData};

fn main() {
    divan::main();
}

fn bus() -> Trolleybus {
    let data = VehicleData::skoda_21tr().expect("reference data");
    Trolleybus::build(&data, Variant::Nonlinear).expect("build")
}

fn times(t_end: f64) -> Vec<f64> {
    (0..=(t_end * 1000.0).round() as usize)
        .map(|k| k as f64 * 1e-3)
        .collect()
}

fn class_c(tb: &Trolleybus) -> road::Passage {
    use road::iso8608::{Iso8608Class, RandomIso8608Params, RandomRoad};
    let place = |seed, lateral| road::Placed {
        x: 3.0,
        lateral,
        shape: road::Shape::RandomIso8608(
            RandomRoad::new(RandomIso8608Params::class(Iso8608Class::C, 200.0, seed))
                .expect("valid road"),
        ),
    };
    let track = road::Track {
        name: "ISO 8608 class C".into(),
        obstacles: vec![
            place(11, road::Lateral::Left),
            place(12, road::Lateral::Right),
        ],
    };
    road::Passage::new(
        track,
        road::Motion::constant(60.0 / 3.6).expect("speed"),
        tb.road_tyres(),
    )
    .expect("passage")
}

fn run(b: divan::Bencher, passage: &road::Passage, tb: &Trolleybus, t_end: f64, what: &str) {
    let t = times(t_end);
    let opts = Trolleybus::integrator_options();
    let h = tb.simulate_with(passage, &t, &opts).expect("simulate");
    eprintln!("{what}: {:?}", h.stats);
    b.bench_local(|| tb.simulate_with(passage, &t, &opts).expect("simulate"));
}

#[divan::bench(sample_count = 5, sample_size = 1)]
fn test_track_9s(b: divan::Bencher) {
    let tb = bus();
    let passage = road::Passage::new(
        road::Track::skoda_vyzkum(),
        road::Motion::constant(40.0 / 3.6).expect("speed"),
        tb.road_tyres(),
    )
    .expect("passage");
    run(b, &passage, &tb, 9.0, "test track");
}

#[divan::bench(sample_count = 5, sample_size = 1)]
fn class_c_12s(b: divan::Bencher) {
    let tb = bus();
    let passage = class_c(&tb);
    run(b, &passage, &tb, 12.0, "class C");
}
