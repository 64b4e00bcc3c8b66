//! Core behaviour of profiles, tracks and passages, checked against hand-derived
//! values and independent computations.

use road::{
    Excitation, Lateral, Motion, Passage, Placed, Profile, RoadError, Shape, Track, Tyre, samples,
};

const V: f64 = 40.0 / 3.6;

#[test]
fn obstacle_ii_satisfies_the_intersecting_chords_identity() {
    let s = Shape::obstacle_ii();
    let Shape::CircularSegment { height, radius } = s else {
        panic!("obstacle II is a circular segment")
    };
    let (u0, u1) = s.support();
    // d/2 = √(R² − (R − h)²) from Pythagoras on the triangle centre–edge–chord midpoint,
    // written independently of the code's √(h(2R − h)). 1e-15: two roundings of O(0.25).
    let half = (radius * radius - (radius - height).powi(2)).sqrt();
    assert!((u1 - half).abs() < 1e-15 && (u0 + half).abs() < 1e-15);
    // The standard quotes d = 500 mm; the exact chord of 60/551 mm is 500.08 mm.
    assert!((2.0 * half - 0.500).abs() < 1e-4);
    // Crest height and the edge heights.
    assert!((s.sample(0.0).h - 0.060).abs() < 1e-15);
    assert!(s.sample(u0).h.abs() < 1e-15);
    // Every point of the arc is at distance R from the centre (0, h − R).
    for i in 0..=100 {
        let u = u0 + (u1 - u0) * i as f64 / 100.0 * 0.999_999;
        let p = s.sample(u);
        let r = (u * u + (p.h - (height - radius)).powi(2)).sqrt();
        assert!((r - radius).abs() < 1e-14, "u = {u}: distance {r}");
        // Outward normal (−h', 1) is parallel to the radius (u, h − (h − R)).
        let cross = -p.dh * (p.h - (height - radius)) - u;
        assert!(cross.abs() < 1e-12);
    }
    // Curvature of a circle is −1/R at the crest.
    assert!((s.sample(0.0).ddh + 1.0 / radius).abs() < 1e-12);
}

#[test]
fn circular_segment_from_any_two_of_h_r_d() {
    let (h, r): (f64, f64) = (0.060, 0.551);
    let d = 2.0 * (h * (2.0 * r - h)).sqrt();
    let from_hr = Shape::circular_segment(Some(h), Some(r), None).unwrap();
    let from_hd = Shape::circular_segment(Some(h), None, Some(d)).unwrap();
    let from_rd = Shape::circular_segment(None, Some(r), Some(d)).unwrap();
    for s in [&from_hd, &from_rd] {
        let Shape::CircularSegment { height, radius } = *s else {
            panic!()
        };
        // Round trip through d costs a few ulps of R and h.
        assert!((height - h).abs() < 1e-14 && (radius - r).abs() < 1e-13);
    }
    assert!((from_hr.chord().unwrap() - d).abs() < 1e-15);
    // The standard's rounded triple is accepted …
    assert!(Shape::circular_segment(Some(0.060), Some(0.551), Some(0.500)).is_ok());
    // … a chord 2 mm off is not, and the error names the fields.
    let e = Shape::circular_segment(Some(0.060), Some(0.551), Some(0.502)).unwrap_err();
    assert!(matches!(e, RoadError::InconsistentSegment { .. }), "{e}");
    let msg = e.to_string();
    assert!(msg.contains("height") && msg.contains("radius") && msg.contains("chord"));
    // Non-positive height, too small radius, too long chord.
    assert!(Shape::circular_segment(Some(0.0), Some(0.5), None).is_err());
    assert!(Shape::circular_segment(Some(-0.01), Some(0.5), None).is_err());
    let e = Shape::circular_segment(Some(0.06), Some(0.02), None).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("radius: 0.02 m is smaller than half the height")
    );
    assert!(Shape::circular_segment(None, Some(0.2), Some(0.5)).is_err());
    assert!(Shape::circular_segment(Some(0.06), None, None).is_err());
}

