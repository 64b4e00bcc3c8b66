//! The 7-DOF set rebuilt on `mbs` ([`trolleybus::seven::mbs_model`]) against
//! the linear equations `M q̈ + B q̇ + K q = f(t)` assembled by hand here (the
//! small-angle kinematics w = z − xθ + yφ of the paper's analytical model) and
//! integrated as a plain linear ODE; and its element-assembled Jacobian against
//! finite differences.

use linear7::{Damper, Params, Spring, TyreParams};
use mbs::ode::{OdeSystem, Options, finite_difference_jacobian, integrate};
use mbs::{RoadInput, System};
use nalgebra::{DMatrix, DVector};
use trolleybus::seven::{MBS_COORDINATES, mbs_model};

/// A trolleybus-like data set (estimates in the spirit of the workspace's
/// vehicle data, not the reference set): asymmetric in x (front axle 3.6 m
/// ahead of the CoG, rear 2.1 m behind), with a product of inertia, springs
/// and dampers off the wheel positions and twin rear tyres.
fn example() -> Params {
    let (xf, xr) = (3.6, -2.1);
    let spring = |x: f64, y: f64, k: f64| Spring { x, y, k };
    let damper = |x: f64, y: f64, b: f64| Damper { x, y, b };
    let tyre = |name: &str, x: f64, y: f64| TyreParams {
        name: name.into(),
        x,
        y,
        k: 1.0e6,
        b: 500.0,
    };
    Params {
        description: "7-DOF mbs cross-check example".into(),
        sources: Default::default(),
        m: 9000.0,
        m1: 360.0,
        m2: 360.0,
        m3: 1500.0,
        ix: 1.2e4,
        iy: 1.0e5,
        i3x: 600.0,
        dxy: 300.0,
        cog_x: 0.0,
        cog_y: 0.0,
        front_springs: vec![spring(xf, 0.78, 3.0e5), spring(xf, -0.78, 3.0e5)],
        rear_springs: vec![
            spring(xr + 0.35, 0.56, 2.5e5),
            spring(xr - 0.35, 0.56, 2.5e5),
            spring(xr + 0.35, -0.56, 2.5e5),
            spring(xr - 0.35, -0.56, 2.5e5),
        ],
        front_dampers: vec![
            damper(xf + 0.15, 0.7, 1.5e4),
            damper(xf + 0.15, -0.7, 1.5e4),
        ],
        rear_dampers: vec![
            damper(xr + 0.12, 0.66, 1.2e4),
            damper(xr - 0.12, 0.66, 1.2e4),
            damper(xr + 0.12, -0.66, 1.2e4),
            damper(xr - 0.12, -0.66, 1.2e4),
        ],
        front_tyres: vec![tyre("1", xf, 0.9765), tyre("2", xf, -0.9765)],
        rear_tyres: vec![
            tyre("31", xr, 1.06),
            tyre("32", xr, 0.74),
            tyre("41", xr, -0.74),
            tyre("42", xr, -1.06),
        ],
    }
}

struct Linear {
    m_inv: DMatrix<f64>,
    b: DMatrix<f64>,
    k: DMatrix<f64>,
    tyres: Vec<(DVector<f64>, f64, f64, usize)>,
    road: road::Passage,
}

impl OdeSystem for Linear {
    type Error = String;

    fn dim(&self) -> usize {
        14
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), String> {
        let q = DVector::from_column_slice(&y[..7]);
        let v = DVector::from_column_slice(&y[7..]);
        let mut f = -(&self.k * &q) - &self.b * &v;
        for (a, k, b, i) in &self.tyres {
            let (h, hd) = RoadInput::height(&self.road, *i, t);
            f += a * (k * h + b * hd);
        }
        let acc = &self.m_inv * f;
        dy[..7].copy_from_slice(y[7..].as_ref());
        dy[7..].copy_from_slice(acc.as_slice());
        Ok(())
    }
}

fn passage(p: &Params, height: f64) -> road::Passage {
    let bump = |x: f64, lateral: road::Lateral| road::Placed {
        x,
        lateral,
        shape: road::Shape::Haversine {
            height,
            length: 0.5,
        },
    };
    let track = road::Track {
        name: "three small bumps".into(),
        obstacles: vec![
            bump(10.0, road::Lateral::Right),
            bump(30.0, road::Lateral::Both),
            bump(50.0, road::Lateral::Left),
        ],
    };
    road::Passage::new(
        track,
        road::Motion::constant(40.0 / 3.6).unwrap(),
        p.tyres(),
    )
    .unwrap()
}

