//! Cost of the study's metrics over the default run's grid (the paper's track at
//! 40 km/h, 1 kHz to the default end time, 9 s): `StudyPass` fed row by row, and
//! `build` over two whole histories (the same pass plus the row copies and the
//! verdicts). Baseline: the CSV text of both models' rows (`push_csv_row`),
//! which a study writes for every row anyway.

use std::collections::BTreeMap;
use std::f64::consts::PI;

use study::{Coverage, History, Integrator, Modes, STUDY_COLUMNS, Scenario};

struct Fixture {
    sc: Scenario,
    events: Vec<study::AxleEvent>,
    coverage: Coverage,
    lin: History,
    non: History,
}

fn fixture() -> Fixture {
    let tyres = road::samples::trolleybus_tyres();
    let sc = Scenario::new(
        road::Track::skoda_vyzkum(),
        "paper",
        40.0,
        1000.0,
        None,
        Integrator::default(),
    )
    .and_then(|sc| sc.with_tyres(&tyres))
    .expect("scenario");
    let passage = sc.passage(tyres).expect("passage");
    let events = study::axle_events(&passage, sc.t_end);
    let t0 = study::last_obstacle_end(&passage);
    let history = |zeta: f64, amp: f64| {
        let mut h = History::new(&STUDY_COLUMNS);
        for t in sc.times() {
            let s = (t - t0).max(0.0);
            let body = amp * (-zeta * 7.5 * s).exp() * (7.5 * s).sin();
            let wheel = amp * (-2.0 * zeta * 63.0 * s).exp() * (63.0 * s).sin();
            let x = 0.1 * (2.0 * PI * t).sin();
            h.push(t, &[x, x, body, wheel, wheel, wheel, x]);
        }
        h
    };
    Fixture {
        coverage: Coverage {
            paper_track: true,
            last_obstacle_end: t0,
            t_end: sc.t_end,
        },
        lin: history(0.10, 0.010),
        non: history(0.15, 0.011),
        events,
        sc,
    }
}

fn row(h: &History, i: usize) -> [f64; 7] {
    std::array::from_fn(|j| h.columns[j][i])
}

fn main() {
    divan::main();
}

#[divan::bench]
fn csv_rows_baseline(b: divan::Bencher) {
    let f = fixture();
    b.bench(|| {
        let mut s = String::with_capacity(f.lin.len() * 2 * 8 * 20);
        for i in 0..f.lin.len() {
            study::history::push_csv_row(&mut s, f.lin.t[i], &row(&f.lin, i));
            study::history::push_csv_row(&mut s, f.non.t[i], &row(&f.non, i));
        }
        s.len()
    });
}

#[divan::bench]
fn study_pass(b: divan::Bencher) {
    let f = fixture();
    b.bench(|| {
        let mut pass = study::StudyPass::new(&f.sc, &f.events, f.lin.len()).expect("pass");
        for i in 0..f.lin.len() {
            pass.push(f.lin.t[i], &row(&f.lin, i), &row(&f.non, i));
        }
        pass
    });
}

#[divan::bench]
fn build_report(b: divan::Bencher) {
    let f = fixture();
    b.bench(|| {
        let modes = Modes {
            linear: vec![],
            nonlinear: vec![],
            pairs: vec![],
        };
        study::build(
            &f.sc,
            f.coverage,
            f.events.clone(),
            &f.lin,
            &f.non,
            modes,
            BTreeMap::new(),
        )
        .expect("report")
    });
}
