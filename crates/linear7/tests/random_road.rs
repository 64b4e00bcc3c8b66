//! The stepping route (`linear7::Route::Stepping`, what `Model::response` takes on a long
//! road) against the independent RK4 of `common`, on an ISO 8608 random road whose
//! cosine sum the reference evaluates itself (its own ChaCha8 draw of the frequencies
//! and phases, checked against the road crate's), and on a long tabulated PCHIP road.

use crate::common;

use common::{N, integrate, integrate_with, peak};
use linear7::{Model, Response, Route, samples};
use rand::{RngExt, SeedableRng};
use road::iso8608::{Iso8608Class, RandomIso8608Params, RandomRoad};
use road::{Lateral, Motion, Passage, Placed, Shape, Track};

/// Road start (m): every tyre is on flat road at t = 0.
const X0: f64 = 3.0;
const V: f64 = 60.0 / 3.6;

fn params(seed: u64) -> RandomIso8608Params {
    let mut p = RandomIso8608Params::class(Iso8608Class::C, 200.0, seed);
    // A 2 m raised-cosine fade: h and h' continuous at the ends (a jump of h would be an
    // impulse b·Δh·δ(t) of the tyre damper, which the RK4 reference cannot take).
    p.fade = 2.0;
    p
}

fn random_track() -> Track {
    let place = |seed, lateral| Placed {
        x: X0,
        lateral,
        shape: Shape::RandomIso8608(RandomRoad::new(params(seed)).unwrap()),
    };
    Track {
        name: "ISO 8608 class C, 200 m, left seed 11, right seed 12".into(),
        obstacles: vec![place(11, Lateral::Left), place(12, Lateral::Right)],
    }
}

/// The cosine sum drawn independently: (amplitude A_k (m), ω_k (rad/m), phase (rad)).
fn cosines(p: &RandomIso8608Params) -> Vec<(f64, f64, f64)> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(p.seed);
    let dn = (p.n_max - p.n_min) / p.components as f64;
    let gd = |n: f64| p.gd_n0 * (n / 0.1).powf(-p.waviness);
    (0..p.components)
        .map(|k| {
            let a = p.n_min + k as f64 * dn;
            let jitter: f64 = rng.random();
            let phase: f64 = rng.random();
            // A² / 2 = ∫ Gd over the band, w = 2: Gd(n0) n0² (1/a − 1/b).
            let power = gd(0.1) * 0.01 * (1.0 / a - 1.0 / (a + dn));
            (
                (2.0 * power).sqrt(),
                std::f64::consts::TAU * (a + jitter * dn),
                std::f64::consts::TAU * phase,
            )
        })
        .collect()
}

/// h(u), h'(u) of a faded cosine sum at local u (flat outside [0, L)).
fn profile(c: &[(f64, f64, f64)], length: f64, fade: f64, u: f64) -> (f64, f64) {
    if !(0.0..length).contains(&u) {
        return (0.0, 0.0);
    }
    let (mut h, mut dh) = (0.0, 0.0);
    for &(a, w, p) in c {
        let (s, co) = (w * u + p).sin_cos();
        h += a * co;
        dh -= a * w * s;
    }
    let window = |s: f64| {
        let k = std::f64::consts::PI / fade;
        (0.5 * (1.0 - (k * s).cos()), 0.5 * k * (k * s).sin())
    };
    let (win, dwin) = if u < fade {
        window(u)
    } else if u >= length - fade {
        let (a, b) = window(length - u);
        (a, -b)
    } else {
        (1.0, 0.0)
    };
    (win * h, dwin * h + win * dh)
}

fn compare(resp: &Response, reference: &common::Reference, what: &str, bound: f64) {
    for j in 0..N {
        let n = reference.t.len();
        let pk = peak(&reference.q, j);
        let pkd = peak(&reference.qd, j);
        let err = (0..n)
            .map(|k| (resp.q[k][j] - reference.q[k][j]).abs())
            .fold(0.0, f64::max);
        let errd = (0..n)
            .map(|k| (resp.qd[k][j] - reference.qd[k][j]).abs())
            .fold(0.0, f64::max);
        println!(
            "{what}, coordinate {j}: peak {pk:.3e}, error {:.2e} of peak (q), {:.2e} (q̇)",
            err / pk,
            errd / pkd
        );
        assert!(err <= bound * pk, "{what} q[{j}]: {err:e} vs peak {pk:e}");
        assert!(
            errd <= bound * pkd,
            "{what} qd[{j}]: {errd:e} vs peak {pkd:e}"
        );
    }
}