#[test]
fn bad_shape_parameters_are_typed_errors() {
    assert!(Shape::haversine(0.0, 1.0).is_err());
    assert!(Shape::haversine(0.05, -1.0).is_err());
    assert!(Shape::half_sine(f64::NAN, 1.0).is_err());
    assert!(Shape::trapezoid(-0.1, 0.1, 0.1, 0.1).is_err());
    assert!(Shape::trapezoid(0.1, 0.0, 0.0, 0.0).is_err());
    assert!(Shape::step(0.0, 0.1).is_err());
    assert!(Shape::step(0.1, -0.1).is_err());
    assert!(Shape::waviness(0.01, 0.0, 10.0).is_err());
    assert!(Shape::pothole(Shape::step(0.1, 0.0).unwrap()).is_err());
    assert!(Shape::pothole(Shape::haversine(0.05, 1.0).unwrap()).is_ok());
}

#[test]
fn fixture_is_the_papers_track() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../fixtures/tracks/skoda-vyzkum.toml"
    );
    let loaded = Track::from_file(std::path::Path::new(path)).unwrap();
    assert_eq!(loaded, Track::skoda_vyzkum());
    let a = Passage::new(
        loaded,
        Motion::constant(V).unwrap(),
        samples::trolleybus_tyres(),
    )
    .unwrap();
    let b = samples::skoda_passage_40kmh();
    for i in 0..6 {
        for k in 0..=9000 {
            let t = k as f64 * 1e-3;
            assert_eq!(a.excitation(i, t), b.excitation(i, t));
        }
        assert_eq!(a.breakpoints(i), b.breakpoints(i));
    }
}

#[test]
fn skoda_breakpoints_and_supports_by_hand() {
    let p = samples::skoda_passage_40kmh();
    let half = (0.06f64 * (2.0 * 0.551 - 0.06)).sqrt();
    // Obstacle crests met by each tyre (right 10, both 30, left 50).
    let crests: [&[f64]; 6] = [
        &[30.0, 50.0],
        &[10.0, 30.0],
        &[30.0, 50.0],
        &[30.0, 50.0],
        &[10.0, 30.0],
        &[10.0, 30.0],
    ];
    for (i, tyre) in p.tyres().iter().enumerate() {
        let expect: Vec<f64> = crests[i]
            .iter()
            .flat_map(|&c| [(c - half + tyre.offset) / V, (c + half + tyre.offset) / V])
            .collect();
        let got = p.breakpoints(i);
        assert_eq!(got.len(), expect.len(), "tyre {}", tyre.name);
        for (g, e) in got.iter().zip(&expect) {
            // Times of O(5 s) from one division: 1e-13 s.
            assert!((g - e).abs() < 1e-13);
        }
        let st = p.support_times(i);
        assert_eq!(st.len(), 2);
        for (k, &(a, b)) in st.iter().enumerate() {
            assert!((a - expect[2 * k]).abs() < 1e-13 && (b - expect[2 * k + 1]).abs() < 1e-13);
            // Flat outside, exactly.
            assert_eq!(p.excitation(i, a - 1e-6), Excitation::default());
            assert_eq!(p.excitation(i, b + 1e-9), Excitation::default());
            assert!(p.excitation(i, 0.5 * (a + b)).h > 0.059);
        }
    }
    assert_eq!(p.all_breakpoints().len(), 12);
}

