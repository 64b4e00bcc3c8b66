//! `Model::response_blocks` hands over the same values as `Model::response`, in
//! blocks of the requested size, on the paper's obstacle track (quadrature route)
//! and on an ISO 8608 random road (stepping route), and stops when asked.

use std::ops::ControlFlow;

use linear7::{Model, samples};
use road::iso8608::{Iso8608Class, RandomIso8608Params, RandomRoad};
use road::{Lateral, Motion, Passage, Placed, Shape, Track};

fn passages(model: &Model) -> Vec<Passage> {
    let paper = Passage::new(
        Track::skoda_vyzkum(),
        Motion::new(0.0, 40.0 / 3.6, 0.0).unwrap(),
        model.tyres(),
    )
    .unwrap();
    let mut p = RandomIso8608Params::class(Iso8608Class::C, 100.0, 5);
    p.fade = 2.0;
    let random = Track {
        name: "class C".into(),
        obstacles: vec![Placed {
            x: 3.0,
            lateral: Lateral::Both,
            shape: Shape::RandomIso8608(RandomRoad::new(p).unwrap()),
        }],
    };
    let random = Passage::new(
        random,
        Motion::new(0.0, 60.0 / 3.6, 0.0).unwrap(),
        model.tyres(),
    )
    .unwrap();
    vec![paper, random]
}

#[test]
fn blocks_carry_the_values_of_the_whole_response() {
    let model = Model::new(&samples::reference()).unwrap();
    let times: Vec<f64> = (0..=8000).map(|k| k as f64 * 1e-3).collect();
    for passage in passages(&model) {
        let whole = model.response(&passage, &times).unwrap();
        for chunk in [1, 7, 1000, 100_000] {
            let mut seen = 0;
            let mut blocks = 0;
            model
                .response_blocks(&passage, &times, true, chunk, &mut |first, b| {
                    assert_eq!(first, seen, "blocks out of order");
                    assert!(b.q.len() <= chunk && !b.q.is_empty());
                    assert_eq!(b.t.len(), b.q.len());
                    assert_eq!(b.qdd.len(), b.q.len());
                    for (k, (((t, q), qd), qdd)) in
                        b.t.iter().zip(&b.q).zip(&b.qd).zip(&b.qdd).enumerate()
                    {
                        let i = first + k;
                        // The same arithmetic in the same order: equal bit for bit;
                        // 1e-15 relative states that without comparing floats exactly.
                        let close =
                            |a: f64, w: f64| (a - w).abs() <= 1e-15 * a.abs().max(w.abs()) + 1e-300;
                        assert!(close(*t, whole.t[i]));
                        for j in 0..7 {
                            assert!(close(q[j], whole.q[i][j]), "chunk {chunk}: q[{i}][{j}]");
                            assert!(close(qd[j], whole.qd[i][j]));
                            assert!(close(qdd[j], whole.qdd[i][j]));
                        }
                    }
                    seen += b.q.len();
                    blocks += 1;
                    ControlFlow::Continue(())
                })
                .unwrap();
            assert_eq!(seen, times.len(), "chunk {chunk}");
            assert_eq!(blocks, times.len().div_ceil(chunk), "chunk {chunk}");
        }
    }
}

#[test]
fn a_sink_that_breaks_stops_the_run() {
    let model = Model::new(&samples::reference()).unwrap();
    let times: Vec<f64> = (0..=8000).map(|k| k as f64 * 1e-3).collect();
    let passage = passages(&model).remove(0);
    let mut calls = 0;
    model
        .response_blocks(&passage, &times, false, 500, &mut |_, _| {
            calls += 1;
            if calls == 3 {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        })
        .unwrap();
    assert_eq!(calls, 3);
}