#[test]
fn random_road_matches_rk4_over_the_directly_evaluated_cosine_sum() {
    let p = samples::reference();
    let model = Model::new(&p).unwrap();
    let passage =
        Passage::new(random_track(), Motion::constant(V).unwrap(), model.tyres()).unwrap();
    let times: Vec<f64> = (0..=12_000).map(|n| n as f64 * 1e-3).collect();
    let resp = model.response(&passage, &times).unwrap();
    assert_eq!(resp.unconverged, 0);
    // Two road evaluations per sample and excitation group (4 groups: the rear twins
    // share one), plus the one-sided values at the breakpoints: the stepping route.
    let per_sample = resp.road_evaluations as f64 / times.len() as f64;
    println!("road evaluations per sample: {per_sample:.2}");
    assert!(
        per_sample < 10.0,
        "{per_sample} road evaluations per sample"
    );

    // The reference road, drawn here; checked against the road crate's at a few points
    // (same draw ⇒ agreement to the round-off of the two cosine routines, ~1e-15 m).
    let left = cosines(&params(11));
    let right = cosines(&params(12));
    let road = RandomRoad::new(params(11)).unwrap();
    for (mine, theirs) in left.iter().zip(road.frequencies()) {
        assert!((mine.1 / std::f64::consts::TAU - theirs).abs() <= 1e-15 * theirs);
    }
    for u in [0.5, 1.7, 37.3, 150.2, 199.1] {
        let (h, _) = profile(&left, 200.0, 2.0, u);
        // The road's own cosine sum (its definition) to round-off; its evaluated
        // table (what the passage reads) within the table's error on h, far below
        // 1e-10 m at the default tolerance.
        assert!(
            (h - road.sample_sum(u).h).abs() < 1e-14,
            "u = {u}: {h} vs {}",
            road.sample_sum(u).h
        );
        assert!(
            (h - road.sample(u).h).abs() < 1e-10,
            "u = {u}: table {}",
            road.sample(u).h
        );
    }
    let tyres = model.tyres();
    // RK4 asks twice at the half step: remember the last value per tyre.
    let memo = std::cell::RefCell::new(vec![(f64::NAN, (0.0, 0.0)); tyres.len()]);
    let reference_road = |w: usize, t: f64| -> (f64, f64) {
        if memo.borrow()[w].0 == t {
            return memo.borrow()[w].1;
        }
        let c = if tyres[w].y > 0.0 { &left } else { &right };
        let (h, dh) = profile(c, 200.0, 2.0, V * t - tyres[w].offset - X0);
        memo.borrow_mut()[w] = (t, (h, V * dh));
        (h, V * dh)
    };
    let bps: Vec<f64> = tyres
        .iter()
        .flat_map(|t| [0.0, 2.0, 198.0, 200.0].map(|u| (u + X0 + t.offset) / V))
        .collect();
    // RK4 over the first 2 s only (its cost: 560 cosines × 6 tyres × 3 stage times ×
    // 40 000 steps). h = 5e-5 s: RK4's error on the highest road frequency
    // (2.83 cycles/m at 60 km/h, ω = 296 rad/s) is ≈ (hω)⁴/2880 ≈ 2e-11 of that
    // component, on the modes (|λ| ≤ 76 /s) ≈ (h|λ|)⁴/120 ≈ 1e-16: far below 1e-9.
    let window: Vec<f64> = times[..=2000].to_vec();
    let reference = integrate_with(&p, &bps, &window, 5e-5, reference_road);
    assert_eq!(reference.t.len(), window.len());
    // Goal of the issue: 1e-9 of each coordinate's peak.
    compare(&resp, &reference, "random road", 1e-9);
}

#[test]
fn long_tabulated_road_matches_rk4() {
    // A 200 m PCHIP table (0.05 m spacing, 4 001 nodes) sampled from the random road:
    // a breakpoint (jump of ḧ) every 3 ms at 60 km/h, h a cubic in t between them, which
    // the stepping route integrates exactly (quintic Hermite).
    let p = samples::reference();
    let model = Model::new(&p).unwrap();
    let table = |seed| {
        let r = RandomRoad::new(params(seed)).unwrap();
        let u: Vec<f64> = (0..=4000).map(|k| k as f64 * 0.05).collect();
        let h: Vec<f64> = u.iter().map(|&u| r.sample(u.min(199.999_999)).h).collect();
        Shape::Tabulated(
            road::tabulated::Tabulated::new(u, h, road::tabulated::Interpolation::Pchip).unwrap(),
        )
    };
    let track = Track {
        name: "tabulated".into(),
        obstacles: vec![
            Placed {
                x: X0,
                lateral: Lateral::Left,
                shape: table(11),
            },
            Placed {
                x: X0,
                lateral: Lateral::Right,
                shape: table(12),
            },
        ],
    };
    let passage = Passage::new(track, Motion::constant(V).unwrap(), model.tyres()).unwrap();
    let times: Vec<f64> = (0..=12_000).map(|n| n as f64 * 1e-3).collect();
    let mut resp = Response::default();
    model
        .response_route(&passage, &times, true, Route::Auto, &mut resp)
        .unwrap();
    assert_eq!(resp.unconverged, 0);
    // RK4 at h = 5e-5 s with every node crossing a step boundary: between nodes the
    // forcing is a cubic in t, which RK4 (Simpson in the forcing) integrates exactly;
    // the modal error (h|λ|)⁴/120 ≈ 1e-16 per step.
    let reference = integrate(&p, &passage, &times, 5e-5);
    println!(
        "road evaluations per sample: {:.2}",
        resp.road_evaluations as f64 / times.len() as f64
    );
    compare(&resp, &reference, "tabulated road", 1e-9);
    // The quadrature route, a second method, on the first 3 s (its cost).
    let mut quad = Response::default();
    model
        .response_route(
            &passage,
            &times[..=3000],
            true,
            Route::Quadrature,
            &mut quad,
        )
        .unwrap();
    for j in 0..N {
        let pk = peak(&quad.q, j);
        let err = (0..quad.q.len())
            .map(|k| (resp.q[k][j] - quad.q[k][j]).abs())
            .fold(0.0, f64::max);
        println!(
            "stepping vs quadrature, coordinate {j}: {:.2e} of peak",
            err / pk
        );
        // Both routes are exact on the cubic pieces up to round-off (≈ 1e-14 relative).
        assert!(err <= 1e-11 * pk, "q[{j}] {err:e} vs {pk:e}");
    }
}