#[test]
fn rear_tyre_sees_the_front_excitation_wheelbase_over_v_later() {
    let p = samples::skoda_passage_40kmh();
    let delay = samples::WHEELBASE / V;
    let bps = p.all_breakpoints();
    // Tyre 1 (front left) and 31, 32 (rear left) cover the same obstacles.
    for k in 0..20000 {
        let t = k as f64 * 3e-4;
        if bps
            .iter()
            .any(|b| (b - t).abs() < 1e-9 || (b - t - delay).abs() < 1e-9)
        {
            continue; // one-sided values there depend on rounding of x
        }
        let f = p.excitation(0, t);
        for rear in [2, 3] {
            let r = p.excitation(rear, t + delay);
            // x_rear(t + L/v) = v·t + L − L: rounding of O(1e-15·50 m) in x moves h by
            // at most |h'|·δx with |h'| < 1.1, so 1e-11 m; ḣ, ḧ scale with v and v²/R.
            assert!((f.h - r.h).abs() < 1e-11, "t = {t}");
            assert!((f.hd - r.hd).abs() < 1e-9, "t = {t}");
            assert!((f.hdd - r.hdd).abs() < 1e-6, "t = {t}");
        }
    }
}

#[test]
fn time_derivatives_match_finite_differences_with_acceleration() {
    // Braking at 1.5 m/s² from 12 m/s over a haversine and a segment.
    let track = Track {
        name: "t".into(),
        obstacles: vec![
            Placed {
                x: 8.0,
                lateral: Lateral::Both,
                shape: Shape::haversine(0.05, 1.2).unwrap(),
            },
            Placed {
                x: 20.0,
                lateral: Lateral::Both,
                shape: Shape::obstacle_ii(),
            },
        ],
    };
    let m = Motion::new(0.0, 12.0, -1.5).unwrap();
    let p = Passage::new(
        track,
        m,
        vec![Tyre::new("a", 0.0, 0.5), Tyre::new("b", 2.0, 0.5)],
    )
    .unwrap();
    for i in 0..2 {
        let bps = p.breakpoints(i).to_vec();
        for k in 1..4000 {
            let t = k as f64 * 1e-3;
            let step = 1e-5;
            if bps.iter().any(|b| (b - t).abs() < 2.0 * step) {
                continue;
            }
            let e = p.excitation(i, t);
            let (em, ep) = (p.excitation(i, t - step), p.excitation(i, t + step));
            // Central differences: error ~ step²/6·|h'''| ≲ 1e-10·(v³/R³·h) ≈ 1e-6 here.
            assert!((e.hd - (ep.h - em.h) / (2.0 * step)).abs() < 1e-5, "t {t}");
            assert!(
                (e.hdd - (ep.hd - em.hd) / (2.0 * step)).abs() < 1e-3 * (1.0 + e.hdd.abs()),
                "t {t}"
            );
        }
    }
}

#[test]
fn motion_stops_and_is_clamped() {
    let m = Motion::new(1.0, 10.0, -2.0).unwrap();
    let (x, v, a) = m.state(5.0);
    assert!((x - 26.0).abs() < 1e-12 && v == 0.0 && a == 0.0);
    let (x, v, a) = m.state(50.0);
    assert!((x - 26.0).abs() < 1e-12 && v == 0.0 && a == 0.0);
    let (x, v, a) = m.state(2.0);
    assert!((x - 17.0).abs() < 1e-12 && (v - 6.0).abs() < 1e-12 && a == -2.0);
    // Positions beyond the stop are never reached.
    assert_eq!(m.time_at(30.0), f64::INFINITY);
    assert!((m.time_at(17.0) - 2.0).abs() < 1e-12);
    // A tyre that stops on a bump stays on it: an unbounded support interval, and the
    // stop is a breakpoint (ẍ·h' jumps).
    let track = Track {
        name: "stop".into(),
        obstacles: vec![Placed {
            x: 26.1,
            lateral: Lateral::Both,
            shape: Shape::haversine(0.05, 1.0).unwrap(),
        }],
    };
    let p = Passage::new(track, m, vec![Tyre::new("a", 0.0, 0.0)]).unwrap();
    let st = p.support_times(0);
    assert_eq!(st.len(), 1);
    assert_eq!(st[0].1, f64::INFINITY);
    assert!(p.breakpoints(0).iter().any(|&b| (b - 5.0).abs() < 1e-12));
    assert!(p.excitation(0, 100.0).h > 0.0 && p.excitation(0, 100.0).hd == 0.0);
}

