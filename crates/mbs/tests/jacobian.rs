//! The element-assembled Jacobian against finite differences of the full
//! right-hand side, where it should be exact (unloaded elements, no gravity,
//! at rest: the omitted geometric, gravity and velocity terms all vanish).

use mbs::ode::finite_difference_jacobian;
use mbs::{ElementSpec, Model, ModelSpec, System};
use nalgebra::DMatrix;

fn compare(model: Model, y: &[f64], tol: f64) {
    let mut sys = System::flat(model);
    let n = y.len();
    let mut je = DMatrix::zeros(n, n);
    sys.element_jacobian(0.0, y, &mut je).unwrap();
    let mut jf = DMatrix::zeros(n, n);
    finite_difference_jacobian(&mut sys, 0.0, y, &mut jf).unwrap();
    let scale = jf.amax();
    let err = (&je - &jf).amax();
    eprintln!("max |J| {scale:e}, max difference {err:e}");
    assert!(err <= tol * scale, "difference {err:e} of {scale:e}");
}

#[test]
fn element_jacobian_of_the_unloaded_example_model_equals_finite_differences() {
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../docs/mbs-example-model.toml");
    let mut spec: ModelSpec = toml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    spec.gravity = [0.0; 3];
    for e in &mut spec.elements {
        match e {
            ElementSpec::SpringDamper { preload, .. } => *preload = 0.0,
            ElementSpec::Tyre { lift_off, .. } => *lift_off = false,
            _ => {}
        }
    }
    let model = Model::from_spec(spec).unwrap();
    let y = vec![0.0; 2 * model.dof()];
    // Tolerance 3e-6 relative: forward differences with steps ≈ 5e-11 carry
    // rounding ≈ ε·|f|/δ plus O(δ) truncation; the element Jacobian is exact
    // here. This model has a bushing, a coupling, joint elements and PCHIP
    // tables (slopes from the Hermite form); the same check on the 7-DOF
    // vehicle (trolleybus `tests/seven_mbs.rs`) measured 4e-7 and 7e-7.
    compare(model, &y, 3e-6);
}
