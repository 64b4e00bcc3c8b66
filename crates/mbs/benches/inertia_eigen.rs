//! Principal moments of a fixed 3×3 inertia tensor, as `mbs`'s model
//! validation computes them (`model/compile.rs::check_inertia`): faer's
//! self-adjoint eigenvalues against nalgebra's fixed-size `SymmetricEigen`
//! (the route it replaced), on the same rotated tensor.
//!
//! `cargo bench -p mbs --bench inertia_eigen`

use std::hint::black_box;

use nalgebra::{Matrix3, Rotation3};

fn main() {
    divan::main();
}

/// diag(2, 3, 4) kg·m² rotated by Bryant angles (0.3, −0.7, 1.1) rad.
fn tensor() -> Matrix3<f64> {
    let r = Rotation3::from_euler_angles(0.3, -0.7, 1.1).into_inner();
    r * Matrix3::from_diagonal(&nalgebra::Vector3::new(2.0, 3.0, 4.0)) * r.transpose()
}

#[divan::bench]
fn nalgebra_symmetric_eigen(bencher: divan::Bencher) {
    let i = tensor();
    bencher.bench_local(|| nalgebra::SymmetricEigen::new(black_box(i)).eigenvalues);
}

#[divan::bench]
fn faer_self_adjoint_eigenvalues(bencher: divan::Bencher) {
    let i = tensor();
    bencher.bench_local(|| {
        let i = black_box(i);
        faer::Mat::<f64>::from_fn(3, 3, |r, c| i[(r, c)])
            .self_adjoint_eigenvalues(faer::Side::Lower)
            .expect("converges")
    });
}