#[test]
fn bad_motion_and_tyres_are_typed_errors() {
    for v in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let e = Motion::constant(v).unwrap_err();
        assert!(e.to_string().starts_with("motion.v0"), "{e}");
    }
    let bad = Motion {
        x0: 0.0,
        v0: -3.0,
        accel: 0.0,
    };
    assert!(Passage::new(Track::skoda_vyzkum(), bad, vec![]).is_err());
    let e = Passage::new(
        Track::skoda_vyzkum(),
        Motion::constant(1.0).unwrap(),
        vec![Tyre::new("x", -1.0, 0.0)],
    )
    .unwrap_err();
    assert!(e.to_string().starts_with("tyres[0].offset"), "{e}");
    // Shapes built by hand with bad fields are caught by the passage.
    let mut t = Track::skoda_vyzkum();
    t.obstacles[1].shape = Shape::CircularSegment {
        height: 0.06,
        radius: 0.02,
    };
    let e = Passage::new(t, Motion::constant(1.0).unwrap(), vec![]).unwrap_err();
    assert!(e.to_string().starts_with("obstacles[1].radius"), "{e}");
}

#[test]
fn overlapping_profiles_add_and_lateral_placement_selects_tyres() {
    let bump = Shape::haversine(0.04, 2.0).unwrap();
    let seg = Shape::obstacle_ii();
    let track = Track {
        name: "overlap".into(),
        obstacles: vec![
            Placed {
                x: 5.0,
                lateral: Lateral::Both,
                shape: bump.clone(),
            },
            Placed {
                x: 5.3,
                lateral: Lateral::Interval {
                    y_min: 0.7,
                    y_max: 0.8,
                },
                shape: seg.clone(),
            },
        ],
    };
    let tyres = vec![Tyre::new("in", 0.0, 0.74), Tyre::new("out", 0.0, 1.06)];
    let p = Passage::new(track.clone(), Motion::constant(1.0).unwrap(), tyres).unwrap();
    for k in 0..1000 {
        let x = 3.5 + k as f64 * 3e-3;
        let sum = bump.sample(x - 5.0) + seg.sample(x - 5.3);
        let inner = p.profile_at(0, x);
        let outer = p.profile_at(1, x);
        assert!((inner.h - sum.h).abs() < 1e-15 && (inner.dh - sum.dh).abs() < 1e-15);
        assert_eq!(outer, bump.sample(x - 5.0));
        assert_eq!(inner, track.height(x, 0.74));
    }
    assert!(Lateral::Left.covers(0.1) && !Lateral::Left.covers(-0.1) && !Lateral::Left.covers(0.0));
    assert!(Lateral::Right.covers(-0.1) && !Lateral::Right.covers(0.1));
}

