//! Canonical parameter sets for tests, doctests, benchmarks and fixtures.

use crate::params::{Damper, Params, Spring, TyreParams};
use std::collections::BTreeMap;

/// The 7-DOF reference set of `shared/design/vehicle-data.md` (ŠKODA 21 Tr, empty):
/// an approximate lumping of engineering estimates. Identical to
/// `fixtures/vehicles/skoda-21tr-7dof.toml` (a test checks it).
///
/// Front tyre lateral positions are not in the 7-DOF table: they are the public front
/// track (1.953 m) converted to the sprung-CoG frame (±0.9765 m − cog_y). All other
/// lateral positions are the table's values as given.
#[must_use]
pub fn reference() -> Params {
    let fs = |y: f64| Spring {
        x: 3.650,
        y,
        k: 80.0e3,
    };
    let rs = |x: f64, y: f64| Spring { x, y, k: 70.0e3 };
    let fd = |y: f64| Damper {
        x: 3.800,
        y,
        b: 7.0e3,
    };
    let rd = |x: f64, y: f64| Damper { x, y, b: 5.583e3 };
    let cog_y = -0.0095;
    let tyre = |name: &str, x: f64, y: f64, k: f64, b: f64| TyreParams {
        name: name.into(),
        x,
        y,
        k,
        b,
    };
    let mut sources = BTreeMap::new();
    sources.insert(
        "all".to_string(),
        "estimate: 7-DOF lumping of shared/design/vehicle-data.md".to_string(),
    );
    sources.insert(
        "front_tyres.y".to_string(),
        "public: front track 1.953 m (sister bus 21Ab), shifted to the sprung CoG".to_string(),
    );
    sources.insert(
        "rear_tyres.x".to_string(),
        "public: wheelbase 5.70 m, relative to the sprung CoG at x = -3.650".to_string(),
    );
    Params {
        description: "ŠKODA 21 Tr (empty), 7-DOF reference set of vehicle-data.md".into(),
        sources,
        m: 9056.5,
        m1: 373.5,
        m2: 367.5,
        m3: 1152.5,
        ix: 12047.0,
        iy: 104408.0,
        i3x: 570.0,
        dxy: 671.6,
        cog_x: -3.650,
        cog_y,
        front_springs: vec![fs(0.78), fs(-0.78)],
        rear_springs: vec![
            rs(-1.700, 0.56),
            rs(-2.400, 0.56),
            rs(-1.700, -0.56),
            rs(-2.400, -0.56),
        ],
        front_dampers: vec![fd(0.70), fd(-0.70)],
        rear_dampers: vec![
            rd(-1.930, 0.66),
            rd(-2.170, 0.66),
            rd(-1.930, -0.66),
            rd(-2.170, -0.66),
        ],
        front_tyres: vec![
            tyre("1", 3.650, 0.9765 - cog_y, 0.977e6, 1000.0),
            tyre("2", 3.650, -0.9765 - cog_y, 0.977e6, 1000.0),
        ],
        rear_tyres: vec![
            tyre("31", -2.050, 1.06, 0.955e6, 800.0),
            tyre("32", -2.050, 0.74, 0.955e6, 800.0),
            tyre("41", -2.050, -0.74, 0.955e6, 800.0),
            tyre("42", -2.050, -1.06, 0.955e6, 800.0),
        ],
    }
}

/// A mirror-symmetric variant of [`reference()`]: Dxy = 0, m1 = m2, every element
/// mirrored about y = 0 (left values copied to the right). Roll (φ, φ3) then
/// decouples from bounce and pitch.
#[must_use]
pub fn symmetric() -> Params {
    let mut p = reference();
    p.dxy = 0.0;
    p.m1 = 0.5 * (p.m1 + p.m2);
    p.m2 = p.m1;
    p.cog_y = 0.0;
    p.front_tyres[0].y = 0.9765;
    p.front_tyres[1].y = -0.9765;
    p.description = "symmetric variant of the 7-DOF reference set".into();
    p
}
