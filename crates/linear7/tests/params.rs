//! Parameter data: the fixture equals `samples::reference()`, and bad input gives typed
//! errors naming the parameter, never a panic.

use linear7::{Linear7Error, Model, Params, samples};

fn fixture() -> Params {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/vehicles/skoda-21tr-7dof.toml");
    Params::from_file(&path).unwrap()
}

#[test]
fn fixture_file_equals_the_reference_sample() {
    let (a, b) = (fixture(), samples::reference());
    // The fixture types decimal values (e.g. y = 0.986) that the sample computes
    // (0.9765 − cog_y); they agree to a few ulp, so compare with 1e-12 relative.
    let close = |x: f64, y: f64| (x - y).abs() <= 1e-12 * x.abs().max(y.abs()).max(1.0);
    for (x, y) in [
        (a.m, b.m),
        (a.m1, b.m1),
        (a.m2, b.m2),
        (a.m3, b.m3),
        (a.ix, b.ix),
        (a.iy, b.iy),
        (a.i3x, b.i3x),
        (a.dxy, b.dxy),
        (a.cog_x, b.cog_x),
        (a.cog_y, b.cog_y),
    ] {
        assert!(close(x, y), "{x} vs {y}");
    }
    for (u, v) in [
        (&a.front_springs, &b.front_springs),
        (&a.rear_springs, &b.rear_springs),
    ] {
        assert_eq!(u.len(), v.len());
        for (s, t) in u.iter().zip(v) {
            assert!(close(s.x, t.x) && close(s.y, t.y) && close(s.k, t.k));
        }
    }
    for (u, v) in [
        (&a.front_dampers, &b.front_dampers),
        (&a.rear_dampers, &b.rear_dampers),
    ] {
        assert_eq!(u.len(), v.len());
        for (s, t) in u.iter().zip(v) {
            assert!(close(s.x, t.x) && close(s.y, t.y) && close(s.b, t.b));
        }
    }
    let (ta, tb): (Vec<_>, Vec<_>) = (a.all_tyres().collect(), b.all_tyres().collect());
    assert_eq!(ta.len(), tb.len());
    for (s, t) in ta.iter().zip(&tb) {
        assert_eq!(s.name, t.name);
        assert!(close(s.x, t.x) && close(s.y, t.y) && close(s.k, t.k) && close(s.b, t.b));
    }
}

#[test]
fn tyres_are_in_workspace_order_with_wheelbase_offsets() {
    let t = samples::reference().tyres();
    let names: Vec<&str> = t.iter().map(|t| t.name.as_str()).collect();
    assert_eq!(names, ["1", "2", "31", "32", "41", "42"]);
    // Offsets: 0 at the front, wheelbase 5.70 m at the rear (3.65 + 2.05), to round-off.
    for (k, tyre) in t.iter().enumerate() {
        let want = if k < 2 { 0.0 } else { 5.70 };
        assert!(
            (tyre.offset - want).abs() < 1e-12,
            "{}: {}",
            tyre.name,
            tyre.offset
        );
    }
    // Vehicle-frame y of the front tyres: half the public front track 1.953 m.
    assert!((t[0].y - 0.9765).abs() < 1e-12 && (t[1].y + 0.9765).abs() < 1e-12);
}

fn expect_field(p: &Params, field: &str) {
    let e = Model::new(p).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains(field), "{msg} should name {field}");
}

#[test]
fn bad_input_gives_typed_errors_naming_the_parameter() {
    let mut p = samples::reference();
    p.m1 = 0.0;
    expect_field(&p, "m1");
    let mut p = samples::reference();
    p.iy = -1.0;
    expect_field(&p, "iy");
    let mut p = samples::reference();
    p.rear_springs[2].k = f64::NAN;
    expect_field(&p, "rear_springs[2].k");
    let mut p = samples::reference();
    p.front_tyres[1].b = -5.0;
    expect_field(&p, "front_tyres[1].b");
    let mut p = samples::reference();
    p.dxy = (p.ix * p.iy).sqrt();
    assert!(matches!(
        Model::new(&p),
        Err(Linear7Error::MassNotPositiveDefinite { .. })
    ));
    let mut p = samples::reference();
    p.front_springs[0].y = 0.0;
    expect_field(&p, "front_springs[0]");
    // No tyre stiffness at all: the whole vehicle floats (rigid-body modes, zero roots).
    let mut p = samples::reference();
    for t in p.front_tyres.iter_mut().chain(p.rear_tyres.iter_mut()) {
        t.k = 0.0;
    }
    assert!(matches!(
        Model::new(&p),
        Err(Linear7Error::SingularStiffness { .. })
    ));
    // Malformed TOML.
    assert!(matches!(
        Params::from_toml_str("m = 'heavy'"),
        Err(Linear7Error::Parse(_))
    ));
}