#[test]
fn toml_errors_name_the_field_and_the_reason() {
    let cases = [
        (
            "[[obstacles]]\nx=1\ntype='circular-segment'\nheight=0.06\nradius=0.5\n\
             [[obstacles]]\nx=2\ntype='haversine'\nheight=0.05\nlength=1\n\
             [[obstacles]]\nx=3\ntype='circular-segment'\nheight=0.06\nradius=0.02\n",
            "obstacles[2].radius: 0.02 m is smaller than half the height",
        ),
        (
            "[[obstacles]]\nx=1\ntype='haversine'\nheight=-0.05\nlength=1\n",
            "obstacles[0].height: -0.05 m must be positive",
        ),
        (
            "[[obstacles]]\nx=1\ntype='haversine'\nheight=0.05\nlength=1\nradius=2\n",
            "obstacles[0].radius: not a parameter",
        ),
        (
            "[[obstacles]]\nx=1\ntype='haversine'\nheight=0.05\n",
            "obstacles[0].length: missing",
        ),
        (
            "[[obstacles]]\nx=1\ntype='blob'\n",
            "obstacles[0].type: unknown shape",
        ),
        (
            "[[obstacles]]\ntype='haversine'\nheight=0.05\nlength=1\n",
            "obstacles[0].x: missing",
        ),
        (
            "[[obstacles]]\nx=1\nlateral='middle'\ntype='haversine'\nheight=0.05\nlength=1\n",
            "obstacles[0].lateral",
        ),
        (
            "[[obstacles]]\nx=1\nlateral={y_min=1,y_max=0}\ntype='haversine'\nheight=0.05\nlength=1\n",
            "obstacles[0].lateral.y_max",
        ),
        (
            "[[obstacles]]\nx=1\ntype='tabulated'\npoints=[[0,0],[1,0.1],[0.5,0]]\n",
            "obstacles[0].points[2]",
        ),
        (
            "[[obstacles]]\nx=1\ntype='pothole'\nbump={type='step',height=0.1}\n",
            "obstacles[0].bump.type",
        ),
        (
            "[[obstacles]]\nx=1\ntype='random-iso8608'\nclass='Q'\nlength=10\nseed=1\n",
            "obstacles[0].class",
        ),
        (
            "[[obstacles]]\nx=1\ntype='haversine'\nheight=0.05\nlength=1\nlengthh=3\n",
            "obstacles[0].lengthh: unknown field",
        ),
    ];
    for (toml, expect) in cases {
        let e = Track::from_toml_str(toml).unwrap_err();
        assert!(
            e.to_string().starts_with(expect),
            "{e}\n  expected {expect}"
        );
    }
    // Type errors name the field too.
    for (toml, expect) in [
        (
            "[[obstacles]]\nx = 'ten'\n",
            "obstacles[0].x: expected a number",
        ),
        (
            "[[obstacles]]\nx=1\ntype='haversine'\nheight='abc'\nlength=1\n",
            "obstacles[0].height: expected a number",
        ),
        (
            "[[obstacles]]\nx=1\ntype='random-iso8608'\nclass='A'\nlength=10\nseed=-3\n",
            "obstacles[0].seed: expected a non-negative integer",
        ),
        (
            "[[obstacles]]\nx=1\nlateral=3\ntype='haversine'\nheight=0.1\nlength=1\n",
            "obstacles[0].lateral: expected",
        ),
        (
            "[[obstacles]]\nx=1\ntype='tabulated'\npoints=[[0,0],[1]]\n",
            "obstacles[0].points[1]: expected [x, h]",
        ),
        ("obstacles = 3", "obstacles: expected an array"),
        ("nme = 'x'", "nme: unknown field"),
    ] {
        let e = Track::from_toml_str(toml).unwrap_err();
        assert!(
            e.to_string().starts_with(expect),
            "{e}\n  expected {expect}"
        );
    }
    // Syntax errors come from the TOML parser with line information.
    assert!(matches!(
        Track::from_toml_str("name = "),
        Err(RoadError::Toml { .. })
    ));
}

#[test]
fn every_shape_round_trips_through_toml() {
    let toml = r#"
name = "all"
[[obstacles]]
x = 1
type = "trapezoid"
height = 0.1
ramp_up = 0.3
plateau = 1
ramp_down = 0.5
[[obstacles]]
x = 5
lateral = "left"
type = "step"
height = -0.08
chamfer = 0.02
[[obstacles]]
x = 7
type = "half-sine"
height = 0.03
length = 0.4
[[obstacles]]
x = 9
lateral = { y_min = -0.2, y_max = 0.9 }
type = "pothole"
bump = { type = "circular-segment", height = 0.04, chord = 0.6 }
[[obstacles]]
x = 12
type = "waviness"
amplitude = 0.01
wavelength = 2.5
length = 20
[[obstacles]]
x = 40
type = "tabulated"
interpolation = "pchip"
points = [[0, 0], [0.5, 0.02], [1.0, 0.01], [2, 0]]
[[obstacles]]
x = 50
type = "random-iso8608"
class = "C"
length = 30
seed = 7
fade = 1
"#;
    let t = Track::from_toml_str(toml).unwrap();
    assert_eq!(t.obstacles.len(), 7);
    let again = Track::from_toml_str(&t.to_toml_string().unwrap()).unwrap();
    assert_eq!(t, again);
}