#[test]
fn mbs_model_matches_hand_assembled_linear_equations() {
    let p = example();
    // Bumps of 1 µm: the multibody model's geometric nonlinearity is of
    // relative size (displacement / lever) ≈ 1e-7, below the 1e-6 tolerance.
    let height = 1e-6;
    let model = mbs_model(&p).unwrap();
    assert_eq!(model.dof(), 7);
    let idx: Vec<usize> = MBS_COORDINATES
        .iter()
        .map(|n| model.coordinate_by_name(n).unwrap())
        .collect();
    let mut sys = System::new(model, passage(&p, height)).unwrap();

    // q = [φ, θ, z, z1, z2, z3, φ3].
    let mut m = DMatrix::zeros(7, 7);
    for (i, v) in [p.ix, p.iy, p.m, p.m1, p.m2, p.m3, p.i3x]
        .iter()
        .enumerate()
    {
        m[(i, i)] = *v;
    }
    m[(0, 1)] = -p.dxy;
    m[(1, 0)] = -p.dxy;
    let body = |x: f64, y: f64| DVector::from_column_slice(&[y, -x, 1.0, 0.0, 0.0, 0.0, 0.0]);
    let front = |y: f64| {
        let mut a = DVector::zeros(7);
        a[if y > 0.0 { 3 } else { 4 }] = 1.0;
        a
    };
    let rear = |y: f64| DVector::from_column_slice(&[0.0, 0.0, 0.0, 0.0, 0.0, 1.0, y]);
    let mut k = DMatrix::zeros(7, 7);
    let mut b = DMatrix::zeros(7, 7);
    for s in &p.front_springs {
        let c = body(s.x, s.y) - front(s.y);
        k += &c * c.transpose() * s.k;
    }
    for s in &p.rear_springs {
        let c = body(s.x, s.y) - rear(s.y);
        k += &c * c.transpose() * s.k;
    }
    for s in &p.front_dampers {
        let c = body(s.x, s.y) - front(s.y);
        b += &c * c.transpose() * s.b;
    }
    for s in &p.rear_dampers {
        let c = body(s.x, s.y) - rear(s.y);
        b += &c * c.transpose() * s.b;
    }
    let mut tyres = Vec::new();
    for (i, t) in p.front_tyres.iter().chain(&p.rear_tyres).enumerate() {
        let a = if i < 2 { front(t.y) } else { rear(t.y) };
        k += &a * a.transpose() * t.k;
        b += &a * a.transpose() * t.b;
        tyres.push((a, t.k, t.b, i));
    }
    let mut lin = Linear {
        m_inv: m.try_inverse().unwrap(),
        b,
        k,
        tyres,
        road: passage(&p, height),
    };

    let times: Vec<f64> = (0..=600).map(|i| 0.01 * f64::from(i)).collect();
    let opts = Options {
        rtol: 1e-10,
        atol: 1e-18,
        ..Options::default()
    };
    let bps = RoadInput::breakpoints(&lin.road);
    let reference = integrate(&mut lin, 0.0, &[0.0; 14], &times, &bps, &opts).unwrap();
    let y0 = vec![0.0; 14];
    let run = sys.simulate(0.0, &y0, &times, &opts).unwrap();
    for (j, &c) in idx.iter().enumerate() {
        let peak = reference.y.iter().map(|y| y[j].abs()).fold(0.0, f64::max);
        let worst = reference
            .y
            .iter()
            .zip(&run.y)
            .map(|(r, y)| (r[j] - y[c]).abs())
            .fold(0.0, f64::max);
        eprintln!(
            "{}: peak {peak:e}, worst {worst:e}, rel {:e}",
            MBS_COORDINATES[j],
            worst / peak
        );
        assert!(peak > 0.0);
        // The tolerance: every coordinate within 1e-6 of its peak.
        assert!(
            worst < 1e-6 * peak,
            "{}: {worst:e} vs peak {peak:e}",
            MBS_COORDINATES[j]
        );
    }
}

#[test]
fn element_jacobian_of_the_7dof_vehicle_equals_finite_differences() {
    // Exact here: unloaded elements, no gravity, at rest, so the geometric,
    // gravity and velocity terms the element Jacobian omits all vanish.
    let model = mbs_model(&example()).unwrap();
    let y = vec![0.0; 2 * model.dof()];
    let mut sys = System::flat(model);
    let n = y.len();
    let mut je = DMatrix::zeros(n, n);
    sys.element_jacobian(0.0, &y, &mut je).unwrap();
    let mut jf = DMatrix::zeros(n, n);
    finite_difference_jacobian(&mut sys, 0.0, &y, &mut jf).unwrap();
    let scale = jf.amax();
    let err = (&je - &jf).amax();
    eprintln!("max |J| {scale:e}, max difference {err:e}");
    // Tolerance 3e-6 relative (measured: 4e-7 and 7e-7): forward differences
    // with steps ≈ 5e-11 carry rounding ≈ ε·|f|/δ plus O(δ) truncation.
    assert!(err <= 3e-6 * scale, "difference {err:e} of {scale:e}");
}