#[test]
fn all_shapes_fixture_loads_and_its_csv_equals_the_inline_table() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../fixtures/tracks/all-shapes.toml"
    );
    let t = Track::from_file(std::path::Path::new(path)).unwrap();
    assert_eq!(t.obstacles.len(), 11);
    assert_eq!(t.obstacles[0].shape, t.obstacles[1].shape);
    // The step up and the step down cancel beyond x = 100 m (overlapping profiles add).
    assert!(t.height(99.0, 0.5).h > 0.119 && t.height(101.0, 0.5).h.abs() < 1e-15);
    // A missing CSV file is an I/O error naming the file.
    let e = Track::from_toml_str("[[obstacles]]\nx=0\ntype='tabulated'\ncsv='no-such.csv'\n")
        .unwrap_err();
    assert!(
        matches!(e, RoadError::Io { .. }) && e.to_string().contains("no-such.csv"),
        "{e}"
    );
}

#[test]
fn accelerating_vehicle_stood_at_rest_before_it_started() {
    // a = 2 m/s², v0 = 4 m/s at t = 0: it started from rest at t = −2 s at x = −4 m.
    let m = Motion::new(0.0, 4.0, 2.0).unwrap();
    let (x, v, a) = m.state(-3.0);
    assert!((x + 4.0).abs() < 1e-12 && v == 0.0 && a == 0.0);
    let (x, v, a) = m.state(-2.0);
    assert!((x + 4.0).abs() < 1e-12 && v.abs() < 1e-12 && a == 2.0);
    let (x, v, _) = m.state(3.0);
    assert!((x - 21.0).abs() < 1e-12 && (v - 10.0).abs() < 1e-12);
    assert_eq!(m.time_at(-5.0), f64::NEG_INFINITY);
    // time_at inverts state on the moving branch (1e-12 s: a few roundings).
    for k in 0..100 {
        let t = -1.99 + k as f64 * 0.1;
        assert!((m.time_at(m.state(t).0) - t).abs() < 1e-12, "t = {t}");
    }
}

/// Regression: a flat circular segment (R ≫ h, here R ≈ 520 m for h = 60 µm) lost
/// ~ε·R ≈ 1e-13 m of its height to cancellation in √(R² − u²) − (R − h), noise of
/// 2e-9 relative that stalled adaptive quadratures downstream. Reference: the series
/// h − u²/(2R) − u⁴/(8R³) − u⁶/(16R⁵), whose truncation is below 1e-22 m here.
#[test]
fn flat_circular_segment_height_has_no_cancellation_noise() {
    let h0 = 60e-6;
    let shape = Shape::circular_segment(Some(h0), None, Some(0.5)).unwrap();
    let radius = match shape {
        Shape::CircularSegment { radius, .. } => radius,
        _ => unreachable!("a circular segment"),
    };
    for k in 0..=100 {
        let u = -0.249 + 0.498 * k as f64 / 100.0;
        let reference = h0
            - u * u / (2.0 * radius)
            - u.powi(4) / (8.0 * radius.powi(3))
            - u.powi(6) / (16.0 * radius.powi(5));
        let h = shape.sample(u).h;
        // A few ulps of h0: the series itself is evaluated with error ~2ε·h0.
        assert!(
            (h - reference).abs() <= 1e-14 * h0,
            "u = {u}: h = {h:e}, reference {reference:e}"
        );
    }
}
